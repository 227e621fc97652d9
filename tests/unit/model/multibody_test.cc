#include "amcgen/model/multibody.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "arm_test_model.h"
#include "amcgen/model/arm_dynamics.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

const Matrix3d kIb = Eigen::Vector3d(0.092, 0.283, 0.245).asDiagonal();  // paper Table 1

MultibodyState random_state(std::mt19937& rng, int dof) {
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  MultibodyState s;
  s.p = Vector3d(U(rng), U(rng), U(rng));
  s.att = Eigen::Quaterniond(Eigen::Vector4d(U(rng), U(rng), U(rng), U(rng)).normalized());
  s.v_b = Vector3d(U(rng), U(rng), U(rng));
  s.w_b = Vector3d(U(rng), U(rng), U(rng));
  for (int i = 0; i < dof; ++i) {
    s.q[static_cast<std::size_t>(i)] = 1.5 * U(rng);
    s.qd[static_cast<std::size_t>(i)] = 2.0 * U(rng);
  }
  return s;
}

TEST(Multibody, PlatformAloneIsNewtonEuler) {
  // No arm: eq. (3) with f_arm = n_arm = 0 must come out exactly.
  const MultibodyModel m = make_multibody(4.6, kIb, ArmModel{});
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const MultibodyState s = random_state(rng, 0);
    MultibodyInput u;
    u.F_b = Vector3d(1.0, -2.0, -40.0);
    u.M_b = Vector3d(0.1, 0.2, -0.3);
    const MultibodyAccel a = forward_dynamics(m, s, u);
    const Vector3d g_b = s.att.toRotationMatrix().transpose() * Vector3d(0, 0, 9.81);
    const Vector3d v_dot = u.F_b / 4.6 + g_b - s.w_b.cross(s.v_b);
    const Vector3d w_dot = kIb.inverse() * (u.M_b - s.w_b.cross(kIb * s.w_b));
    // A handful of flops on O(10) quantities: 64 eps relative covers the round-off.
    EXPECT_LE((a.v_b_dot - v_dot).norm(), 64 * kEps * (1.0 + v_dot.norm()));
    EXPECT_LE((a.w_b_dot - w_dot).norm(), 64 * kEps * (1.0 + w_dot.norm()));
  }
}

TEST(Multibody, FreeFallLeavesTheArmAtRest) {
  // Gravity is a uniform field: with no other forces every body falls at g and the joints stay put.
  const MultibodyModel m = make_multibody(4.6, kIb, test::paper_arm());
  MultibodyState s;
  s.q = {0.3, 1.2, -0.7};
  s.att = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Vector3d(1, 2, 3).normalized()));
  const MultibodyAccel a = forward_dynamics(m, s, MultibodyInput{});
  const Vector3d g_b = s.att.toRotationMatrix().transpose() * Vector3d(0, 0, 9.81);
  EXPECT_LE((a.v_b_dot - g_b).norm(), 1e3 * kEps);
  EXPECT_LE(a.w_b_dot.norm(), 1e3 * kEps);
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(a.qdd[static_cast<std::size_t>(i)]), 1e3 * kEps);
}

TEST(Multibody, HoverWithGravityCompensatedArmAtThePaperPose) {
  // q0 = [0, 90, 0] deg puts the arm's centre of mass on Z_b (paper Sec. 3.4.1). Thrust equal to
  // the whole weight, and joint torques equal to the static gravity torques, keep everything at rest.
  const ArmModel arm = test::paper_arm();
  const MultibodyModel m = make_multibody(4.6, kIb, arm);
  MultibodyState s;
  s.q = {0.0, M_PI / 2, 0.0};
  MultibodyInput u;
  u.F_b = Vector3d(0, 0, -m.m_total * 9.81);
  // The static joint torques: find them from the free-fall-free condition, by the arm in a base
  // frame that does not move: solve for tau such that qdd = 0 using unit torques (linear in tau).
  MultibodyAccel a0 = forward_dynamics(m, s, u);
  Eigen::Matrix3d G;
  for (int j = 0; j < 3; ++j) {
    MultibodyInput uj = u;
    uj.tau[static_cast<std::size_t>(j)] = 1.0;
    const MultibodyAccel aj = forward_dynamics(m, s, uj);
    for (int i = 0; i < 3; ++i) G(i, j) = aj.qdd[static_cast<std::size_t>(i)] - a0.qdd[static_cast<std::size_t>(i)];
  }
  const Vector3d qdd0(a0.qdd[0], a0.qdd[1], a0.qdd[2]);
  const Vector3d tau = -G.inverse() * qdd0;
  for (int i = 0; i < 3; ++i) u.tau[static_cast<std::size_t>(i)] = tau(i);
  const MultibodyAccel a = forward_dynamics(m, s, u);
  EXPECT_LE(a.v_b_dot.norm(), 1e4 * kEps);
  // With the centre of mass on Z_b the arm's weight exerts no moment on the platform.
  EXPECT_LE(a.w_b_dot.norm(), 1e4 * kEps);
  // Joint 1 carries no gravity torque (its axis is vertical at this pose).
  EXPECT_LE(std::abs(tau(0)), 1e4 * kEps);
}

