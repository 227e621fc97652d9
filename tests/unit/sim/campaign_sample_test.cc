// The robustness campaign's draws (issue 12 item 6): every parameter inside its range and spanning it,
// only the aerodynamic entries of the hover model perturbed, the shards an exact partition of the runs,
// the payload lumped into the last link as a rigid body, and the plant and scenario carrying the sample.
#include "amcgen/sim/campaign_sample.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "default_spec.h"

namespace amcgen {
namespace {

using test::spec;  // design/specs/ducted_fan_am.yaml

constexpr int kRuns = 2000;

// With n independent uniform draws on [lo, hi], P(min > lo + f (hi - lo)) = (1 - f)^n: f = 0.01 and n = 2000
// give 2e-9, so a generator that spans its range passes, one that is stuck in part of it fails.
void expect_spans(const std::vector<double>& x, double lo, double hi, const char* what) {
  const auto [mn, mx] = std::minmax_element(x.begin(), x.end());
  EXPECT_GE(*mn, lo) << what;
  EXPECT_LE(*mx, hi) << what;
  EXPECT_LT(*mn, lo + 0.01 * (hi - lo)) << what << ": the draws do not reach the range's low end";
  EXPECT_GT(*mx, hi - 0.01 * (hi - lo)) << what << ": the draws do not reach the range's high end";
}

TEST(CampaignSample, EveryParameterStaysInsideItsRangeAndSpansIt) {
  const CampaignRanges r;
  std::vector<double> payload, link, hover, delay, noise, logk, amp;
  for (int i = 0; i < kRuns; ++i) {
    const CampaignSample s = draw_sample(7, static_cast<std::uint64_t>(i), spec());
    payload.push_back(s.payload_kg);
    for (int l = 0; l < spec().arm.dof(); ++l) link.push_back(s.link_mass_factor[static_cast<std::size_t>(l)]);
    for (int a = 0; a < 9; ++a)
      for (int b = 0; b < 9; ++b)
        if (hover_entry_perturbed(spec().hover_model.A, a, b, false)) hover.push_back(s.A_factor(a, b));
    delay.push_back(s.input_delay_s);
    noise.push_back(s.noise_scale);
    logk.push_back(std::log10(s.k_wall));
    amp.push_back(s.joint_amplitude);
  }
  expect_spans(payload, 0.0, 0.5, "payload");
  expect_spans(link, 0.8, 1.2, "link mass factor");
  expect_spans(hover, 0.9, 1.1, "hover-model factor");
  expect_spans(delay, 0.0, 0.010, "input delay");
  expect_spans(noise, 0.0, r.noise_scale_max, "noise scale");
  expect_spans(logk, 3.0, 5.0, "log10 wall stiffness");
  expect_spans(amp, r.joint_amplitude_lo, r.joint_amplitude_hi, "joint amplitude");
}

TEST(CampaignSample, OnlyTheNonZeroAerodynamicEntriesOfTheHoverModelArePerturbed) {
  const Eigen::MatrixXd& A = spec().hover_model.A;
  const Eigen::MatrixXd& B = spec().hover_model.B;
  const CampaignSample s = draw_sample(3, 11, spec());
  int perturbed = 0;
  for (int i = 0; i < 9; ++i) {
    for (int j = 0; j < 9; ++j) {
      // The Euler kinematics rows (phi' = p, ...) and the gravity coupling u' = -g theta, v' = g phi stay exact.
      const bool aero = A(i, j) != 0.0 && i < 6 && j < 6;
      EXPECT_EQ(s.A_factor(i, j) != 1.0, aero) << "A(" << i << ", " << j << ")";
      perturbed += aero;
    }
    for (int j = 0; j < 4; ++j) EXPECT_EQ(s.B_factor(i, j) != 1.0, B(i, j) != 0.0) << "B(" << i << ", " << j << ")";
  }
  EXPECT_EQ(perturbed, 13);          // the paper's A_b of eq. (5): 13 aerodynamic non-zeros in rows u .. r
  EXPECT_EQ(s.A_factor(0, 7), 1.0);  // -9.8010: gravity
  EXPECT_EQ(s.A_factor(6, 3), 1.0);  // phi' = p
}

TEST(CampaignSample, ARunDependsOnlyOnTheSeedAndItsIndex) {
  // Drawn in reverse order, after other seeds' draws: bit-identical to the forward draws.
  std::vector<CampaignSample> fwd;
  for (std::uint64_t i = 0; i < 50; ++i) fwd.push_back(draw_sample(42, i, spec()));
  for (std::uint64_t i = 50; i-- > 0;) {
    (void)draw_sample(43, i, spec());
    const CampaignSample s = draw_sample(42, i, spec());
    EXPECT_EQ(s.payload_kg, fwd[i].payload_kg);
    EXPECT_EQ(s.k_wall, fwd[i].k_wall);
    EXPECT_EQ(s.noise_seed, fwd[i].noise_seed);
    EXPECT_TRUE(s.A_factor == fwd[i].A_factor);
  }
  EXPECT_NE(draw_sample(42, 0, spec()).payload_kg, draw_sample(43, 0, spec()).payload_kg);
  EXPECT_NE(draw_sample(42, 0, spec()).payload_kg, draw_sample(42, 1, spec()).payload_kg);
}

TEST(CampaignSample, CounterUniformHasTheMeanOfAUniformVariable) {
  // The mean of n draws of U[0, 1) has sd sqrt(1 / (12 n)): 4 sd for n = 1e5 is 0.0037.
  const int n = 100000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += counter_uniform(1, static_cast<std::uint64_t>(i), 5);
  EXPECT_NEAR(sum / n, 0.5, 4.0 * std::sqrt(1.0 / (12.0 * n)));
}

TEST(CampaignShards, TheShardsPartitionTheRunsExactly) {
  for (std::uint64_t runs : {0ULL, 1ULL, 2ULL, 7ULL, 100ULL, 1001ULL}) {
    for (int n : {1, 2, 3, 7, 64}) {
      std::vector<int> seen(runs, 0);
      std::uint64_t expect_first = 0;
      for (int k = 1; k <= n; ++k) {
        const auto [first, last] = shard_runs(runs, k, n);
        EXPECT_EQ(first, expect_first) << runs << " runs, shard " << k << "/" << n << ": not contiguous";
        EXPECT_LE(last - first, runs / static_cast<std::uint64_t>(n) + 1) << "unbalanced";
        EXPECT_GE(last - first, runs / static_cast<std::uint64_t>(n)) << "unbalanced";
        for (std::uint64_t i = first; i < last; ++i) ++seen[i];
        expect_first = last;
      }
      EXPECT_EQ(expect_first, runs);
      EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; }))
          << runs << " runs, " << n << " shards";
    }
  }
  // No overflow of (k - 1) runs near 2^63.
  const std::uint64_t big = std::numeric_limits<std::uint64_t>::max() / 2;
  EXPECT_EQ(shard_runs(big, 1000, 1000).second, big);
  EXPECT_THROW(shard_runs(10, 0, 2), std::invalid_argument);
  EXPECT_THROW(shard_runs(10, 3, 2), std::invalid_argument);
}

