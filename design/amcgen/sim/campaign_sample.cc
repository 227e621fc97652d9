#include "amcgen/sim/campaign_sample.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace amcgen {
namespace {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// One stream per parameter; the hover model's entries take 9 x 9 and 9 x 4 streams from their bases.
enum Stream : std::uint64_t {
  kPayload = 1,
  kDelay,
  kNoiseScale,
  kNoiseSeed,
  kKWall,
  kJointAmplitude,
  kJointSeed,
  kLinkMass = 100,  // + link index
  kA = 200,         // + 9 i + j
  kB = 300,         // + 4 i + j
};

double uniform(std::uint64_t seed, std::uint64_t run, std::uint64_t stream, double lo, double hi) {
  return lo + (hi - lo) * counter_uniform(seed, run, stream);
}

// The parallel-axis term of a point mass m at offset d: m (|d|^2 I - d d^T).
Eigen::Matrix3d parallel_axis(double m, const Eigen::Vector3d& d) {
  return m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}

}  // namespace

std::uint64_t counter_u64(std::uint64_t seed, std::uint64_t run, std::uint64_t stream) {
  return splitmix64(splitmix64(splitmix64(seed) + run) + stream);
}

double counter_uniform(std::uint64_t seed, std::uint64_t run, std::uint64_t stream) {
  return static_cast<double>(counter_u64(seed, run, stream) >> 11) * 0x1.0p-53;
}

bool hover_entry_perturbed(const Eigen::MatrixXd& M, int i, int j, bool is_B) {
  if (M(i, j) == 0.0 || i >= 6) return false;
  return is_B || j < 6;
}

CampaignSample draw_sample(std::uint64_t seed, std::uint64_t run, const Spec& spec, const CampaignRanges& r) {
  CampaignSample s;
  s.seed = seed;
  s.run = run;
  s.payload_kg = uniform(seed, run, kPayload, 0.0, r.payload_max_kg);
  s.link_mass_factor.fill(1.0);
  for (int i = 0; i < spec.arm.dof(); ++i)
    s.link_mass_factor[static_cast<std::size_t>(i)] =
        uniform(seed, run, kLinkMass + static_cast<std::uint64_t>(i), 1.0 - r.link_mass_rel, 1.0 + r.link_mass_rel);
  const Eigen::MatrixXd& A = spec.hover_model.A;
  const Eigen::MatrixXd& B = spec.hover_model.B;
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j)
      if (i < A.rows() && j < A.cols() && hover_entry_perturbed(A, i, j, false))
        s.A_factor(i, j) = uniform(seed, run, kA + 9 * i + j, 1.0 - r.hover_rel, 1.0 + r.hover_rel);
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 4; ++j)
      if (i < B.rows() && j < B.cols() && hover_entry_perturbed(B, i, j, true))
        s.B_factor(i, j) = uniform(seed, run, kB + 4 * i + j, 1.0 - r.hover_rel, 1.0 + r.hover_rel);
  s.input_delay_s = uniform(seed, run, kDelay, 0.0, r.delay_max_s);
  s.noise_scale = uniform(seed, run, kNoiseScale, 0.0, r.noise_scale_max);
  s.noise_seed = counter_u64(seed, run, kNoiseSeed);
  s.k_wall = r.k_wall_lo * std::pow(r.k_wall_hi / r.k_wall_lo, counter_uniform(seed, run, kKWall));
  s.joint_amplitude = uniform(seed, run, kJointAmplitude, r.joint_amplitude_lo, r.joint_amplitude_hi);
  s.joint_seed = counter_u64(seed, run, kJointSeed);
  return s;
}

std::pair<std::uint64_t, std::uint64_t> shard_runs(std::uint64_t runs, int k, int n) {
  if (!(n >= 1 && k >= 1 && k <= n)) throw std::invalid_argument(fmt::format("shard {}/{}: need 1 <= k <= n", k, n));
  const auto K = static_cast<std::uint64_t>(k), Nn = static_cast<std::uint64_t>(n);
  // (k - 1) runs / n without overflow for any runs < 2^63 and n < 2^31: split runs = q n + r.
  const std::uint64_t q = runs / Nn, rem = runs % Nn;
  auto bound = [&](std::uint64_t kk) { return q * kk + rem * kk / Nn; };
  return {bound(K - 1), bound(K)};
}

NoiseSpec campaign_noise(double scale, std::uint64_t seed) {
  const double deg = M_PI / 180.0;
  NoiseSpec n;
  n.seed = seed;
  n.position_sd = scale * 0.002;
  n.attitude_sd = scale * 0.1 * deg;
  n.rate_sd = scale * 0.5 * deg;
  n.velocity_sd = scale * 0.01;
  n.joint_sd = scale * 0.1 * deg;
  return n;
}

ArmModel perturbed_arm(const ArmModel& arm, const CampaignSample& s) {
  ArmModel a = arm;
  for (std::size_t i = 0; i < a.links.size(); ++i) {
    a.links[i].mass *= s.link_mass_factor[i];
    a.links[i].inertia *= s.link_mass_factor[i];
  }
  if (!a.links.empty() && s.payload_kg > 0.0) {
    ArmLink& L = a.links.back();
    const double m = L.mass + s.payload_kg;
    const Eigen::Vector3d c = L.com * (L.mass / m);  // the payload sits at Sigma_n's origin
    L.inertia += parallel_axis(L.mass, L.com - c) + parallel_axis(s.payload_kg, -c);
    L.mass = m;
    L.com = c;
  }
  return a;
}

Plant perturbed_plant(const Spec& spec, const std::array<double, kMaxArmDof>& q0, const CampaignSample& s) {
  Plant p = make_plant(spec, q0);
  p.arm = perturbed_arm(spec.arm, s);
  p.body = make_multibody(spec.vehicle.m_b, spec.vehicle.I_b, p.arm, spec.frames.gravity);
  p.m_arm = 0.0;
  for (const auto& L : p.arm.links) p.m_arm += L.mass;
  p.vehicle.A_b = p.vehicle.A_b.cwiseProduct(s.A_factor);
  p.vehicle.B_b = p.vehicle.B_b.cwiseProduct(s.B_factor);
  return p;
}

Scenario perturbed_scenario(const Scenario& sc, const CampaignSample& s) {
  Scenario r = sc;
  r.noise = campaign_noise(s.noise_scale, s.noise_seed);
  if (r.joints == JointMotion::random) {
    r.joint_amplitude = s.joint_amplitude;
    r.joint_seed = s.joint_seed;
  }
  if (r.wall) r.wall->k = s.k_wall;
  return r;
}

}  // namespace amcgen