// The articulated-body pass against an independent oracle: the arm's floating-base Newton-Euler recursion
// (rne, arm_dynamics.h, resolved in Sigma_b from the D-H frames) driven by the accelerations it returned
// must need exactly the applied joint torques (less the armatures' J_a qdd), and the platform's eq. (3)
// with the arm's reaction wrench must hold: m_b (v_dot + w x v) = F + m_b g_b + f_arm,
// I_b w_dot + w x I_b w = M + n_arm. Random states, forces, torques and a contact force.
TEST(Multibody, ForwardDynamicsSatisfiesNewtonEulerOfArmAndPlatform) {
  ArmModel arm = test::paper_arm();
  for (auto& L : arm.links) L.armature = 0.003;
  const MultibodyModel m = make_multibody(4.6, kIb, arm);
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const MultibodyState s = random_state(rng, 3);
    MultibodyInput u;
    u.F_b = Vector3d(5 * U(rng), 5 * U(rng), -50.0 + 5 * U(rng));
    u.M_b = Vector3d(U(rng), U(rng), U(rng));
    u.tau = {U(rng), U(rng), U(rng)};
    u.f_ext_n = Vector3d(3 * U(rng), 3 * U(rng), 3 * U(rng));
    const MultibodyAccel a = forward_dynamics(m, s, u);
    const Matrix3d R = s.att.toRotationMatrix();
    BaseMotion base;
    base.v = s.v_b;
    base.omega = s.w_b;
    base.v_dot = a.v_b_dot;
    base.omega_dot = a.w_b_dot;
    base.g_b = R.transpose() * Vector3d(0, 0, 9.81);
    const Eigen::VectorXd q = Vector3d(s.q[0], s.q[1], s.q[2]), qd = Vector3d(s.qd[0], s.qd[1], s.qd[2]),
                          qdd = Vector3d(a.qdd[0], a.qdd[1], a.qdd[2]);
    const ArmWrench w = rne(arm, q, qd, qdd, base, R.transpose() * u.f_ext_n);
    // Both sides are sums of O(10)-sized terms after O(100) flops: 1024 eps of the largest term bounds the round-off.
    const double scale = 1.0 + u.F_b.norm() + 4.6 * base.g_b.norm() + w.f_arm.norm() + w.n_arm.norm() +
                         4.6 * (a.v_b_dot.norm() + s.w_b.norm() * s.v_b.norm()) + w.tau.cwiseAbs().maxCoeff();
    for (int i = 0; i < 3; ++i) {
      const auto k = static_cast<std::size_t>(i);
      EXPECT_LE(std::abs(w.tau(i) + 0.003 * a.qdd[k] - u.tau[k]), 1024 * kEps * scale) << "joint " << i + 1;
    }
    const Vector3d force = 4.6 * (a.v_b_dot + s.w_b.cross(s.v_b)) - (u.F_b + 4.6 * base.g_b + w.f_arm);
    const Vector3d moment = kIb * a.w_b_dot + s.w_b.cross(kIb * s.w_b) - (u.M_b + w.n_arm);
    EXPECT_LE(force.norm(), 1024 * kEps * scale);
    EXPECT_LE(moment.norm(), 1024 * kEps * scale);
  }
}

// The composite inertia of the arm locked at q is the quadratic form of the kinetic energy in the base's
// velocity (qd = 0): T = nu^T I_c nu / 2 for every nu, so I_c = the Hessian, read off by polarisation from
// kinetic_energy (which propagates velocities link by link, independently of the composite recursion).
TEST(Multibody, CompositeInertiaIsTheKineticEnergyOfTheLockedArm) {
  const MultibodyModel m = make_multibody(4.6, kIb, test::paper_arm());
  for (const std::array<double, kMaxArmDof>& q : {std::array<double, kMaxArmDof>{0.0, M_PI / 2, 0.0},
                                                  std::array<double, kMaxArmDof>{0.4, 1.1, -0.9}}) {
    const Matrix6d Ic = composite_inertia(m, q);
    auto T = [&](const Vector6d& nu) {
      MultibodyState s;
      s.q = q;
      s.w_b = nu.head<3>();
      s.v_b = nu.tail<3>();
      return kinetic_energy(m, s);
    };
    Matrix6d H;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        const Vector6d ei = Vector6d::Unit(i), ej = Vector6d::Unit(j);
        H(i, j) = T(ei + ej) - T(ei) - T(ej);  // exact for a quadratic form, up to rounding
      }
    EXPECT_LE((Ic - H).cwiseAbs().maxCoeff(), 64 * kEps * Ic.cwiseAbs().maxCoeff()) << "I_c =\n" << Ic << "\nH =\n" << H;
    EXPECT_NEAR(Ic(5, 5), m.m_total, 8 * kEps * m.m_total);
  }
}

