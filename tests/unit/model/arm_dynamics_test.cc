#include "amcgen/model/arm_dynamics.h"

#include <gtest/gtest.h>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "amcgen/model/arm_kinematics.h"
#include "arm_test_model.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using test::deg;
const Eigen::Vector3d kG(0.0, 0.0, 9.81);  // NED gravity

// Round-off of two different O(dof) recursions over O(1) quantities (lengths < 1 m, masses
// < 1 kg, rates < 3 rad/s, g ~ 10): each output is a sum of O(dof^2) terms of size up to
// `scale`, each carrying a few eps of relative error. The bound 64 dof eps scale is met with a
// wide margin (measured errors are ~1e-15 on outputs of order 1), and is ~1e-12 for the
// largest scale here, far inside the 1e-9 contract.
double kdl_tol(int dof, double scale) { return 64.0 * dof * kEps * std::max(1.0, scale); }

// Central difference step and tolerance: truncation h^2/6 |f'''| + rounding eps |f| / h with
// |f'''|, |f| = O(1) for these inertia matrices (kg m^2 < 1) along rates <= 3 rad/s (cubed:
// ~30): error <~ 30 h^2 + eps / h ~ 3e-9 at h = 1e-5. Tolerance 1e-7 leaves a factor 30.
constexpr double kDiffStep = 1e-5;
constexpr double kDiffTol = 1e-7;

struct Sample {
  Eigen::VectorXd q, qd, qdd;
};

Sample random_sample(std::mt19937& rng, const ArmModel& arm) {
  return {test::random_q(rng, arm), test::random_vector(rng, arm.dof(), 3.0),
          test::random_vector(rng, arm.dof(), 10.0)};
}

std::vector<ArmModel> test_arms(std::mt19937& rng) {
  return {test::paper_arm(), test::random_arm(rng, 3), test::random_arm(rng, 6)};
}

double arm_mass(const ArmModel& arm) {
  double m = 0.0;
  for (const ArmLink& L : arm.links) m += L.mass;
  return m;
}

// Centre of mass of the whole arm in Sigma_b.
Eigen::Vector3d arm_com(const ArmModel& arm, const Eigen::VectorXd& q) {
  const ArmKinematics k = arm_kinematics(arm, q);
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (int i = 0; i < arm.dof(); ++i) s += arm.links[i].mass * (k.T_b_i[i + 1] * arm.links[i].com);
  return s / arm_mass(arm);
}

BaseMotion at_rest(const Eigen::Vector3d& g_b) {
  BaseMotion b;
  b.g_b = g_b;
  return b;
}

