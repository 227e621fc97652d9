#include "amcgen/model/arm_kinematics.h"

#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "arm_test_model.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using test::deg;

// Central differences with step h: truncation h^2/6 |f'''| plus rounding ~eps |f| / h. The
// functions here are sums of sines of the angles times lengths <= ~1 m (or their products with
// unit rates), so |f'''| and |f| are O(1): the error is below ~(h^2 + eps/h) and h = 1e-5 puts
// it near 1e-10. The tolerance 1e-8 leaves a factor ~100 for the O(1) constants.
constexpr double kH = 1e-5;
constexpr double kFdTol = 1e-8;

// Rz(theta) Tz(d) Tx(a) Rx(alpha) composed from Eigen's primitives, an independent check.
Eigen::Isometry3d dh_reference(const ArmLink& L, double q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(q + L.theta_offset, Eigen::Vector3d::UnitZ()));
  T.translate(Eigen::Vector3d(0.0, 0.0, L.d));
  T.translate(Eigen::Vector3d(L.a, 0.0, 0.0));
  T.rotate(Eigen::AngleAxisd(L.alpha, Eigen::Vector3d::UnitX()));
  return T;
}

Eigen::Vector3d p_e_of(const ArmModel& arm, const Eigen::VectorXd& q) {
  return arm_kinematics(arm, q).p_e;
}

TEST(ArmKinematics, DhTransformMatchesComposedPrimitives) {
  std::mt19937 rng(11);
  const ArmModel arm = test::random_arm(rng, 6);
  const Eigen::VectorXd q = test::random_q(rng, arm);
  for (int i = 0; i < arm.dof(); ++i) {
    // Entries are products of two or three rounded sines/cosines plus lengths < 1 m.
    EXPECT_TRUE(dh_transform(arm.links[i], q(i))
                    .matrix()
                    .isApprox(dh_reference(arm.links[i], q(i)).matrix(), 16 * kEps))
        << "link " << i + 1;
  }
}

// Table 2 by hand. q = 0: Sigma_0 = Rz(90) so X_0 = Y_b, Z_0 = Z_b; link 1 (d = 0.08) puts
// o_1 at 0.08 along Z_b, and alpha_1 = 90 deg turns Z_1 onto X_b, Y_1 onto Z_b; links 2 and 3
// then stretch along X_1 = Y_b (side-on reach): p_e = [0, 0.31, 0.08].
TEST(ArmKinematics, PaperArmStretchedSidewaysAtZero) {
  const ArmModel arm = test::paper_arm();
  const ArmKinematics k = arm_kinematics(arm, Eigen::Vector3d::Zero());
  ASSERT_EQ(k.T_b_i.size(), 4u);
  const double tol = 8 * kEps;  // a few roundings of cos(90 deg) ~ 6e-17 times 0.3 m
  EXPECT_TRUE(k.T_b_i[1].translation().isApprox(Eigen::Vector3d(0, 0, 0.08), tol));
  EXPECT_LT((k.T_b_i[2].translation() - Eigen::Vector3d(0, 0.15, 0.08)).norm(), tol);
  EXPECT_LT((k.p_e - Eigen::Vector3d(0, 0.31, 0.08)).norm(), tol);
  EXPECT_LT((k.T_b_i[1].linear().col(2) - Eigen::Vector3d::UnitX()).norm(), tol);
}

// q = [0, 90, 0] deg (paper Section 3.4.1): the arm hangs straight down the Z_b axis,
// p_e = [0, 0, 0.08 + 0.15 + 0.16]. Joints 2 and 3 turn about X_b, so J_eb = [0, -0.31 e_y,
// -0.16 e_y] (raising q2 swings the tip towards -Y_b), and joint 1 (about Z_b) does not move it.
TEST(ArmKinematics, PaperArmHangsDownAtHome) {
  const ArmModel arm = test::paper_arm();
  const ArmKinematics k = arm_kinematics(arm, Eigen::Vector3d(0, deg(90), 0));
  const double tol = 8 * kEps;
  EXPECT_LT((k.T_b_i[2].translation() - Eigen::Vector3d(0, 0, 0.23)).norm(), tol);
  EXPECT_LT((k.p_e - Eigen::Vector3d(0, 0, 0.39)).norm(), tol);
  Eigen::Matrix3d J_hand;
  J_hand << 0, 0, 0,    //
      0, -0.31, -0.16,  //
      0, 0, 0;
  EXPECT_LT((k.J_eb - J_hand).norm(), tol);
}

