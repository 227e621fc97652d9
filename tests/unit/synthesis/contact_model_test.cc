#include "amcgen/synthesis/contact_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "amcgen/model/arm_dynamics.h"
#include "amcgen/model/arm_kinematics.h"
#include "contact_oracle.h"
#include "contact_pose.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using test::q_contact;
using test::rk4_peak;
using test::rk4_sampled_loop;
using test::Rk4Peak;
using test::spec;

double deg(double x) { return x * M_PI / 180.0; }

// ---------------------------------------------------------------------------------------------
// Hand cases of the damping ratio and the slow pole.

TEST(ContactModel, DampingRatioAndSlowPoleHandCases) {
  // Each value is one or two roundings of a short expression: 4 eps relative.
  EXPECT_NEAR(damping_ratio(1.0, 100.0, 20.0), 1.0, 4 * kEps);         // c = 2 sqrt(k m)
  EXPECT_NEAR(damping_ratio(2.0, 50.0, 5.0), 0.25, 4 * kEps);          // 5 / (2 * 10)
  EXPECT_NEAR(damping_ratio(0.5, 100.0, 85.0), 85.0 / (2.0 * std::sqrt(50.0)), 4 * kEps * 6.0);
  // (s + 1)(s + 2) = s^2 + 3 s + 2: slow pole -1.
  EXPECT_NEAR(slow_decay_rate(1.0, 2.0, 3.0), 1.0, 8 * kEps);
  // Underdamped: Re s = -c / (2 m) whatever k.
  EXPECT_NEAR(slow_decay_rate(2.0, 1000.0, 4.0), 1.0, 4 * kEps);
  // Critical: double root at -c / (2 m).
  EXPECT_NEAR(slow_decay_rate(1.0, 1.0, 2.0), 1.0, 4 * kEps);
  // Strongly overdamped, the slow root ~ k / c: (s + 1e-3)(s + 1e3) = s^2 + 1000.001 s + 1.
  // The cancellation-free form keeps it to a few eps (the naive one loses ~6 digits).
  EXPECT_NEAR(slow_decay_rate(1.0, 1.0, 1000.001), 1e-3, 8 * kEps * 1e-3);

  EXPECT_THROW(damping_ratio(0.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(damping_ratio(1.0, -1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(slow_decay_rate(1.0, 1.0, NAN), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// F_peak against a fine RK4 integration of the same ODE.

struct PeakCase {
  const char* name;
  double m, k_p, k_d, k_w, c_w, v0, delta;
};

TEST(ContactModel, PeakForceMatchesRk4) {
  const PeakCase cases[] = {
      {"underdamped, paper-like", 0.3, 100.0, 10.0, 1e4, 0.0, 0.1, 0.01},
      {"underdamped, paper gains", 0.3, 100.0, 85.0, 1e4, 0.0, 0.1, 0.01},
      {"underdamped, wall damping", 0.5, 300.0, 40.0, 1e4, 20.0, 0.2, 0.01},
      {"overdamped", 0.3, 100.0, 400.0, 1e4, 0.0, 0.1, 0.01},
      {"overdamped, wall damping", 0.2, 50.0, 300.0, 5e3, 30.0, 0.1, 0.01},
      {"peak at impact (large c_w)", 0.3, 100.0, 10.0, 1e4, 400.0, 0.1, 0.01},
      {"no reference offset", 1.0, 10.0, 50.0, 2e3, 0.0, 0.3, 0.0},
  };
  for (const PeakCase& pc : cases) {
    SCOPED_TRACE(pc.name);
    const ContactPeak cf = contact_peak_force(pc.m, pc.k_p, pc.k_d, pc.k_w, pc.c_w, pc.v0, pc.delta);
    // Integrate over the peak and a bit beyond (the first contact ends earlier if the arm bounces).
    const double t_end = std::isfinite(cf.t_peak) ? 3.0 * cf.t_peak + 1e-3 : 1.0;
    const int n = 20000;
    const Rk4Peak a = rk4_peak(pc.m, pc.k_p, pc.k_d, pc.k_w, pc.c_w, pc.v0, pc.delta, t_end, n);
    const Rk4Peak b = rk4_peak(pc.m, pc.k_p, pc.k_d, pc.k_w, pc.c_w, pc.v0, pc.delta, t_end, 2 * n);
    const double h = t_end / n;
    // Error budget of the sampled peak: (i) RK4's global error, estimated by step halving
    // (Richardson, error(h) ~ 16/15 |y_h - y_h/2| <= 2 |y_h - y_h/2|), carried through
    // F = k_w x + c_w x'; (ii) the peak lies within h/2 of a sample and F' = 0 there, so the sample
    // misses it by at most max|F''| (h/2)^2 / 2; (iii) rounding, 64 eps F.
    const double rk_err = 2.0 * (pc.k_w * std::abs(a.x_end - b.x_end) +
                                 pc.c_w * std::abs(a.v_end - b.v_end));
    const double tol = rk_err + a.Fdd_max * h * h / 8.0 + 64 * kEps * std::abs(cf.F_peak);
    EXPECT_NEAR(a.F_max, cf.F_peak, tol) << "F_peak " << cf.F_peak << " t_peak " << cf.t_peak;
    // The sampled maximum cannot exceed the true supremum (beyond RK4's error).
    EXPECT_LE(a.F_max, cf.F_peak + rk_err + 64 * kEps * cf.F_peak);
    // And the peak is a real one: well above the static force whenever t_peak > 0.
    if (cf.t_peak > 0.0 && std::isfinite(cf.t_peak)) {
      EXPECT_GT(cf.F_peak, cf.F_static);
    }
  }
}

// An overdamped loop with a slow approach never overshoots: F creeps up to F_static (t = inf).
TEST(ContactModel, PeakForceCreepingOverdamped) {
  const double m = 0.3, k_p = 100.0, k_d = 300.0, k_w = 1e4, v0 = 1e-4, delta = 0.01;
  const ContactPeak cf = contact_peak_force(m, k_p, k_d, k_w, 0.0, v0, delta);
  EXPECT_TRUE(std::isinf(cf.t_peak));
  EXPECT_NEAR(cf.F_peak, k_w * k_p * delta / (k_p + k_w), 4 * kEps * cf.F_peak);
  // The slow pole is ~ (k_p + k_w) / k_d = 34 1/s; after 1 s, F is within e^-34 of F_static.
  const Rk4Peak a = rk4_peak(m, k_p, k_d, k_w, 0.0, v0, delta, 1.0, 200000);
  EXPECT_LE(a.F_max, cf.F_peak * (1.0 + 1e-12));
  EXPECT_GE(a.F_max, cf.F_peak * (1.0 - 1e-9));
}

// The closed form is continuous through critical damping, where it switches from the atan2 to
// the atanh branch: the change over zeta_c = 1 +- 1e-7 is of the order of the change of the
// gain itself (|dF/dk_d| ~ F / k_d), not a jump.
TEST(ContactModel, PeakForceContinuousThroughCriticalDamping) {
  const double m = 0.3, k_p = 100.0, k_w = 1e4, v0 = 0.1, delta = 0.01;
  const double kd_crit = 2.0 * std::sqrt((k_p + k_w) * m);
  const double f_lo = contact_peak_force(m, k_p, kd_crit * (1 - 1e-7), k_w, 0.0, v0, delta).F_peak;
  const double f_mid = contact_peak_force(m, k_p, kd_crit, k_w, 0.0, v0, delta).F_peak;
  const double f_hi = contact_peak_force(m, k_p, kd_crit * (1 + 1e-7), k_w, 0.0, v0, delta).F_peak;
  EXPECT_GT(f_lo, f_mid);
  EXPECT_GT(f_mid, f_hi);
  EXPECT_NEAR(f_lo, f_mid, 1e-6 * f_mid);
  EXPECT_NEAR(f_hi, f_mid, 1e-6 * f_mid);
  // Symmetric difference quotients agree (no kink): second difference ~ F'' dk^2, tiny.
  EXPECT_NEAR(f_lo - f_mid, f_mid - f_hi, 1e-9 * f_mid);
}

// ---------------------------------------------------------------------------------------------
// Sampled loops: ZOH discretisation against RK4 over one period with the input held.

TEST(ContactModel, SampledSpectralRadiusMatchesRk4) {
  std::mt19937 rng(20261212);
  std::uniform_real_distribution<double> lm(std::log(0.02), std::log(2.0));
  std::uniform_real_distribution<double> lkp(std::log(1.0), std::log(1e3));
  std::uniform_real_distribution<double> lkd(std::log(0.1), std::log(100.0));
  const double T = 1.0 / 400.0;
  for (int trial = 0; trial < 40; ++trial) {
    const double m = std::exp(lm(rng)), kp = std::exp(lkp(rng)), kd = std::exp(lkd(rng));
    const bool contact = trial % 2 == 1;
    const double k_env = contact ? 1e4 : 0.0, c_env = contact ? 5.0 : 0.0;
    Eigen::Matrix2d Ad;
    Eigen::Vector2d Bd;
    zoh_mass_spring_damper(m, k_env, c_env, T, Ad, Bd);
    const double rho = sampled_pd_spectral_radius(Ad, Bd, kp, kd);
    // 2000 RK4 steps over T: per-step error ~ (|A_cl| h)^5 / 120 with |A_cl| h <= 0.03 here,
    // ~1e-10 relative per step, ~1e-7 after 2000; the spectral radius of a 2 x 2 can lose up to
    // the square root of that at a double eigenvalue, so 1e-3 relative is a safe bound.
    const Eigen::Matrix2d Phi = rk4_sampled_loop(m, k_env, c_env, kp, kd, T, 2000);
    // Entries first (no eigenvalue sensitivity): RK4's local error (|lambda| h)^5 / 120 with
    // |lambda| h <= 6e-3 here, times 2000 steps, is ~1e-10 of |Phi|; rounding adds ~2000 eps.
    const Eigen::Matrix2d Phi_zoh =
        Ad - Bd * Eigen::RowVector2d(kp, kd);
    EXPECT_LE((Phi_zoh - Phi).norm(), 1e-9 * std::max(1.0, Phi.norm()));
    const double rho_ref = test::spectral_radius_2x2(Phi);
    EXPECT_NEAR(rho, rho_ref, 1e-3 * std::max(rho_ref, 1e-3))
        << "m " << m << " kp " << kp << " kd " << kd << (contact ? " contact" : " free");
  }
}

// The continuous loop is stable for every k_d > 0, the sampled one is not: with m_e = 0.05 kg at
// 400 Hz, k_d = 45 N s/m gives k_d T / m = 2.25 > 2 and an eigenvalue outside the unit circle.
TEST(ContactModel, SampledLoopCatchesFastDamping) {
  Eigen::Matrix2d Ad;
  Eigen::Vector2d Bd;
  zoh_mass_spring_damper(0.05, 0.0, 0.0, 1.0 / 400.0, Ad, Bd);
  EXPECT_GT(sampled_pd_spectral_radius(Ad, Bd, 100.0, 45.0), 1.0);
  EXPECT_LT(sampled_pd_spectral_radius(Ad, Bd, 100.0, 10.0), 1.0);
  // Free plant: Ad = [1 T; 0 1], Bd = [T^2 / 2m; T / m] exactly (Pade is exact on nilpotents up
  // to rounding).
  const double T = 1.0 / 400.0;
  EXPECT_NEAR(Ad(0, 1), T, 4 * kEps * T);
  EXPECT_NEAR(Bd(0), T * T / 0.1, 8 * kEps * T * T / 0.1);
  EXPECT_NEAR(Bd(1), T / 0.05, 8 * kEps * T / 0.05);
}

// The trace and determinant the tuner's Jury conditions are written in (impedance_tune.cc) are
// those of the sampled loop matrix, here RK4's over one period: for Phi_rk4 = Phi + E (2 x 2),
// |tr E| <= sqrt(2) |E|_F and |det(Phi + E) - det Phi| <= |Phi|_F |E|_F + |E|_F^2, with
// |E|_F <= 1e-9 max(1, |Phi|) the entry bound checked in SampledSpectralRadiusMatchesRk4.
TEST(ContactModel, SampledTraceDetMatchRk4) {
  struct Case {
    double m, k_env, c_env, k_p, k_d;
  };
  const Case cases[] = {{0.3, 0.0, 0.0, 100.0, 85.0}, {0.05, 0.0, 0.0, 100.0, 45.0}, {0.5, 1e4, 5.0, 300.0, 40.0}};
  const double T = 1.0 / 400.0;
  for (const Case& c : cases) {
    Eigen::Matrix2d Ad;
    Eigen::Vector2d Bd;
    zoh_mass_spring_damper(c.m, c.k_env, c.c_env, T, Ad, Bd);
    double tr = 0.0, det = 0.0;
    sampled_pd_trace_det(Ad, Bd, c.k_p, c.k_d, tr, det);
    const Eigen::Matrix2d Phi = rk4_sampled_loop(c.m, c.k_env, c.c_env, c.k_p, c.k_d, T, 2000);
    const double e = 1e-9 * std::max(1.0, Phi.norm());
    EXPECT_NEAR(tr, Phi.trace(), std::sqrt(2.0) * e) << "m " << c.m << " k_env " << c.k_env;
    EXPECT_NEAR(det, Phi.determinant(), Phi.norm() * e + e * e) << "m " << c.m << " k_env " << c.k_env;
  }
}

// ---------------------------------------------------------------------------------------------
// Effective mass: the end effector's acceleration along e under a unit force along e, from rest
// and without gravity, is 1 / m_e. The joint inertia comes from RNE columns (not the CRBA M_m
// that effective_mass uses), so this checks the formula and the armature bookkeeping.

TEST(ContactModel, EffectiveMassIsInverseAccelerationUnderUnitForce) {
  const ArmModel& arm = spec().arm;
  const int n = arm.dof();
  std::mt19937 rng(7);
  BaseMotion rest;
  rest.g_b.setZero();
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) {
      std::uniform_real_distribution<double> u(arm.links[i].q_min, arm.links[i].q_max);
      q(i) = u(rng);
    }
    if (trial == 0) q = q_contact();
    Eigen::MatrixXd M(n, n);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < n; ++j) {
      const Eigen::VectorXd e_j = Eigen::VectorXd::Unit(n, j);
      M.col(j) = rne(arm, q, zero, e_j, rest).tau;
      M(j, j) += arm.links[j].armature;
    }
    const Eigen::Matrix3Xd J = arm_kinematics(arm, q).J_eb;
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(a);
      const Eigen::VectorXd qdd = M.partialPivLu().solve(J.transpose() * e);
      const double acc = e.dot(J * qdd);
      const double me = effective_mass(arm, q, e);
      // Both sides are a 3 x 3 solve of a matrix with condition ~1e2 (armature vs link inertia):
      // 1e3 eps relative with margin.
      EXPECT_NEAR(me * acc, 1.0, 1e3 * kEps) << "trial " << trial << " axis " << a;
    }
  }
}

TEST(ContactModel, EffectiveMassAtSingularPose) {
  const ArmModel& arm = spec().arm;
  // q0 = [0, 90, 0] deg: the arm hangs straight down along +Z_b (elbow straight, J singular).
  const Eigen::VectorXd q0 = Eigen::Vector3d(0.0, deg(90.0), 0.0);
  const Eigen::Matrix3Xd J = arm_kinematics(arm, q0).J_eb;
  EXPECT_LT(Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues()(2),
            1e-12 * J.norm());  // singular
  // Sideways the arm still moves: finite m_e through M^-1 (no J^-1 needed).
  const double my = effective_mass(arm, q0, Eigen::Vector3d::UnitY());
  EXPECT_GT(my, 0.0);
  EXPECT_TRUE(std::isfinite(my));
  // Along the straight arm it cannot: J^T e_z = 0.
  EXPECT_THROW(effective_mass(arm, q0, Eigen::Vector3d::UnitZ()), std::domain_error);
  EXPECT_THROW(effective_mass(arm, q0, Eigen::Vector3d::Zero()), std::invalid_argument);
  EXPECT_THROW(effective_mass(arm, Eigen::VectorXd::Zero(2), Eigen::Vector3d::UnitY()),
               std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// The paper's gains at the contact pose.

TEST(ContactModel, PaperGainsFiguresMatchTheReadmeTable) {
  const Spec& s = spec();
  const char* names[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const ImpedanceFigures f = impedance_figures(
        s.arm, q_contact(), Eigen::Vector3d::Unit(a), s.impedance.K_P(a, a), s.impedance.K_D(a, a),
        s.environment.k_wall, s.environment.wall_damping, kDefaultApproachSpeed, kDefaultDelta,
        s.implementation.rate_hz, s.frames.gravity);
    std::cout << "paper gains K_P = 100, K_D = 85, axis " << names[a] << ": m_e " << f.m_e
              << " kg, zeta_free " << f.zeta_free << ", settling " << f.settling_time_s
              << " s, F_peak " << f.F_peak_N << " N at " << f.t_peak_s << " s, zeta_contact "
              << f.zeta_contact << ", tau_peak " << f.tau_peak_Nm << " N m (joint "
              << f.tau_joint + 1 << "), rho_free " << f.rho_free << ", -min Re z_free "
              << f.nyquist_free << ", rho_contact "
              << f.rho_contact << "\n";
    const std::string p = std::string("paper_") + names[a] + "_";
    RecordProperty(p + "m_e", std::to_string(f.m_e));
    RecordProperty(p + "F_peak_N", std::to_string(f.F_peak_N));
    RecordProperty(p + "settling_s", std::to_string(f.settling_time_s));
    RecordProperty(p + "zeta_contact", std::to_string(f.zeta_contact));
    RecordProperty(p + "rho_free", std::to_string(f.rho_free));
    // The README's paper-gains rows (design/specs/ducted_fan_am.yaml's K_P = 100 I, K_D = 85 I).
    const test::ReadmeImpedanceRow& row = test::kReadmePaper[a];
    ASSERT_EQ(s.impedance.K_P(a, a), row.K_P);
    ASSERT_EQ(s.impedance.K_D(a, a), row.K_D);
    test::expect_printed(f.m_e, row.m_e, 1e-3, "m_e");
    test::expect_printed(f.settling_time_s, row.settling_s, 1e-2, "settling time");
    test::expect_printed(f.F_peak_N, row.F_peak_N, 1e-2, "first impact");
    test::expect_printed(f.zeta_contact, row.zeta_contact, 1e-3, "zeta contact");
    test::expect_printed(100.0 * f.tau_ratio, row.torque_percent, 1.0, "torque / limit");
    test::expect_printed(f.rho_contact, row.rho_contact, 1e-3, "rho contact");
    // Identities the figures must obey whatever the numbers are (a few roundings each).
    EXPECT_NEAR(f.zeta_free, 85.0 / (2.0 * std::sqrt(100.0 * f.m_e)), 8 * kEps * f.zeta_free);
    EXPECT_NEAR(f.settling_time_s * f.decay_rate, 4.0, 8 * kEps * 4.0);
    EXPECT_GE(f.F_peak_N, f.F_static_N);
  }
  for (int i = 0; i < 3; ++i)
    test::expect_printed(q_contact()(i) * 180 / M_PI, test::kReadmeQContactDeg[i], 0.1, "q_contact (deg)");
}

TEST(ContactModel, BadInputThrows) {
  const Spec& s = spec();
  EXPECT_THROW(impedance_figures(s.arm, q_contact(), Eigen::Vector3d::UnitY(), 100.0, -1.0, 1e4,
                                 0.0, 0.1, 0.01, 400.0, 9.81),
               std::invalid_argument);
  EXPECT_THROW(impedance_figures(s.arm, q_contact(), Eigen::Vector3d::UnitY(), 100.0, 85.0, 1e4,
                                 0.0, 0.1, 0.01, 0.0, 9.81),
               std::invalid_argument);
  EXPECT_THROW(contact_peak_force(1.0, 1.0, 1.0, 1.0, 0.0, -0.1, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace amcgen
