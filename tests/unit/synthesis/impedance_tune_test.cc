#include "amcgen/synthesis/impedance_tune.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>

#include "amcgen/model/spec.h"
#include "contact_pose.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using test::q_contact;
using test::spec;


// ---------------------------------------------------------------------------------------------
// Tuning.

struct GridBest {
  double ts = std::numeric_limits<double>::infinity();
  double kp = 0.0, kd = 0.0;
};

bool meets(const ImpedanceFigures& f, double kp, double kd, const ImpedanceTune& lim, double F_max,
           double zeta_min, double tol) {
  return f.F_peak_N <= F_max * (1 + tol) && f.tau_ratio <= 1 + tol &&
         f.zeta_contact >= zeta_min * (1 - tol) && f.rho_free < 1.0 &&
         f.nyquist_free <= kDefaultRhoMax + tol &&
         f.rho_contact <= kDefaultRhoMax + tol &&
         (!lim.zeta_max || f.zeta_free <= *lim.zeta_max * (1 + tol)) &&
         (!lim.settling_time_max || f.settling_time_s <= *lim.settling_time_max * (1 + tol)) &&
         (!lim.K_P_max || kp <= *lim.K_P_max * (1 + tol)) &&
         (!lim.K_D_max || kd <= *lim.K_D_max * (1 + tol));
}

// Relative slack of the re-check: Ipopt's constr_viol_tol is 1e-10 on O(1) scaled constraints,
// so a converged point may exceed a limit by ~1e-10 relative; 1e-8 (the tuner's own re-check).
constexpr double kFeas = 1e-8;

// The best point of a 120 x 120 log grid (k_p 0.1 .. 1e4 N/m, k_d 0.1 .. 1e3 N s/m) that meets
// every limit exactly (tol 0), by settling time. A grid can only do worse than the true optimum,
// so Ipopt's answer must settle at least as fast; and when Ipopt reports infeasible the grid
// must find nothing either.
GridBest grid_best(int a, const ImpedanceTune& lim, const ImpedanceTuneResult& r) {
  const Spec& s = spec();
  const ContactAxis ax =
      contact_axis(s.arm, q_contact(), Eigen::Vector3d::Unit(a), s.environment.k_wall,
                   s.environment.wall_damping, r.v0, kDefaultDelta, s.implementation.rate_hz,
                   s.frames.gravity);
  GridBest g;
  const int N = 120;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) {
      const double kp = std::pow(10.0, -1.0 + 5.0 * i / (N - 1));
      const double kd = std::pow(10.0, -1.0 + 4.0 * j / (N - 1));
      const ImpedanceFigures f = impedance_figures(ax, kp, kd);
      if (meets(f, kp, kd, lim, r.F_max, r.zeta_min, 0.0) && f.settling_time_s < g.ts)
        g = {f.settling_time_s, kp, kd};
    }
  return g;
}

void expect_meets_all(const ImpedanceTuneResult& r, const ImpedanceTune& lim) {
  const Spec& s = spec();
  for (int a = 0; a < 3; ++a) {
    SCOPED_TRACE(a);
    const double kp = r.K_P(a, a), kd = r.K_D(a, a);
    const ImpedanceFigures f = impedance_figures(
        s.arm, q_contact(), Eigen::Vector3d::Unit(a), kp, kd, s.environment.k_wall,
        s.environment.wall_damping, r.v0, kDefaultDelta, s.implementation.rate_hz, s.frames.gravity);
    EXPECT_TRUE(meets(f, kp, kd, lim, r.F_max, r.zeta_min, kFeas))
        << "F_peak " << f.F_peak_N << " zeta_c " << f.zeta_contact << " rho " << f.rho_free << ", "
        << f.rho_contact << " tau " << f.tau_ratio;
    EXPECT_NEAR(f.settling_time_s, r.axis_figures[a].settling_time_s,
                8 * kEps * f.settling_time_s);
    EXPECT_FALSE(r.active[a].empty()) << "an optimum of this problem has an active limit";
  }
  EXPECT_TRUE(r.K_P.isDiagonal());
  EXPECT_TRUE(r.K_D.isDiagonal());
}