TEST(ArmDynamics, FixedBaseMatchesKdl) {
  std::mt19937 rng(21);
  for (const ArmModel& arm : test_arms(rng)) {
    const int n = arm.dof();
    const KDL::Chain chain = test::kdl_chain(arm);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int trial = 0; trial < 50; ++trial) {
      const Sample s = random_sample(rng, arm);
      // Any attitude: gravity of 9.81 in a random body direction.
      const Eigen::Vector3d g_b = 9.81 * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
      const Eigen::Vector3d f_ext(5 * u(rng), 5 * u(rng), 5 * u(rng));
      KDL::ChainDynParam dyn(chain, test::kdl(g_b));
      KDL::ChainIdSolver_RNE id(chain, test::kdl(g_b));
      const KDL::JntArray q = test::kdl(s.q), qd = test::kdl(s.qd), qdd = test::kdl(s.qdd);

      KDL::JntSpaceInertiaMatrix H(n);
      ASSERT_GE(dyn.JntToMass(q, H), 0);
      const Eigen::MatrixXd M = M_m(arm, s.q);
      EXPECT_LT((M - H.data).norm(), kdl_tol(n, H.data.norm())) << "M, trial " << trial;

      KDL::JntArray cor(n), grav(n), tau(n);
      ASSERT_GE(dyn.JntToCoriolis(q, qd, cor), 0);
      const Eigen::VectorXd Cqd = C_m(arm, s.q, s.qd) * s.qd;
      EXPECT_LT((Cqd - cor.data).norm(), kdl_tol(n, cor.data.norm() + 1)) << "C qd, " << trial;
      ASSERT_GE(dyn.JntToGravity(q, grav), 0);
      EXPECT_LT((g_m(arm, s.q, g_b) - grav.data).norm(), kdl_tol(n, grav.data.norm()))
          << "g, trial " << trial;

      // KDL's f_ext is the wrench the environment applies to each segment, in the segment's
      // frame about its origin: the end-effector force goes on the last segment, rotated into
      // Sigma_dof, with no moment (it acts at p_e, the origin of Sigma_dof).
      KDL::Wrenches w(chain.getNrOfSegments(), KDL::Wrench::Zero());
      const Eigen::Matrix3d R_b_dof = arm_kinematics(arm, s.q).T_b_i.back().linear();
      w.back() =
          KDL::Wrench(test::kdl(Eigen::Vector3d(R_b_dof.transpose() * f_ext)), KDL::Vector::Zero());
      ASSERT_GE(id.CartToJnt(q, qd, qdd, w, tau), 0);
      const ArmWrench r = rne(arm, s.q, s.qd, s.qdd, at_rest(g_b), f_ext);
      EXPECT_LT((r.tau - tau.data).norm(), kdl_tol(n, tau.data.norm())) << "rne, " << trial;
      // The compact form (13) reproduces the recursion.
      const Eigen::VectorXd tau13 =
          M * s.qdd + Cqd + g_m(arm, s.q, g_b) - arm_kinematics(arm, s.q).J_eb.transpose() * f_ext;
      EXPECT_LT((r.tau - tau13).norm(), kdl_tol(n, tau.data.norm())) << "eq. (13), " << trial;
    }
  }
}

// A floating base is a fixed base carried by six virtual massless joints (earth-frame
// translations, then yaw, pitch, roll): KDL's torques on the arm joints must equal rne's with
// the equivalent BaseMotion, and the virtual joints' torques are the wrench the platform
// exerts on the arm, i.e. -(f_arm, n_arm): translations take -^nR_b f_arm, the Euler axes
// (the columns of T_b = R Q_b) take -T_b^T R n_arm = -Q_b^T n_arm.
TEST(ArmDynamics, FloatingBaseMatchesKdlVirtualJoints) {
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const ArmModel& arm : test_arms(rng)) {
    const int n = arm.dof();
    const KDL::Chain chain = test::kdl_floating_chain(arm);
    KDL::ChainIdSolver_RNE id(chain, test::kdl(kG));
    for (int trial = 0; trial < 50; ++trial) {
      const Sample s = random_sample(rng, arm);
      const Eigen::Vector3d p(u(rng), u(rng), u(rng)), p_d(u(rng), u(rng), u(rng)),
          p_dd(5 * u(rng), 5 * u(rng), 5 * u(rng));
      const Eigen::Vector3d Phi(M_PI * u(rng), 1.0 * u(rng), M_PI * u(rng));
      const Eigen::Vector3d Phi_d(u(rng), u(rng), u(rng)),
          Phi_dd(5 * u(rng), 5 * u(rng), 5 * u(rng));
      Eigen::VectorXd qk(6 + n), qdk(6 + n), qddk(6 + n);
      qk << p, Phi(2), Phi(1), Phi(0), s.q;
      qdk << p_d, Phi_d(2), Phi_d(1), Phi_d(0), s.qd;
      qddk << p_dd, Phi_dd(2), Phi_dd(1), Phi_dd(0), s.qdd;
      KDL::Wrenches w(chain.getNrOfSegments(), KDL::Wrench::Zero());
      KDL::JntArray tau(6 + n);
      ASSERT_GE(id.CartToJnt(test::kdl(qk), test::kdl(qdk), test::kdl(qddk), w, tau), 0);

      // The same motion in body terms: v = R^T p_dot, omega = Q_b Phi_dot (eq. (1)),
      // omega_dot = Q_b Phi_ddot + Q_b_dot Phi_dot, and v_dot = R^T p_ddot - omega x v.
      const Eigen::Matrix3d R = R_nb(Phi), Q = Q_b(Phi);
      const double cf = std::cos(Phi(0)), sf = std::sin(Phi(0));
      const double ct = std::cos(Phi(1)), st = std::sin(Phi(1));
      const double fd = Phi_d(0), td = Phi_d(1);
      Eigen::Matrix3d Q_dot;
      Q_dot << 0, 0, -ct * td,                        //
          0, -sf * fd, -st * td * sf + ct * cf * fd,  //
          0, -cf * fd, -st * td * cf - ct * sf * fd;
      BaseMotion b;
      b.v = R.transpose() * p_d;
      b.omega = Q * Phi_d;
      b.omega_dot = Q * Phi_dd + Q_dot * Phi_d;
      b.v_dot = R.transpose() * p_dd - b.omega.cross(b.v);
      b.g_b = R.transpose() * kG;
      const ArmWrench r = rne(arm, s.q, s.qd, s.qdd, b);

      const double tol = kdl_tol(n + 6, tau.data.norm());
      EXPECT_LT((r.tau - tau.data.tail(n)).norm(), tol) << "trial " << trial;
      EXPECT_LT((-R * r.f_arm - tau.data.head<3>()).norm(), tol) << "f_arm, trial " << trial;
      const Eigen::Vector3d tau_euler(tau(5), tau(4), tau(3));  // [phi theta psi] order
      EXPECT_LT((-Q.transpose() * r.n_arm - tau_euler).norm(), tol) << "n_arm, " << trial;
    }
  }
}

