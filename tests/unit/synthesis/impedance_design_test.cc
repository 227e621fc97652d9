#include "amcgen/synthesis/impedance_design.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "amcgen/model/arm_dynamics.h"
#include "amcgen/model/arm_kinematics.h"
#include "contact_oracle.h"
#include "contact_pose.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using test::spec;

const ImpedanceDesign& design() {
  static const ImpedanceDesign d = design_impedance(spec());
  return d;
}

const Condition* find(const ImpedanceDesign& d, const std::string& name, const std::string& channel) {
  for (const Condition& c : d.checks)
    if (c.name == name && c.channel == channel) return &c;
  return nullptr;
}

TEST(ImpedanceDesign, ContactPoseIsTheSpecsReach) {
  const ImpedanceDesign& d = design();
  EXPECT_EQ(d.source, "tuned");  // the default spec tunes from the paper's gains
  Spec imported = spec();
  imported.impedance.tune.reset();
  const ImpedanceDesign di = design_impedance(imported);
  EXPECT_EQ(di.source, "spec");
  EXPECT_EQ(di.gains.K_P, spec().impedance.K_P);
  // Inverse kinematics converges to 1e-6 m (planner.h).
  EXPECT_LE((arm_kinematics(spec().arm, d.q_contact).p_e - spec().impedance.contact_b).norm(), 1e-6);
}

// Effective mass from first principles: the joint inertia column by column from Newton-Euler
// (M e_j = rne(q, 0, e_j) without gravity, plus the armature), m_e = 1 / (e^T J M^-1 J^T e).
// contact_model.cc uses the composite-body M_m and a Cholesky factor instead.
double effective_mass_rne(const Eigen::Vector3d& q, const Eigen::Vector3d& e) {
  const ArmModel& arm = spec().arm;
  BaseMotion rest;
  rest.g_b.setZero();
  Eigen::Matrix3d M;
  for (int j = 0; j < 3; ++j) {
    M.col(j) = rne(arm, q, Eigen::Vector3d::Zero(), Eigen::Vector3d::Unit(j), rest).tau;
    M(j, j) += arm.links[static_cast<std::size_t>(j)].armature;
  }
  const Eigen::Matrix3d J = arm_kinematics(arm, q).J_eb;
  return 1.0 / e.dot(J * M.partialPivLu().solve(J.transpose() * e));
}

// The figures of one axis against the README's table and against independent models: m_e from
// Newton-Euler, the free-space settling time from the roots of m_e s^2 + k_d s + k_p, the first
// impact from an RK4 integration of the contact ODE, the sampled contact loop's spectral radius from
// RK4 over one period, the torque ratio from J^T e and g_m at the pose.
void expect_axis(const ImpedanceDesign& d, int a, double kp, double kd, const ImpedanceFigures& f,
                 const test::ReadmeImpedanceRow& row) {
  const Spec& s = spec();
  const Eigen::Vector3d e = Eigen::Vector3d::Unit(a);
  test::expect_printed(kp, row.K_P, 0.1, "K_P");
  test::expect_printed(kd, row.K_D, 0.1, "K_D");
  test::expect_printed(f.m_e, row.m_e, 1e-3, "m_e");
  test::expect_printed(f.settling_time_s, row.settling_s, 1e-2, "settling time");
  test::expect_printed(f.F_peak_N, row.F_peak_N, 1e-2, "first impact");
  test::expect_printed(f.zeta_contact, row.zeta_contact, 1e-3, "zeta contact");
  test::expect_printed(100.0 * f.tau_ratio, row.torque_percent, 1.0, "torque / limit");
  test::expect_printed(f.rho_contact, row.rho_contact, 1e-3, "rho contact");

  // m_e: both are a 3 x 3 solve of a matrix with condition ~1e2: 1e3 eps relative.
  const double m = effective_mass_rne(d.q_contact, e);
  EXPECT_NEAR(f.m_e, m, 1e3 * kEps * m);
  // Settling 4 / sigma, sigma = |Re| of the slower root of m s^2 + k_d s + k_p (the textbook
  // quadratic formula; at zeta ~ 5 it cancels ~2 digits, so 1e-12 relative).
  const double disc = kd * kd - 4.0 * m * kp;
  const double sigma = disc > 0 ? (kd - std::sqrt(disc)) / (2.0 * m) : kd / (2.0 * m);
  EXPECT_NEAR(f.settling_time_s, 4.0 / sigma, 1e-12 * 4.0 / sigma);
  // First impact: 20000 RK4 steps over 3 t_peak, as ContactModel.PeakForceMatchesRk4; the sampled
  // maximum is within RK4's error and max|F''| (h/2)^2 / 2 of the supremum, 1e-6 relative here.
  const double k_w = s.environment.k_wall, c_w = s.environment.wall_damping;
  const double t_end = 3.0 * f.t_peak_s;
  ASSERT_TRUE(std::isfinite(t_end) && t_end > 0.0);
  const test::Rk4Peak pk = test::rk4_peak(m, kp, kd, k_w, c_w, d.v0, kDefaultDelta, t_end, 20000);
  EXPECT_NEAR(f.F_peak_N, pk.F_max, 1e-6 * pk.F_max);
  // Sampled contact loop: RK4's Phi is exact to ~1e-9 (ContactModel.SampledSpectralRadiusMatchesRk4);
  // the contact poles are a complex pair (zeta_c < 1), whose modulus is well conditioned.
  const double T = 1.0 / s.implementation.rate_hz;
  const Eigen::Matrix2d Phi = test::rk4_sampled_loop(m, k_w, c_w, kp, kd, T, 2000);
  EXPECT_NEAR(f.rho_contact, test::spectral_radius_2x2(Phi), 1e-7);
  // Torque at the peak: max_i (|(J^T e)_i| F_peak + |g_m,i|) / tau_max,i, level platform.
  const Eigen::Vector3d JTe = arm_kinematics(s.arm, d.q_contact).J_eb.transpose() * e;
  const Eigen::VectorXd g = g_m(s.arm, d.q_contact, Eigen::Vector3d(0, 0, s.frames.gravity));
  double ratio = 0.0;
  for (int i = 0; i < 3; ++i)
    ratio = std::max(ratio, (std::abs(JTe(i)) * pk.F_max + std::abs(g(i))) /
                                s.arm.links[static_cast<std::size_t>(i)].tau_max);
  EXPECT_NEAR(f.tau_ratio, ratio, 1e-6 * ratio);
}