ImpedanceTuneResult tune(const ImpedanceTune& lim) {
  const Spec& s = spec();
  return tune_impedance(s.arm, q_contact(), lim, s.environment.k_wall, s.environment.wall_damping,
                        s.implementation.rate_hz, s.frames.gravity,
                        ImpedanceGains{s.impedance.K_P, s.impedance.K_D});
}

// All defaults: F_max 5 N, zeta_min 0.7, v0 0.1 m/s; shared by the tests below (each tuning
// takes a fraction of a second).
const ImpedanceTuneResult& default_result() {
  static const ImpedanceTuneResult r = tune(ImpedanceTune{});
  return r;
}

TEST(ImpedanceTune, DefaultLimitsFeasibleOptimalAndTight) {
  const ImpedanceTune lim;
  const ImpedanceTuneResult& r = default_result();
  ASSERT_TRUE(r.feasible) << r.why;
  EXPECT_EQ(r.F_max, kDefaultFMax);
  EXPECT_EQ(r.zeta_min, kDefaultZetaMin);
  EXPECT_EQ(r.v0, kDefaultApproachSpeed);
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const ImpedanceFigures& f = r.axis_figures[a];
    std::cout << "tuned (defaults) axis " << names[a] << ": k_p " << r.K_P(a, a) << " N/m, k_d "
              << r.K_D(a, a) << " N s/m, m_e " << f.m_e << " kg, zeta_free " << f.zeta_free
              << ", settling " << f.settling_time_s << " s, F_peak " << f.F_peak_N
              << " N, zeta_contact " << f.zeta_contact << ", tau_peak " << f.tau_peak_Nm
              << " N m, rho_free " << f.rho_free << ", -min Re z_free " << f.nyquist_free
              << ", rho_contact " << f.rho_contact
              << "; active: " << r.active[a] << " (ipopt " << r.axis_status[a] << ")\n";
    RecordProperty(std::string("tuned_") + names[a] + "_k_p", std::to_string(r.K_P(a, a)));
    RecordProperty(std::string("tuned_") + names[a] + "_k_d", std::to_string(r.K_D(a, a)));
  }
  expect_meets_all(r, lim);

  // Global check of the local solver: no grid point meets every limit and settles faster.
  for (int a = 0; a < 3; ++a) {
    const GridBest g = grid_best(a, lim, r);
    EXPECT_LE(r.axis_figures[a].settling_time_s, g.ts * (1 + 1e-9))
        << "axis " << a << ": grid found k_p " << g.kp << ", k_d " << g.kd;
  }
}

// KKT-ish: along the contact normal y the force limit binds; tightening it must slow settling
// and loosening it must not.
TEST(ImpedanceTune, TighterForceLimitSlowsSettling) {
  ImpedanceTune lim;
  const ImpedanceTuneResult& r5 = default_result();
  ASSERT_TRUE(r5.feasible) << r5.why;
  ASSERT_NE(r5.active[1].find("F_peak"), std::string::npos) << r5.active[1];
  lim.F_max = 4.0;
  const ImpedanceTuneResult r4 = tune(lim);
  ASSERT_TRUE(r4.feasible) << r4.why;
  expect_meets_all(r4, lim);
  EXPECT_GT(r4.axis_figures[1].settling_time_s, r5.axis_figures[1].settling_time_s * (1 + 1e-6));
  EXPECT_NEAR(r4.axis_figures[1].F_peak_N, 4.0, 1e-6 * 4.0);  // still tight
  lim.F_max = 6.0;
  const ImpedanceTuneResult r6 = tune(lim);
  ASSERT_TRUE(r6.feasible) << r6.why;
  EXPECT_LT(r6.axis_figures[1].settling_time_s, r5.axis_figures[1].settling_time_s * (1 + 1e-9));
}

