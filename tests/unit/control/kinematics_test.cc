// control's fixed-size kinematics and Newton-Euler (the flight code's) against model/'s general
// implementations (arm_kinematics.cc, arm_dynamics.cc; themselves checked against KDL), on seeded
// random poses of the design spec's arm and of a 6-joint arm.
#include "amcgen/control/kinematics.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "amcgen/control/newton_euler.h"
#include "amcgen/model/arm_dynamics.h"
#include "amcgen/model/arm_kinematics.h"
#include "amcgen/model/spec.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {


const ArmModel& paper_arm() {
  static const ArmModel a = load_spec(std::string(AMCGEN_SOURCE_DIR) + "/design/specs/ducted_fan_am.yaml").arm;
  return a;
}

// A 6-joint arm with offsets, twists and off-axis centres of mass: every term of the recursions is exercised.
ArmModel six_joint_arm() {
  ArmModel a;
  a.base_rotation_z = 0.3;
  a.base_offset = Eigen::Vector3d(0.02, -0.01, 0.05);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int i = 0; i < kMaxArmDof; ++i) {
    ArmLink L;
    L.a = 0.1 + 0.05 * U(rng);
    L.alpha = 1.2 * U(rng);
    L.d = 0.05 * U(rng);
    L.theta_offset = 0.5 * U(rng);
    L.q_min = -2.0;
    L.q_max = 2.0;
    L.mass = 0.2 + 0.1 * U(rng);
    L.com = Eigen::Vector3d(0.03 * U(rng), 0.02 * U(rng), 0.01 * U(rng));
    const Eigen::Matrix3d B = Eigen::Matrix3d::NullaryExpr([&] { return 1e-3 * U(rng); });
    L.inertia = B * B.transpose() + 1e-4 * Eigen::Matrix3d::Identity();
    a.links.push_back(L);
  }
  return a;
}

JointVector random_joints(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  JointVector v(n);
  for (int i = 0; i < n; ++i) v(i) = scale * U(rng);
  return v;
}

// Both sides are the same formulas in the same order up to the container types, so they agree to a
// few roundings of the sizes involved: 16 eps of the reach (frames and J), and of reach * rate^2 (Jdot).
void check_kinematics(const ArmModel& arm, unsigned seed) {
  std::mt19937 rng(seed);
  const int n = arm.dof();
  for (int trial = 0; trial < 200; ++trial) {
    const JointVector q = random_joints(rng, n, 2.0), qd = random_joints(rng, n, 3.0);
    ArmPoint k;
    arm_point(arm, q, qd, k);
    const ArmKinematics ref = arm_kinematics(arm, q);
    const double reach = 1.0 + ref.p_e.norm();
    EXPECT_LE((k.p_e - ref.p_e).norm(), 16 * kEps * reach) << "trial " << trial;
    EXPECT_LE((k.J - ref.J_eb).norm(), 16 * kEps * reach * n) << "trial " << trial;
    EXPECT_LE((k.J_dot - J_eb_dot(arm, q, qd)).norm(), 16 * kEps * reach * n * (1.0 + qd.squaredNorm()))
        << "trial " << trial;
    EXPECT_LE((k.pd_e - ref.J_eb * qd).norm(), 16 * kEps * reach * n * (1.0 + qd.norm())) << "trial " << trial;
    for (int i = 0; i <= n; ++i)
      EXPECT_LE((k.T[static_cast<std::size_t>(i)].matrix() - ref.T_b_i[static_cast<std::size_t>(i)].matrix()).norm(),
                16 * kEps * reach);
  }
}

TEST(ControlKinematics, FramesJacobianAndItsRateAgreeWithTheModel) {
  check_kinematics(paper_arm(), 1);
  check_kinematics(six_joint_arm(), 2);
}

TEST(ControlKinematics, RotationAgreesWithTheModel) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-M_PI, M_PI);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d Phi(U(rng), 0.5 * U(rng), U(rng));
    // The same expression: equal to the last bit.
    EXPECT_EQ(rotation_nb(Phi), R_nb(Phi)) << Phi.transpose();
  }
}

// tau = M_m acc + C_m(v) v + g_m(g_b) is model's rne with the base at rest. The torque is a sum of
// products of link masses, inertias, lengths and rates: 64 eps of the largest such term bounds both
// recursions' round-off.
void check_rne(const ArmModel& arm, unsigned seed) {
  std::mt19937 rng(seed);
  const int n = arm.dof();
  for (int trial = 0; trial < 200; ++trial) {
    const JointVector q = random_joints(rng, n, 2.0), v = random_joints(rng, n, 3.0), acc = random_joints(rng, n, 10.0);
    const Eigen::Vector3d g_b = 9.81 * random_joints(rng, 3, 1.0).head<3>();
    ArmFrames T;
    arm_frames_fixed(arm, q, T);
    LinkTerms L;
    link_terms(arm, T, n, L);
    const JointVector tau = rne_at_rest(arm, L, v, acc, g_b);
    BaseMotion rest;
    rest.g_b = g_b;
    const Eigen::VectorXd ref = rne(arm, q, v, acc, rest).tau;
    double m = 0.0;
    for (const ArmLink& l : arm.links) m += l.mass;
    const double scale = m * 1.0 * (acc.norm() + v.squaredNorm() + g_b.norm()) + 1.0;
    EXPECT_LE((tau - ref).norm(), 64 * kEps * scale * n) << "trial " << trial;
  }
}

TEST(ControlNewtonEuler, TorquesAgreeWithTheModelsRecursion) {
  check_rne(paper_arm(), 4);
  check_rne(six_joint_arm(), 5);
}

}  // namespace
}  // namespace amcgen