TEST(ArmDynamics, InertiaMatrixIsRneWithUnitAccelerations) {
  std::mt19937 rng(23);
  for (const ArmModel& arm : test_arms(rng)) {
    const int n = arm.dof();
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = test::random_q(rng, arm);
      const Eigen::MatrixXd M = M_m(arm, q);
      for (int j = 0; j < n; ++j) {
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, j);
        const Eigen::VectorXd col = rne(arm, q, zero, e, at_rest(Eigen::Vector3d::Zero())).tau;
        EXPECT_LT((M.col(j) - col).norm(), kdl_tol(n, M.norm())) << "column " << j;
      }
    }
  }
}

TEST(ArmDynamics, InertiaMatrixIsSymmetricPositiveDefinite) {
  std::mt19937 rng(24);
  for (const ArmModel& arm : test_arms(rng)) {
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::MatrixXd M = M_m(arm, test::random_q(rng, arm));
      EXPECT_EQ((M - M.transpose()).norm(), 0.0);  // mirrored by construction
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
      // Each link is a rigid body with mass > 0, and every joint moves some mass off its axis
      // or some inertia about it, so the smallest eigenvalue is a physical quantity far above
      // round-off (~eps ||M||).
      EXPECT_GT(eig.eigenvalues().minCoeff(), 1e3 * kEps * M.norm());
    }
  }
}

// At q0 = [0, 90, 0] deg the arm hangs along Z_b = joint 1's axis; joints 2 and 3 turn about
// X_b through o_1 = 0.08 e_z and o_2 = 0.23 e_z. With cylinders (radius r, transverse inertia
// m (3 r^2 + L^2) / 12 about the centre) and the parallel-axis theorem:
//   M_11 = (m1 + m2 + m3) r^2 / 2 (all three lie on the axis), M_12 = M_13 = 0 (symmetry),
//   M_22 = sum over links 2, 3 of [m (3 r^2 + L^2) / 12 + m d_c^2], d_c = 0.075, 0.23,
//   M_23 = m3 [(3 r^2 + L3^2) / 12 + 0.08 * 0.23],  M_33 = m3 [(3 r^2 + L3^2) / 12 + 0.08^2].
TEST(ArmDynamics, PaperArmInertiaAtHomeByHand) {
  const ArmModel arm = test::paper_arm();
  const double r2 = test::kLinkRadius * test::kLinkRadius;
  const double m2 = 0.30, m3 = 0.25, L2 = 0.15, L3 = 0.16;
  const double I2 = m2 * (3 * r2 + L2 * L2) / 12, I3 = m3 * (3 * r2 + L3 * L3) / 12;
  Eigen::Matrix3d M_hand;
  M_hand << 0.9 * r2 / 2, 0, 0,                                                   //
      0, I2 + m2 * 0.075 * 0.075 + I3 + m3 * 0.23 * 0.23, I3 + m3 * 0.08 * 0.23,  //
      0, I3 + m3 * 0.08 * 0.23, I3 + m3 * 0.08 * 0.08;
  // Entries ~1e-2 kg m^2 built from a few dozen rounded products (cos(90 deg) ~ 6e-17 leaks
  // into the zeros times lengths ~0.3 m and masses < 1 kg).
  EXPECT_LT((M_m(arm, Eigen::Vector3d(0, deg(90), 0)) - M_hand).norm(), 64 * kEps * 0.05);
}