TEST(ImpedanceTune, OptionalLimitsAreHonoured) {
  // Limits placed against the default optimum (computed here, not quoted): K_P_max 10 % below its
  // stiffness on x and z, K_D_max 10 % below its damping on y, zeta_max and settling_time_max 20 %
  // above its largest values. Each cut axis must move to its bound, and every limit must hold.
  const ImpedanceTuneResult& r0 = default_result();
  ASSERT_TRUE(r0.feasible) << r0.why;
  ImpedanceTune lim;
  const double kp_max = 0.9 * std::min(r0.K_P(0, 0), r0.K_P(2, 2));
  const double kd_max = 0.9 * r0.K_D(1, 1);
  double zeta = 0.0, ts = 0.0;
  for (int a = 0; a < 3; ++a) {
    zeta = std::max(zeta, r0.axis_figures[a].zeta_free);
    ts = std::max(ts, r0.axis_figures[a].settling_time_s);
  }
  lim.K_P_max = kp_max;
  lim.K_D_max = kd_max;
  lim.zeta_max = 1.2 * zeta;
  lim.settling_time_max = 1.2 * ts;
  std::cout << "default optimum: k_p " << r0.K_P.diagonal().transpose() << " N/m, k_d " << r0.K_D.diagonal().transpose()
            << " N s/m; limits K_P_max " << kp_max << ", K_D_max " << kd_max << ", zeta_max " << *lim.zeta_max
            << ", settling_time_max " << *lim.settling_time_max << " s\n";
  const ImpedanceTuneResult r = tune(lim);
  ASSERT_TRUE(r.feasible) << r.why;
  expect_meets_all(r, lim);
  for (int a = 0; a < 3; ++a) {
    EXPECT_LE(r.axis_figures[a].settling_time_s, grid_best(a, lim, r).ts * (1 + 1e-9));
    EXPECT_LE(r.K_P(a, a), kp_max);  // bounds are honoured exactly (bound_relax_factor 0)
    EXPECT_LE(r.K_D(a, a), kd_max);
    std::cout << "optional limits, axis " << a << ": k_p " << r.K_P(a, a) << ", k_d " << r.K_D(a, a)
              << ", settling " << r.axis_figures[a].settling_time_s << " s; active: " << r.active[a]
              << "\n";
  }
  // The cuts bind: the default optimum is out of reach on those axes, so they settle slower.
  for (int a : {0, 2}) EXPECT_GT(r.axis_figures[a].settling_time_s, r0.axis_figures[a].settling_time_s * (1 + 1e-6)) << a;
  EXPECT_GT(r.axis_figures[1].settling_time_s, r0.axis_figures[1].settling_time_s * (1 + 1e-6));
}

TEST(ImpedanceTune, InfeasibleLimitsAreReported) {
  ImpedanceTune lim;
  lim.F_max = 0.05;  // below what any sampled-stable damping can hold at 0.1 m/s into 1e4 N/m
  const ImpedanceTuneResult r = tune(lim);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.why.find("F_peak"), std::string::npos) << r.why;
  EXPECT_NE(r.why.find("0.05"), std::string::npos) << r.why;
  // The diagnosis: what F_peak the other limits (zeta_c, the sampled-loop margin) allow; about
  // k_w v0 T / 2 = 1.25 N, the impact force when k_d is as large as the sampled loop permits.
  EXPECT_NE(r.why.find("the other limits allow F_peak >="), std::string::npos) << r.why;
  for (int a = 0; a < 3; ++a) EXPECT_TRUE(std::isinf(grid_best(a, lim, r).ts)) << a;
  std::cout << "F_max 0.05 N: " << r.why << "\n";

  ImpedanceTune lim2;
  lim2.settling_time_max = 0.01;  // 10 ms with k_p limited by the force bound
  const ImpedanceTuneResult r2 = tune(lim2);
  EXPECT_FALSE(r2.feasible);
  EXPECT_NE(r2.why.find("settling"), std::string::npos) << r2.why;
}

TEST(ImpedanceTune, BadInputThrows) {
  const Spec& s = spec();
  ImpedanceTune lim;
  lim.F_max = -1.0;
  EXPECT_THROW(tune_impedance(s.arm, q_contact(), lim, 1e4, 0.0, 400.0, 9.81),
               std::invalid_argument);
  EXPECT_THROW(tune_impedance(s.arm, q_contact(), ImpedanceTune{}, 0.0, 0.0, 400.0, 9.81),
               std::invalid_argument);
}

TEST(ImpedanceTune, SpecOverloadUsesSpecStartAndLimits) {
  const ImpedanceTuneResult r = tune_impedance(spec(), q_contact());
  ASSERT_TRUE(r.feasible) << r.why;
  const ImpedanceTuneResult& r2 = default_result();
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(r.axis_figures[a].settling_time_s, r2.axis_figures[a].settling_time_s,
                1e-9 * r2.axis_figures[a].settling_time_s);
}

}  // namespace
}  // namespace amcgen
