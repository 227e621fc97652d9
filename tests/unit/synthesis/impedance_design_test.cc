#include "amcgen/synthesis/impedance_design.h"

#include <gtest/gtest.h>

#include <limits>

#include "amcgen/model/arm_kinematics.h"

namespace amcgen {
namespace {

const Spec& spec() {
  static const Spec s = load_spec(std::string(AMCGEN_SOURCE_DIR) + "/design/specs/ducted_fan_am.yaml");
  return s;
}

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

TEST(ImpedanceDesign, FiguresAreThoseOfTheTunersModelPerAxis) {
  // The design's per-axis figures must be impedance_figures at the same pose with e^T K e.
  const ImpedanceDesign& d = design();
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(i);
    const ImpedanceFigures f = impedance_figures(spec().arm, d.q_contact, e, e.dot(d.gains.K_P * e),
                                                 e.dot(d.gains.K_D * e), spec().environment.k_wall,
                                                 spec().environment.wall_damping, d.v0, kDefaultDelta,
                                                 spec().implementation.rate_hz, spec().frames.gravity);
    EXPECT_EQ(f.F_peak_N, d.axis[static_cast<std::size_t>(i)].F_peak_N);
    EXPECT_EQ(f.rho_contact, d.axis[static_cast<std::size_t>(i)].rho_contact);
    // The paper's gains at the same pose: 100 and 85 along every axis.
    const ImpedanceFigures p = impedance_figures(spec().arm, d.q_contact, e, 100.0, 85.0, spec().environment.k_wall,
                                                 spec().environment.wall_damping, d.v0, kDefaultDelta,
                                                 spec().implementation.rate_hz, spec().frames.gravity);
    EXPECT_EQ(p.zeta_free, d.paper_axis[static_cast<std::size_t>(i)].zeta_free);
  }
}

TEST(ImpedanceDesign, ChecksDecideOnTheirFigures) {
  const ImpedanceDesign& d = design();
  const Condition* f = find(d, "first impact <= F_max", "y_b");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->holds, d.axis[1].F_peak_N <= d.F_max);
  for (const char* ax : {"x_b", "y_b", "z_b"}) {
    ASSERT_NE(find(d, "sampled impedance loop stable in free space", ax), nullptr) << ax;
    ASSERT_NE(find(d, "sampled impedance loop stable in contact", ax), nullptr) << ax;
  }
  const Condition* hold = find(d, "platform holds the arm and the steady contact force", "all");
  ASSERT_NE(hold, nullptr);
  EXPECT_EQ(hold->holds, d.platform.u_static.cwiseAbs().maxCoeff() <= kHoldInputFraction);
  bool all = true;
  for (const Condition& c : d.checks) all = all && c.holds;
  EXPECT_EQ(d.pass, all);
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