// dM/dt - 2 C is skew (Christoffel form), with dM/dt from central differences along qd.
TEST(ArmDynamics, CoriolisMatrixMakesMdotMinus2CSkew) {
  std::mt19937 rng(25);
  for (const ArmModel& arm : test_arms(rng)) {
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = test::random_q(rng, arm);
      const Eigen::VectorXd qd = test::random_vector(rng, arm.dof(), 3.0);
      const Eigen::MatrixXd M_dot = (M_m(arm, q + kDiffStep * qd) - M_m(arm, q - kDiffStep * qd)) / (2 * kDiffStep);
      const Eigen::MatrixXd N = M_dot - 2 * C_m(arm, q, qd);
      EXPECT_LT((N + N.transpose()).norm(), kDiffTol) << "trial " << trial;
    }
  }
}

// Gamma_ijk = Gamma_ikj: C(q, e_k) e_j = C(q, e_j) e_k. With the skew property this pins C
// down to the Christoffel matrix; and C is linear in qd with C qd the velocity-product torque.
TEST(ArmDynamics, CoriolisMatrixIsChristoffel) {
  std::mt19937 rng(26);
  for (const ArmModel& arm : test_arms(rng)) {
    const int n = arm.dof();
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = test::random_q(rng, arm);
      std::vector<Eigen::MatrixXd> Ck;
      for (int k = 0; k < n; ++k) Ck.push_back(C_m(arm, q, Eigen::VectorXd::Unit(n, k)));
      const double scale = M_m(arm, q).norm();
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k)
          EXPECT_LT((Ck[k].col(j) - Ck[j].col(k)).norm(), kdl_tol(n, scale));
      const Eigen::VectorXd qd = test::random_vector(rng, n, 3.0);
      Eigen::MatrixXd C_sum = Eigen::MatrixXd::Zero(n, n);
      for (int k = 0; k < n; ++k) C_sum += qd(k) * Ck[k];
      const Eigen::MatrixXd C = C_m(arm, q, qd);
      EXPECT_LT((C - C_sum).norm(), kdl_tol(n, 3 * scale));
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
      const Eigen::VectorXd cqd = rne(arm, q, qd, zero, at_rest(Eigen::Vector3d::Zero())).tau;
      EXPECT_LT((C * qd - cqd).norm(), kdl_tol(n, 9 * scale));
    }
  }
}

// Section 3.4.1: at q0 = [0, 90, 0] deg the arm's centre of mass is on Z_b, so a level,
// motionless arm loads the platform with its weight only and no moment.
TEST(ArmDynamics, PaperArmHomeHasComOnZbAndNoMoment) {
  const ArmModel arm = test::paper_arm();
  const Eigen::Vector3d q0(0, deg(90), 0);
  const Eigen::Vector3d c = arm_com(arm, q0);
  EXPECT_LT(c.head<2>().norm(), 8 * kEps);
  // 0.35 * 0.04 + 0.30 * 0.155 + 0.25 * 0.31, over 0.9 kg.
  EXPECT_NEAR(c.z(), (0.35 * 0.04 + 0.30 * 0.155 + 0.25 * 0.31) / 0.9, 8 * kEps);
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const ArmWrench r = rne(arm, q0, zero, zero, at_rest(kG));
  // A few roundings of the 8.8 N weight, and of its 0.39 m lever with cos(90 deg) ~ 6e-17.
  EXPECT_LT((r.f_arm - Eigen::Vector3d(0, 0, 0.9 * 9.81)).norm(), 16 * kEps * 9.81);
  EXPECT_LT(r.n_arm.norm(), 16 * kEps * 9.81);
}