// Free floating, no gravity, no actuation: kinetic energy and the earth-frame momentum are invariants.
TEST(Multibody, FreeFloatingConservesEnergyAndMomentum) {
  MultibodyModel m = make_multibody(4.6, kIb, test::paper_arm());
  m.g = 0.0;
  std::mt19937 rng(11);
  MultibodyState s = random_state(rng, 3);
  const double T0 = kinetic_energy(m, s);
  const Vector6d h0 = momentum(m, s);
  const double dt = 1e-3;
  double worst_T = 0.0, worst_h = 0.0;
  for (int k = 0; k < 10000; ++k) {
    s = rk4_step(m, s, MultibodyInput{}, dt);
    worst_T = std::max(worst_T, std::abs(kinetic_energy(m, s) - T0) / T0);
    worst_h = std::max(worst_h, (momentum(m, s) - h0).norm() / h0.norm());
  }
  // The bound: 1e-6 relative over 10 s. RK4's local error at 1 kHz is O(dt^5 |f^(5)|) ~ 1e-13 here.
  EXPECT_LT(worst_T, 1e-6);
  EXPECT_LT(worst_h, 1e-6);
  // Not trivially satisfied: the joints actually moved.
  EXPECT_GT(std::abs(s.qd[0]) + std::abs(s.qd[1]) + std::abs(s.qd[2]), 0.1);
}

TEST(Multibody, ConservativeWithGravity) {
  // With gravity and no actuation, the total mechanical energy is conserved.
  const MultibodyModel m = make_multibody(4.6, kIb, test::paper_arm());
  std::mt19937 rng(12);
  MultibodyState s = random_state(rng, 3);
  const double E0 = kinetic_energy(m, s) + potential_energy(m, s);
  const double scale = kinetic_energy(m, s) + m.m_total * 9.81 * 1.0;
  for (int k = 0; k < 2000; ++k) s = rk4_step(m, s, MultibodyInput{}, 1e-3);
  EXPECT_LT(std::abs(kinetic_energy(m, s) + potential_energy(m, s) - E0) / scale, 1e-8);
}

TEST(Multibody, EndEffectorForceDoesWork) {
  // Power balance: dT/dt = f_ext . v_e for a force on the end effector (no gravity, no torques).
  MultibodyModel m = make_multibody(4.6, kIb, test::paper_arm());
  m.g = 0.0;
  std::mt19937 rng(13);
  const MultibodyState s = random_state(rng, 3);
  MultibodyInput u;
  u.f_ext_n = Vector3d(3.0, -5.0, 2.0);
  const double h = 1e-6;
  const double dT = (kinetic_energy(m, rk4_step(m, s, u, h)) - kinetic_energy(m, rk4_step(m, s, u, -h))) / (2 * h);
  const double power = u.f_ext_n.dot(end_effector_velocity(m, s));
  // Central difference: truncation O(h^2) and round-off O(eps T / h) ~ 1e-9.
  EXPECT_NEAR(dT, power, 1e-7 * (1.0 + std::abs(power)));
}

TEST(Multibody, JointTorquePowerBalance) {
  // With servo armatures too: their J_a qd^2 / 2 is part of the kinetic energy the torques feed.
  ArmModel arm = test::paper_arm();
  for (auto& L : arm.links) L.armature = 0.003;
  MultibodyModel m = make_multibody(4.6, kIb, arm);
  m.g = 0.0;
  std::mt19937 rng(14);
  const MultibodyState s = random_state(rng, 3);
  MultibodyInput u;
  u.tau = {0.7, -1.1, 0.4};
  u.F_b = Vector3d(2.0, 1.0, -3.0);
  u.M_b = Vector3d(0.2, -0.1, 0.3);
  const double h = 1e-6;
  const double dT = (kinetic_energy(m, rk4_step(m, s, u, h)) - kinetic_energy(m, rk4_step(m, s, u, -h))) / (2 * h);
  double power = u.F_b.dot(s.v_b) + u.M_b.dot(s.w_b);
  for (int i = 0; i < 3; ++i) power += u.tau[static_cast<std::size_t>(i)] * s.qd[static_cast<std::size_t>(i)];
  EXPECT_NEAR(dT, power, 1e-7 * (1.0 + std::abs(power)));
}

}  // namespace
}  // namespace amcgen