TEST(CampaignPlant, ThePayloadAddsToTheLastLinkAsARigidBody) {
  CampaignSample s = draw_sample(1, 0, spec());
  s.payload_kg = 0.5;
  const ArmModel a = perturbed_arm(spec().arm, s);
  const std::size_t n = a.links.size() - 1;
  const ArmLink& L0 = spec().arm.links[n];
  const ArmLink& L = a.links[n];
  const double m0 = L0.mass * s.link_mass_factor[n];
  EXPECT_NEAR(L.mass, m0 + 0.5, 1e-15);
  // About Sigma_n's origin (where the payload sits), the first moment and the inertia are the scaled link's.
  auto about_origin = [](double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& I) -> Eigen::Matrix3d {
    return I + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  };
  const double eps = 8 * std::numeric_limits<double>::epsilon();
  EXPECT_LT((L.mass * L.com - m0 * L0.com).norm(), eps * m0 * L0.com.norm());
  const Eigen::Matrix3d I0 = about_origin(m0, L0.com, L0.inertia * s.link_mass_factor[n]);
  EXPECT_LT((about_origin(L.mass, L.com, L.inertia) - I0).norm(), eps * I0.norm());
  for (std::size_t i = 0; i < n; ++i)
    EXPECT_NEAR(a.links[i].mass, spec().arm.links[i].mass * s.link_mass_factor[i], 1e-15);
}

TEST(CampaignPlant, ThePlantCarriesTheSampleAndKeepsTheIdentifiedTrim) {
  const Scenario sc = load_scenario("contact", spec().file);
  const CampaignSample s = draw_sample(5, 2, spec());
  const Plant nominal = make_plant(spec(), sc.q0);
  const Plant p = perturbed_plant(spec(), sc.q0, s);
  EXPECT_TRUE(p.vehicle.A_b == nominal.vehicle.A_b.cwiseProduct(s.A_factor));
  EXPECT_TRUE(p.vehicle.B_b == nominal.vehicle.B_b.cwiseProduct(s.B_factor));
  EXPECT_TRUE(p.vehicle.W_trim == nominal.vehicle.W_trim);  // the thrust at trim is the nominal vehicle's
  double m_arm = 0.0;
  for (std::size_t i = 0; i < spec().arm.links.size(); ++i) m_arm += spec().arm.links[i].mass * s.link_mass_factor[i];
  EXPECT_NEAR(p.m_arm, m_arm + s.payload_kg, 1e-12);
  const Scenario r = perturbed_scenario(sc, s);
  EXPECT_EQ(r.wall->k, s.k_wall);
  EXPECT_EQ(r.noise.seed, s.noise_seed);
  EXPECT_DOUBLE_EQ(r.noise.position_sd, 0.002 * s.noise_scale);
  const Scenario h = perturbed_scenario(load_scenario("hover-random", spec().file), s);
  EXPECT_EQ(h.joint_amplitude, s.joint_amplitude);
  EXPECT_EQ(h.joint_seed, s.joint_seed);
}

}  // namespace
}  // namespace amcgen