// Sign convention, checked physically at any pose and attitude: a motionless arm pushes the
// platform with its weight, f_arm = m_arm g_b, at its centre of mass: n_arm = r_com x m g_b.
TEST(ArmDynamics, StaticArmLoadsPlatformWithItsWeight) {
  std::mt19937 rng(27);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const ArmModel& arm : test_arms(rng)) {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm.dof());
    const double m = arm_mass(arm);
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = test::random_q(rng, arm);
      const Eigen::Vector3d g_b =
          R_nb(Eigen::Vector3d(u(rng), u(rng), M_PI * u(rng))).transpose() * kG;
      const ArmWrench r = rne(arm, q, zero, zero, at_rest(g_b));
      const double tol = kdl_tol(arm.dof(), m * 9.81);
      EXPECT_LT((r.f_arm - m * g_b).norm(), tol);
      EXPECT_LT((r.n_arm - arm_com(arm, q).cross(m * g_b)).norm(), tol);
      EXPECT_LT((r.tau - g_m(arm, q, g_b)).norm(), tol);
    }
  }
  // Level paper arm: the weight points down +Z_b.
  const ArmModel arm = test::paper_arm();
  const ArmWrench r = rne(arm, Eigen::Vector3d(0.2, 0.5, -0.7), Eigen::Vector3d::Zero(),
                          Eigen::Vector3d::Zero(), at_rest(kG));
  EXPECT_NEAR(r.f_arm.z(), 0.9 * 9.81, 16 * kEps * 9.81);
  EXPECT_LT(r.f_arm.head<2>().norm(), 16 * kEps * 9.81);
}

// Free fall: a base whose origin accelerates at a = v_dot + omega x v = g_b (not rotating)
// is an inertial frame without gravity, so a motionless arm needs no torque and exerts no
// wrench; a moving arm needs exactly the fixed-base torques without gravity.
TEST(ArmDynamics, FreeFallingBaseCancelsGravity) {
  std::mt19937 rng(28);
  for (const ArmModel& arm : test_arms(rng)) {
    const int n = arm.dof();
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    for (int trial = 0; trial < 20; ++trial) {
      const Sample s = random_sample(rng, arm);
      BaseMotion fall;
      fall.v = test::random_vector(rng, 3, 2.0);  // any velocity, omega = 0: v_dot = a
      fall.g_b = R_nb(test::random_vector(rng, 3, 1.0)).transpose() * kG;
      fall.v_dot = fall.g_b;
      const ArmWrench still = rne(arm, s.q, zero, zero, fall);
      // Gravity is cancelled by subtraction of two O(10) numbers: a few eps of 10 m/s^2.
      const double tol = kdl_tol(n, 9.81 * arm_mass(arm));
      EXPECT_LT(still.tau.norm(), tol);
      EXPECT_LT(still.f_arm.norm(), tol);
      EXPECT_LT(still.n_arm.norm(), tol);
      const ArmWrench moving = rne(arm, s.q, s.qd, s.qdd, fall);
      const ArmWrench fixed = rne(arm, s.q, s.qd, s.qdd, at_rest(Eigen::Vector3d::Zero()));
      EXPECT_LT((moving.tau - fixed.tau).norm(), kdl_tol(n, fixed.tau.norm() + 10));
      EXPECT_LT((moving.f_arm - fixed.f_arm).norm(), kdl_tol(n, fixed.f_arm.norm() + 10));
    }
  }
}