TEST(ImpedanceDesign, FiguresMatchTheReadmeTableAndIndependentModels) {
  const ImpedanceDesign& d = design();
  for (int i = 0; i < 3; ++i)
    test::expect_printed(d.q_contact(i) * 180 / M_PI, test::kReadmeQContactDeg[i], 0.1, "q_contact (deg)");
  EXPECT_EQ(d.v0, 0.1);  // the README's approach speed
  for (int a = 0; a < 3; ++a) {
    SCOPED_TRACE(a);
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(a);
    {
      SCOPED_TRACE("tuned");
      expect_axis(d, a, e.dot(d.gains.K_P * e), e.dot(d.gains.K_D * e), d.axis[static_cast<std::size_t>(a)],
                  test::kReadmeTuned[a]);
    }
    {
      SCOPED_TRACE("paper");
      expect_axis(d, a, 100.0, 85.0, d.paper_axis[static_cast<std::size_t>(a)], test::kReadmePaper[a]);
    }
  }
  // README: the tuned y axis meets zeta_contact >= 0.7 where the paper's gains do not.
  EXPECT_GE(d.axis[1].zeta_contact, 0.7 * (1 - 1e-8));
  EXPECT_LT(d.paper_axis[1].zeta_contact, 0.7);
}

// The spec with imported gains (no tuning): the design's checks for gains whose outcome is known
// independently of the design's own figures.
ImpedanceDesign imported(double kp, double kd) {
  Spec s = spec();
  s.impedance.tune.reset();
  s.impedance.K_P = kp * Eigen::Matrix3d::Identity();
  s.impedance.K_D = kd * Eigen::Matrix3d::Identity();
  return design_impedance(s);
}

TEST(ImpedanceDesign, PaperGainsPassEveryCheck) {
  // README: the paper's gains meet F_max (4.75 N < 5 N along y_b), their sampled loops are stable
  // (rho_contact 0.61-0.82) and K_P = 100 is below what the platform holds (206.9 N/m).
  const ImpedanceDesign d = imported(100.0, 85.0);
  EXPECT_EQ(d.source, "spec");
  for (const Condition& c : d.checks) EXPECT_TRUE(c.holds) << c.name << " (" << c.channel << "): " << c.why;
  EXPECT_TRUE(d.pass);
}

TEST(ImpedanceDesign, HardImpactFailsTheForceCheck) {
  // K_D = 20 N s/m: the RK4 contact integration along y_b at the design's m_e gives a first impact
  // above F_max = 5 N, so the design must fail on that check.
  const ImpedanceDesign d = imported(100.0, 20.0);
  const double m = effective_mass_rne(d.q_contact, Eigen::Vector3d::UnitY());
  const test::Rk4Peak pk = test::rk4_peak(m, 100.0, 20.0, spec().environment.k_wall, spec().environment.wall_damping,
                                          0.1, kDefaultDelta, 0.05, 20000);
  ASSERT_GT(pk.F_max, 5.0 * 1.01);
  const Condition* f = find(d, "first impact <= F_max", "y_b");
  ASSERT_NE(f, nullptr);
  EXPECT_FALSE(f->holds) << f->why;
  EXPECT_FALSE(d.pass);
}