TEST(ArmKinematics, FramesAndJacobianMatchKdl) {
  std::mt19937 rng(1);
  for (const ArmModel& arm :
       {test::paper_arm(), test::random_arm(rng, 3), test::random_arm(rng, 6)}) {
    const KDL::Chain chain = test::kdl_chain(arm);
    KDL::ChainFkSolverPos_recursive fk(chain);
    KDL::ChainJntToJacSolver jac(chain);
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = test::random_q(rng, arm);
      const ArmKinematics k = arm_kinematics(arm, q);
      const KDL::JntArray qk = test::kdl(q);
      // Both chain the same products of rounded sines; dof + 1 products of O(1) matrices
      // with lengths <= 0.5 m, so errors stay below ~dof * 8 eps.
      const double tol = 8 * (arm.dof() + 1) * kEps;
      for (int i = 0; i <= arm.dof(); ++i) {
        KDL::Frame F;
        ASSERT_GE(fk.JntToCart(qk, F, i + 1), 0);  // segment 0 is the fixed Sigma_b -> Sigma_0
        Eigen::Matrix3d R;
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c) R(r, c) = F.M(r, c);
        EXPECT_LT((k.T_b_i[i].linear() - R).norm(), tol) << "frame " << i;
        EXPECT_LT((k.T_b_i[i].translation() - test::eig(F.p)).norm(), tol) << "frame " << i;
      }
      KDL::Jacobian J(arm.dof());
      ASSERT_GE(jac.JntToJac(qk, J), 0);
      EXPECT_LT((k.J_eb - J.data.topRows<3>()).norm(), tol);
    }
  }
}

TEST(ArmKinematics, JacobianMatchesFiniteDifferences) {
  std::mt19937 rng(2);
  for (const ArmModel& arm : {test::paper_arm(), test::random_arm(rng, 5)}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = test::random_q(rng, arm);
      const Eigen::Matrix3Xd J = arm_kinematics(arm, q).J_eb;
      for (int j = 0; j < arm.dof(); ++j) {
        Eigen::VectorXd dq = Eigen::VectorXd::Zero(arm.dof());
        dq(j) = kH;
        const Eigen::Vector3d fd = (p_e_of(arm, q + dq) - p_e_of(arm, q - dq)) / (2 * kH);
        EXPECT_LT((J.col(j) - fd).norm(), kFdTol) << "column " << j;
      }
    }
  }
}

TEST(ArmKinematics, JacobianDerivativeMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  for (const ArmModel& arm : {test::paper_arm(), test::random_arm(rng, 5)}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = test::random_q(rng, arm);
      const Eigen::VectorXd qd = test::random_vector(rng, arm.dof(), 2.0);
      // d/dt J along q(t) = q + t qd; the rates (|qd| <= 2 rad/s) enter the third derivative
      // cubed, hence the tolerance scaled by 8.
      const Eigen::Matrix3Xd fd =
          (arm_kinematics(arm, q + kH * qd).J_eb - arm_kinematics(arm, q - kH * qd).J_eb) /
          (2 * kH);
      EXPECT_LT((J_eb_dot(arm, q, qd) - fd).norm(), 8 * kFdTol);
    }
  }
}

TEST(ArmKinematics, JacobianDerivativeVanishesAtRest) {
  const ArmModel arm = test::paper_arm();
  const Eigen::Vector3d q(0.3, 1.0, -0.5);
  EXPECT_EQ(J_eb_dot(arm, q, Eigen::Vector3d::Zero()).norm(), 0.0);
}