// A translating base (omega = 0) accelerating at a is the fixed base in gravity g_b - a
// (Einstein's equivalence): the base-motion coupling of the torques is -M-like inertial load.
TEST(ArmDynamics, TranslatingBaseIsGravityMinusAcceleration) {
  std::mt19937 rng(29);
  for (const ArmModel& arm : test_arms(rng)) {
    for (int trial = 0; trial < 20; ++trial) {
      const Sample s = random_sample(rng, arm);
      BaseMotion b;
      b.v_dot = test::random_vector(rng, 3, 5.0);
      const ArmWrench moving = rne(arm, s.q, s.qd, s.qdd, b);
      const ArmWrench fixed = rne(arm, s.q, s.qd, s.qdd, at_rest(kG - b.v_dot));
      const double tol = kdl_tol(arm.dof(), moving.tau.norm() + 20);
      EXPECT_LT((moving.tau - fixed.tau).norm(), tol);
      EXPECT_LT((moving.f_arm - fixed.f_arm).norm(), tol);
      EXPECT_LT((moving.n_arm - fixed.n_arm).norm(), tol);
    }
  }
}

// A force f on the end effector (at p_e, body frame) costs tau = -J_eb^T f at rest without
// gravity (eq. (13): 0 = tau + J^T f), and passes through the arm to the platform whole:
// f_arm = f, n_arm = p_e x f.
TEST(ArmDynamics, EndEffectorForceMapsThroughJacobianTranspose) {
  std::mt19937 rng(30);
  for (const ArmModel& arm : test_arms(rng)) {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm.dof());
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = test::random_q(rng, arm);
      const Eigen::Vector3d f = test::random_vector(rng, 3, 10.0);
      const ArmKinematics k = arm_kinematics(arm, q);
      const ArmWrench r = rne(arm, q, zero, zero, at_rest(Eigen::Vector3d::Zero()), f);
      const double tol = kdl_tol(arm.dof(), f.norm());
      EXPECT_LT((r.tau + k.J_eb.transpose() * f).norm(), tol);
      EXPECT_LT((r.f_arm - f).norm(), tol);
      EXPECT_LT((r.n_arm - k.p_e.cross(f)).norm(), tol);
    }
  }
  // The paper's side wall (eq. (14)) pushes the stretched arm (q = 0, reaching along +Y_b)
  // back along -Y_b: joint 1 (about Z_b, tip at y = 0.31) feels no moment from it, and the
  // platform is pushed sideways towards -Y_b.
  const ArmModel arm = test::paper_arm();
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const Eigen::Vector3d f_wall(0, -2.0, 0);
  const ArmWrench r = rne(arm, zero, zero, zero, at_rest(Eigen::Vector3d::Zero()), f_wall);
  EXPECT_LT(std::abs(r.tau(0)), 16 * kEps);
  EXPECT_LT((r.f_arm - f_wall).norm(), 16 * kEps);
}

TEST(ArmDynamics, RejectsBadInput) {
  const ArmModel arm = test::paper_arm();
  const Eigen::VectorXd z3 = Eigen::VectorXd::Zero(3), z2 = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(rne(arm, z3, z2, z3, BaseMotion{}), std::invalid_argument);
  EXPECT_THROW(M_m(arm, z2), std::invalid_argument);
  EXPECT_THROW(C_m(arm, z3, z2), std::invalid_argument);
  EXPECT_THROW(g_m(arm, z3, Eigen::Vector3d(0, NAN, 0)), std::invalid_argument);
  BaseMotion bad;
  bad.omega(2) = INFINITY;
  EXPECT_THROW(rne(arm, z3, z3, z3, bad), std::invalid_argument);
  ArmModel heavy = arm;
  heavy.links[1].mass = -0.1;
  try {
    M_m(heavy, z3);
    ADD_FAILURE() << "negative mass accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("link 2 mass is -0.1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(M_m(ArmModel{}, Eigen::VectorXd()), std::invalid_argument);
}

}  // namespace
}  // namespace amcgen