TEST(ImpedanceDesign, FastDampingFailsTheSampledFreeLoopCheck) {
  // K_D = 400 N s/m on the lightest axis z_b (m_e 0.230 kg): k_d T / m_e = 4.3 > 2 at 400 Hz, and
  // RK4's sampled free loop has an eigenvalue outside the unit circle.
  const ImpedanceDesign d = imported(100.0, 400.0);
  const double m = effective_mass_rne(d.q_contact, Eigen::Vector3d::UnitZ());
  const Eigen::Matrix2d Phi =
      test::rk4_sampled_loop(m, 0.0, 0.0, 100.0, 400.0, 1.0 / spec().implementation.rate_hz, 2000);
  ASSERT_GT(test::spectral_radius_2x2(Phi), 1.01);
  const Condition* c = find(d, "sampled impedance loop stable in free space", "z_b");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->holds) << c->why;
  EXPECT_FALSE(d.pass);
}

TEST(ImpedanceDesign, StiffPushFailsThePlatformHoldCheck) {
  // K_P = 300 N/m pushes k_w K_P delta / (k_w + K_P) = 2.9 N in steady contact, against the ~2.0 N
  // the platform holds at this pose (README: K_P <= 206.9 N/m).
  const ImpedanceDesign d = imported(300.0, 85.0);
  const Condition* c = find(d, "platform holds the arm and the steady contact force", "all");
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->holds) << c->why;
  EXPECT_FALSE(d.pass);
}

TEST(ImpedanceDesign, PlatformHoldIsAffineInTheForceAndTightAtFHold) {
  // u(F) = u_g + F du: u_static and u_peak lie on one line through u_gravity, and the largest
  // channel at F_hold equals the allowed fraction (the inputs are O(1), so 1e-12 is round-off).
  const ImpedanceDesign& d = design();
  const double Fs = d.axis[1].F_static_N, Fp = d.axis[1].F_peak_N;
  ASSERT_GT(Fp, Fs);
  const Eigen::Vector4d du = (d.platform.u_peak - d.platform.u_static) / (Fp - Fs);
  EXPECT_LE((d.platform.u_gravity + Fs * du - d.platform.u_static).norm(), 1e-12);
  ASSERT_TRUE(std::isfinite(d.platform.F_hold_N));
  EXPECT_NEAR((d.platform.u_gravity + d.platform.F_hold_N * du).cwiseAbs().maxCoeff(), kHoldInputFraction, 1e-12);
  // README: K_P <= 206.9 N/m from the roll authority of the whole vehicle (eq. (5) read as identified on
  // it), the arm's weight takes 0.232 of the roll range and the tuned gains' 2.01 N steady push brings it
  // to 0.596 of the allowed 0.6.
  test::expect_printed(d.platform.K_P_hold, 206.9, 0.1, "K_P_hold");
  test::expect_printed(d.platform.u_gravity.cwiseAbs().maxCoeff(), 0.232, 1e-3, "u_gravity");
  test::expect_printed(Fs, 2.01, 1e-2, "F_static");
  test::expect_printed(d.platform.u_static.cwiseAbs().maxCoeff(), 0.596, 1e-3, "u_static");
  // The wall's push along -y_b on an arm below the body rolls the platform: only u_rol is needed.
  EXPECT_GT(std::abs(du(1)), 100.0 * (std::abs(du(0)) + std::abs(du(2)) + std::abs(du(3))));
}

TEST(ImpedanceDesign, TunedGainsStayWithinWhatThePlatformHolds) {
  const ImpedanceDesign& d = design();
  EXPECT_EQ(d.source, "tuned");
  ASSERT_TRUE(d.tune.has_value());
  ASSERT_TRUE(std::isfinite(d.platform.K_P_hold));
  for (int i = 0; i < 3; ++i) EXPECT_LE(d.gains.K_P(i, i), d.platform.K_P_hold * (1 + 1e-9)) << i;
}

TEST(ImpedanceDesign, UnreachableContactPoseNamesTheKey) {
  Spec s = spec();
  s.impedance.contact_b = Eigen::Vector3d(0, 0.8, 0.2);
  try {
    design_impedance(s);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("impedance.contact_b"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace amcgen