TEST(ArmKinematics, RotationIsZyxEuler) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-M_PI, M_PI);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d Phi(u(rng), 0.5 * u(rng), u(rng));
    const Eigen::Matrix3d ref = (Eigen::AngleAxisd(Phi(2), Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(Phi(1), Eigen::Vector3d::UnitY()) *
                                 Eigen::AngleAxisd(Phi(0), Eigen::Vector3d::UnitX()))
                                    .toRotationMatrix();
    // Entries are sums of two products of three rounded trig values.
    EXPECT_LT((R_nb(Phi) - ref).norm(), 16 * kEps);
  }
}

// Eq. (1): skew(^b omega_b) = R^T R_dot with ^b omega_b = Q_b Phi_dot, and omega_n = T_b Phi_dot.
TEST(ArmKinematics, EulerRateMapsMatchRotationDerivative) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d Phi(M_PI * u(rng), 1.2 * u(rng), M_PI * u(rng));
    const Eigen::Vector3d Phi_dot(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d R = R_nb(Phi);
    const Eigen::Matrix3d R_dot = (R_nb(Phi + kH * Phi_dot) - R_nb(Phi - kH * Phi_dot)) / (2 * kH);
    const Eigen::Matrix3d W = R.transpose() * R_dot;
    const Eigen::Vector3d w_b(W(2, 1), W(0, 2), W(1, 0));
    EXPECT_LT((Q_b(Phi) * Phi_dot - w_b).norm(), kFdTol);
    EXPECT_LT((T_b(Phi) * Phi_dot - R * w_b).norm(), kFdTol);
  }
}

// Eq. (8): p_e^n(xi_b, q) = p_b + R(Phi_b) p_e(q); its differential is J_b dxi + J_e dq.
TEST(ArmKinematics, EarthFrameJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const ArmModel arm = test::paper_arm();
  auto p_n = [&](const Eigen::Matrix<double, 6, 1>& xi, const Eigen::VectorXd& q) {
    return Eigen::Vector3d(xi.head<3>() + R_nb(xi.tail<3>()) * p_e_of(arm, q));
  };
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::Matrix<double, 6, 1> xi;
    xi << u(rng), u(rng), u(rng), M_PI * u(rng), 1.2 * u(rng), M_PI * u(rng);
    const Eigen::VectorXd q = test::random_q(rng, arm);
    Eigen::Matrix<double, 6, 1> xi_dot;
    for (int i = 0; i < 6; ++i) xi_dot(i) = u(rng);
    const Eigen::VectorXd qd = test::random_vector(rng, arm.dof(), 1.0);
    const Eigen::Vector3d fd =
        (p_n(xi + kH * xi_dot, q + kH * qd) - p_n(xi - kH * xi_dot, q - kH * qd)) / (2 * kH);
    const Eigen::Vector3d Phi = xi.tail<3>();
    EXPECT_LT((J_b(arm, q, Phi) * xi_dot + J_e(arm, q, Phi) * qd - fd).norm(), kFdTol);
    // J_e = R J_eb (eq. (8)) exactly, up to the product's rounding.
    EXPECT_LT((J_e(arm, q, Phi) - R_nb(Phi) * arm_kinematics(arm, q).J_eb).norm(), 8 * kEps);
  }
}

TEST(ArmKinematics, RejectsBadInput) {
  const ArmModel arm = test::paper_arm();
  EXPECT_THROW(arm_kinematics(arm, Eigen::VectorXd::Zero(2)), std::invalid_argument);
  EXPECT_THROW(arm_kinematics(ArmModel{}, Eigen::VectorXd::Zero(0)), std::invalid_argument);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(3);
  q(1) = std::nan("");
  EXPECT_THROW(arm_kinematics(arm, q), std::invalid_argument);
  EXPECT_THROW(J_eb_dot(arm, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(4)),
               std::invalid_argument);
  EXPECT_THROW(R_nb(Eigen::Vector3d(0, INFINITY, 0)), std::invalid_argument);
  EXPECT_THROW(J_b(arm, Eigen::VectorXd::Zero(3), Eigen::Vector3d(NAN, 0, 0)),
               std::invalid_argument);
  try {
    arm_kinematics(arm, Eigen::VectorXd::Zero(2));
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("2 entries"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace amcgen
