#include "amcgen/control/impedance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include "amcgen/control/planner.h"
#include "amcgen/model/arm_dynamics.h"
#include "amcgen/model/arm_kinematics.h"
#include "amcgen/model/spec.h"
#include "amcgen/numerics/discretise.h"
#include "amcgen/numerics/constants.h"
#include "default_spec.h"

namespace amcgen {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;
constexpr double kG = 9.81;
const Vector3d kLevelGravity(0.0, 0.0, kG);

double deg(double x) { return x * M_PI / 180.0; }

// Decompositions on the dynamic-size types only: eigen_instances.cc compiles those once, while every
// fixed-size one would be instantiated and optimised again here (this file took 140 s to build).
Eigen::VectorXd singular_values(const Eigen::MatrixXd& A) { return Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues(); }
double cond2(const Eigen::MatrixXd& A) {
  const Eigen::VectorXd s = singular_values(A);
  return s(0) / s(s.size() - 1);
}
Eigen::VectorXd symmetric_eigenvalues(const Eigen::MatrixXd& A) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(A, Eigen::EigenvaluesOnly).eigenvalues();
}
Eigen::VectorXcd eigenvalues(const Eigen::MatrixXd& A) { return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues(); }

using test::spec;  // design/specs/ducted_fan_am.yaml

// The design spec's arm: Table 2 geometry, assumed masses, armature 0.003 kg m^2, tau_max 4.1 N m.
const ArmModel& arm() { return spec().arm; }

const Vector3d kQ0(0.0, deg(90.0), 0.0);  // the paper's initial pose (Sec. 3.4.1): straight elbow, hanging
// The wall-contact point of the contact scenario, ^b p = [0, 0.155, 0.2] m (the spec's
// impedance.contact_b; design/scenarios/contact.yaml's end_effector.target_b).
Vector3d contact_target() { return spec().impedance.contact_b; }

// The contact pose: inverse kinematics to contact_target() from q0.
Vector3d contact_pose() {
  static const Vector3d q = [] {
    const IkResult ik = inverse_kinematics(arm(), contact_target(), {0.0, deg(90.0), 0.0});
    EXPECT_TRUE(ik.reachable) << ik.why;
    return Vector3d(ik.q[0], ik.q[1], ik.q[2]);
  }();
  return q;
}

Vector3d p_e(const Vector3d& q) { return arm_kinematics(arm(), q).p_e; }
Matrix3d jacobian(const Vector3d& q) { return arm_kinematics(arm(), q).J_eb; }

Matrix3d plant_inertia(const Vector3d& q) {
  Matrix3d M = M_m(arm(), q);
  for (int i = 0; i < 3; ++i) M(i, i) += arm().links[static_cast<std::size_t>(i)].armature;
  return M;
}

// The fixed-base plant (M_m + diag(armature)) qdd + C_m qd + g_m = tau, as multibody.cc has it.
Vector3d joint_acceleration(const Vector3d& q, const Vector3d& qd, const Vector3d& tau) {
  BaseMotion base;
  base.g_b = kLevelGravity;
  const VectorXd bias = rne(arm(), q, qd, Vector3d::Zero(), base).tau;  // C_m qd + g_m
  return plant_inertia(q).ldlt().solve(tau - bias);
}

struct State {
  Vector3d q, qd;
};

// One classical RK4 step; torque(state, t) is evaluated at every stage (a continuous-time law)
// or returns a held value (zero-order hold).
template <class TorqueFn>
State rk4(const State& s, double t, double h, TorqueFn&& torque) {
  auto f = [&](const State& x, double tt) {
    return State{x.qd, joint_acceleration(x.q, x.qd, torque(x, tt))};
  };
  auto add = [](const State& x, const State& d, double c) { return State{x.q + c * d.q, x.qd + c * d.qd}; };
  const State k1 = f(s, t);
  const State k2 = f(add(s, k1, h / 2), t + h / 2);
  const State k3 = f(add(s, k2, h / 2), t + h / 2);
  const State k4 = f(add(s, k3, h), t + h);
  return State{s.q + h / 6 * (k1.q + 2 * k2.q + 2 * k3.q + k4.q),
               s.qd + h / 6 * (k1.qd + 2 * k2.qd + 2 * k3.qd + k4.qd)};
}

// Reference in the body frame.
struct Ref {
  Vector3d p, pd, pdd;
};

Vector3d law(const ImpedanceGains& K, const State& x, const Ref& r, const DlsOptions& o = {}) {
  return impedance_torque(arm(), K, o, x.q, x.qd, kLevelGravity, r.p, r.pd, r.pdd);
}

ImpedanceGains gains(double kp, double kd) {
  ImpedanceGains K;
  K.K_P = kp * Matrix3d::Identity();
  K.K_D = kd * Matrix3d::Identity();
  return K;
}

// Minimum-jerk blend s(t/T) = 10 u^3 - 15 u^4 + 6 u^5 and its derivatives.
Vector3d min_jerk(double t, double T) {
  const double u = std::clamp(t / T, 0.0, 1.0);
  return Vector3d(u * u * u * (10 - 15 * u + 6 * u * u), 30 * u * u * (1 - u) * (1 - u) / T,
                  60 * u * (1 - u) * (1 - 2 * u) / (T * T));
}

// ---------------------------------------------------------------------------------------------
// 1. The singularity-robust inverse.

TEST(DlsInverse, EqualsTheInverseAwayFromSingularity) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const DlsOptions o;
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d q(U(rng) * deg(90), deg(75) + U(rng) * deg(75), -deg(75) + U(rng) * deg(75));
    const Matrix3d J = jacobian(q);
    double w = 0, lambda = -1;
    const Eigen::MatrixXd Js = dls_inverse(J, o, &w, &lambda);
    EXPECT_NEAR(w, std::abs(J.determinant()), 64 * kEps * J.norm() * J.norm() * J.norm());
    if (w < o.w0) continue;
    ++checked;
    EXPECT_EQ(lambda, 0.0);
    // Reference inverse in long double (round-off ~1e-19 cond(J), negligible here).
    const Eigen::Matrix<long double, 3, 3> Jl = J.cast<long double>();
    const Matrix3d Jinv = Jl.fullPivLu().inverse().cast<double>();
    const double cond = cond2(J);
    // A backward-stable inverse has forward error <= c eps cond(J) ||J^-1||; the SVD route has
    // c ~ 10 (Jacobi rotations plus the product V S^-1 U^T). 64 leaves headroom for c.
    EXPECT_LE((Js - Jinv).norm(), 64 * kEps * cond * Jinv.norm()) << "q = " << q.transpose();
  }
  EXPECT_GT(checked, 100);  // the sampling did exercise the undamped branch
}

TEST(DlsInverse, MatchesItsDefinitionWhenDampedAndForRedundantJacobians) {
  // J^# = J^T (J J^T + lambda^2 I)^-1, evaluated in long double as the reference. Near-singular
  // J with lambda > 0 (where J J^T + lambda^2 I is well conditioned), and 3 x 4 / 3 x 2 Jacobians.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const DlsOptions o;
  for (int trial = 0; trial < 50; ++trial) {
    for (int n : {2, 3, 4}) {
      Eigen::Matrix3Xd J(3, n);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < n; ++c) J(r, c) = 0.2 * U(rng);
      if (trial % 2 == 0 && n >= 3) J.col(2) = J.col(0) + 1e-3 * J.col(1);  // nearly singular
      double w = 0, lambda = 0;
      const Eigen::MatrixXd Js = dls_inverse(J, o, &w, &lambda);
      const Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic> Jl = J.cast<long double>();
      const Eigen::Matrix<long double, 3, 3> JJt = Jl * Jl.transpose();
      // w = s1 s2 s3 against a long-double SVD (det(J J^T) would lose w ~ 1e-19 to cancellation):
      // each singular value carries an absolute error ~ eps ||J||, so w one of ~ eps ||J||^3.
      const Eigen::JacobiSVD<Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>> svdl(Jl);
      const double w_ref = n < 3 ? 0.0 : static_cast<double>(svdl.singularValues().prod());
      EXPECT_NEAR(w, w_ref, 64 * kEps * std::pow(J.norm(), 3));
      const double l2 = w < o.w0 ? o.lambda_max * o.lambda_max * (1 - (w / o.w0) * (w / o.w0)) : 0.0;
      EXPECT_NEAR(lambda * lambda, l2, 8 * kEps * o.lambda_max * o.lambda_max);
      if (lambda == 0.0 && w == 0.0) continue;
      const Eigen::Matrix<long double, 3, 3> Ml =
          JJt + static_cast<long double>(lambda * lambda) * Eigen::Matrix<long double, 3, 3>::Identity();
      const Eigen::MatrixXd ref = (Jl.transpose() * Ml.inverse()).cast<double>();
      // Damped: cond(J J^T + lambda^2 I) <= (s1^2 + lambda^2) / lambda^2 ~ 30 for these J, and the
      // SVD evaluates the same function with O(eps) relative error per singular value; undamped,
      // forward error c eps cond(J) as above.
      const Eigen::VectorXd s = singular_values(J);
      const double smin = s(s.size() - 1);
      const double amp = lambda > 0 ? (s(0) * s(0) + lambda * lambda) / (lambda * lambda) : s(0) / smin;
      EXPECT_LE((Js - ref).norm(), 64 * kEps * amp * ref.norm()) << "n = " << n << ", w = " << w;
    }
  }
}

// Successive differences of J^#(q) along a sweep of q3 through the straight elbow, at step h.
struct Sweep {
  double max_step = 0;     // max ||J^#(q_k+1) - J^#(q_k)||
  double max_norm = 0;     // max ||J^#||_2
  double max_excess = 0;   // max ||J^#||_2 * 2 lambda over damped samples (<= 1)
  int damped = 0, undamped = 0;
};

Sweep sweep_q3(double h) {
  const DlsOptions o;
  Sweep s;
  Eigen::MatrixXd prev;
  for (double q3 = 0.4; q3 >= -0.4 - 1e-12; q3 -= h) {
    const Vector3d q(0.3, deg(60), q3);
    double w = 0, lambda = 0;
    const Eigen::MatrixXd Js = dls_inverse(jacobian(q), o, &w, &lambda);
    const double nrm = singular_values(Js)(0);
    s.max_norm = std::max(s.max_norm, nrm);
    if (lambda > 0) {
      ++s.damped;
      s.max_excess = std::max(s.max_excess, nrm * 2 * lambda);
    } else {
      ++s.undamped;
    }
    if (prev.size()) s.max_step = std::max(s.max_step, (Js - prev).norm());
    prev = Js;
  }
  return s;
}

TEST(DlsInverse, BoundedAndContinuousThroughTheStraightElbow) {
  // q3 from +0.4 to -0.4 rad at q1 = 0.3, q2 = 60 deg: w = l2 l3 |sin q3| r passes w0 twice and 0.
  const Sweep a = sweep_q3(1e-3), b = sweep_q3(5e-4), c = sweep_q3(2.5e-4);
  std::printf("[ info ] J^# sweep: max ||J^#|| = %.2f rad/m, steps %.3g / %.3g / %.3g at h = 1e-3 / 5e-4 / 2.5e-4\n",
              a.max_norm, a.max_step, b.max_step, c.max_step);
  ASSERT_GT(a.damped, 10);
  ASSERT_GT(a.undamped, 10);
  // ||J^#||_2 = max s / (s^2 + lambda^2) <= 1 / (2 lambda): a few eps of round-off.
  EXPECT_LE(a.max_excess, 1 + 16 * kEps);
  // Undamped, ||J^-1|| <= s1 s2 / w0 with s1 s2 <= (l2 + l3 + d1)^2 ~ 0.15 m^2: 150 rad/m.
  EXPECT_LE(a.max_norm, 150.0);
  // J^# is a smooth function of J and of lambda^2, which is Lipschitz in w = |det J|, itself
  // Lipschitz in q: the largest successive difference is ~ L h, so it halves with h (0.6 allows
  // for the sampled maximum missing the worst point by a fraction of a step). A jump (switching
  // between J^-1 and a damped inverse, or J^-1 blowing up at q3 = 0) would not shrink.
  EXPECT_LE(b.max_step, 0.6 * a.max_step);
  EXPECT_LE(c.max_step, 0.6 * b.max_step);
}

TEST(DlsInverse, RejectsBadInput) {
  EXPECT_THROW(dls_inverse(Eigen::Matrix3Xd(3, 0), {}), std::invalid_argument);
  Matrix3d J = Matrix3d::Identity();
  J(1, 2) = std::nan("");
  EXPECT_THROW(dls_inverse(J, {}), std::invalid_argument);
  EXPECT_THROW(dls_inverse(Matrix3d::Identity(), DlsOptions{0.0, 0.05}), std::invalid_argument);
  EXPECT_THROW(dls_inverse(Matrix3d::Identity(), DlsOptions{1e-3, -1.0}), std::invalid_argument);
  EXPECT_THROW(dls_inverse(Matrix3d::Identity(), DlsOptions{1e-3, INFINITY}), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// 2. The law itself.

TEST(ImpedanceTorque, AtRestOnTargetIsGravityCompensation) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const ImpedanceGains K;
  double m_arm = 0;
  for (const ArmLink& L : arm().links) m_arm += L.mass;
  for (int trial = 0; trial < 100; ++trial) {
    const Vector3d q = trial == 0 ? kQ0 : Vector3d(U(rng) * deg(90), deg(75) + U(rng) * deg(75), -deg(75) + U(rng) * deg(75));
    const Vector3d Phi(0.3 * U(rng), 0.3 * U(rng), M_PI * U(rng));
    const Vector3d g_b = R_nb(Phi).transpose() * kLevelGravity;
    const VectorXd tau = impedance_torque(arm(), K, {}, q, Vector3d::Zero(), g_b, p_e(q),
                                          Vector3d::Zero(), Vector3d::Zero());
    const VectorXd g = g_m(arm(), q, g_b);
    // p_d - p_e is exactly 0, the velocity-product passes see zero velocity and acceleration (an
    // exact zero), so what is left is rne's gravity against g_m's composite-body sum: both are
    // O(dof) sums of m g r terms, round-off a few eps * m_arm * |g| * reach (0.4 m).
    EXPECT_LE((tau - g).norm(), 32 * kEps * m_arm * g_b.norm() * 0.4) << "q = " << q.transpose();
  }
}

TEST(ImpedanceTorque, EqualsEq38WithTheTaskSpaceTermsOfEq39) {
  // Away from singularity the bounded form must be eq. (38) with M_e, C_e of eq. (39) exactly:
  // this checks the derivation and the two-pass Newton-Euler evaluation of M a + C_m x + g_m.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  ImpedanceGains K;
  K.K_P << 120, 10, -5, 10, 90, 3, -5, 3, 150;
  K.K_D << 40, 2, 1, 2, 30, -1, 1, -1, 50;
  int checked = 0;
  for (int trial = 0; trial < 100; ++trial) {
    const Vector3d q(U(rng) * deg(90), deg(75) + U(rng) * deg(75), -deg(75) + U(rng) * deg(75));
    const Vector3d qd = 2.0 * Vector3d(U(rng), U(rng), U(rng));
    const TaskSpaceTerms t = task_space_terms(arm(), q, qd, {});
    if (t.lambda > 0) continue;
    ++checked;
    const Vector3d p_d = t.p_e + 0.02 * Vector3d(U(rng), U(rng), U(rng));
    const Vector3d pd_d(U(rng), U(rng), U(rng)), pdd_d = 3.0 * Vector3d(U(rng), U(rng), U(rng));
    const Vector3d F = t.M_e * pdd_d + t.C_e * pd_d + K.K_D * (pd_d - t.pd_e) + K.K_P * (p_d - t.p_e);
    const Vector3d ref = t.J.transpose() * F + g_m(arm(), q, kLevelGravity);
    const VectorXd tau = impedance_torque(arm(), K, {}, q, qd, kLevelGravity, p_d, pd_d, pdd_d);
    // The reference goes through J^-T twice (M_e, C_e), the law once: relative error
    // c eps cond(J)^2 of the inertial terms' size, with the cond^2 from the reference.
    const double cond = cond2(t.J);
    const double scale = t.J.norm() * (t.M_e.norm() * pdd_d.norm() + t.C_e.norm() * pd_d.norm() +
                                       K.K_D.norm() * (pd_d - t.pd_e).norm() + K.K_P.norm() * (p_d - t.p_e).norm()) +
                         g_m(arm(), q, kLevelGravity).norm();
    EXPECT_LE((tau - ref).norm(), 64 * kEps * cond * cond * scale) << "q = " << q.transpose();
  }
  EXPECT_GT(checked, 50);
}

TEST(ImpedanceTorque, TaskSpaceInertiaIsTheOperationalSpaceInertia) {
  // M_e = J^-T M J^-1 = (J M^-1 J^T)^-1 away from singularity, symmetric positive definite.
  const Vector3d q = contact_pose();
  const TaskSpaceTerms t = task_space_terms(arm(), q, Vector3d::Zero(), {});
  ASSERT_EQ(t.lambda, 0.0);
  const Matrix3d Lambda = (t.J * plant_inertia(q).inverse() * t.J.transpose()).inverse();
  const double cond = cond2(t.J);
  // Both sides carry two inverse Jacobians: c eps cond(J)^2 cond(M) relative.
  const Eigen::VectorXd Meig = symmetric_eigenvalues(plant_inertia(q));
  const double condM = Meig(2) / Meig(0);
  EXPECT_LE((t.M_e - Lambda).norm(), 64 * kEps * cond * cond * condM * Lambda.norm());
  EXPECT_GT(symmetric_eigenvalues(t.M_e)(0), 0.0);
  EXPECT_EQ(t.C_e, Matrix3d::Zero());  // qd = 0: C_m = 0 and Jdot = 0 exactly
}

TEST(ImpedanceTorque, RejectsBadInput) {
  const ImpedanceGains K;
  const VectorXd q = kQ0, z = Vector3d::Zero();
  const Vector3d p = p_e(kQ0), z3 = Vector3d::Zero();
  EXPECT_NO_THROW(impedance_torque(arm(), K, {}, q, z, kLevelGravity, p, z3, z3));
  ImpedanceGains bad = K;
  bad.K_P(0, 1) = 1.0;  // asymmetric
  EXPECT_THROW(impedance_torque(arm(), bad, {}, q, z, kLevelGravity, p, z3, z3), std::invalid_argument);
  bad = K;
  bad.K_D(2, 2) = -1.0;  // indefinite
  EXPECT_THROW(impedance_torque(arm(), bad, {}, q, z, kLevelGravity, p, z3, z3), std::invalid_argument);
  try {
    impedance_torque(arm(), bad, {}, q, z, kLevelGravity, p, z3, z3);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("K_D"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
  EXPECT_THROW(impedance_torque(arm(), K, {}, VectorXd::Zero(2), z, kLevelGravity, p, z3, z3),
               std::invalid_argument);
  VectorXd qn = q;
  qn(1) = NAN;
  EXPECT_THROW(impedance_torque(arm(), K, {}, qn, z, kLevelGravity, p, z3, z3), std::invalid_argument);
  EXPECT_THROW(impedance_torque(arm(), K, {}, q, z, kLevelGravity, p, Vector3d(0, INFINITY, 0), z3),
               std::invalid_argument);
  ArmModel two = arm();
  two.links.pop_back();
  EXPECT_THROW(impedance_torque(two, K, {}, VectorXd::Zero(2), VectorXd::Zero(2), kLevelGravity, p, z3, z3),
               std::invalid_argument);
  EXPECT_THROW(ImpedanceController(two, K), std::invalid_argument);
  EXPECT_THROW(ImpedanceController(arm(), bad), std::invalid_argument);
  EXPECT_THROW(ImpedanceController(arm(), K, -9.81), std::invalid_argument);
  EXPECT_THROW(task_space_terms(two, VectorXd::Zero(2), VectorXd::Zero(2), {}), std::invalid_argument);
}

// Body-frame gravity by hand: g_b = R_nb^T [0 0 g] with R_nb = Rz(psi) Ry(theta) Rx(phi) (ZYX Euler
// angles, eq. (1)) is g [-sin theta, sin phi cos theta, cos phi cos theta].
Vector3d gravity_b(const Vector3d& Phi) {
  return kG * Vector3d(-std::sin(Phi(1)), std::sin(Phi(0)) * std::cos(Phi(1)), std::cos(Phi(0)) * std::cos(Phi(1)));
}

TEST(ImpedanceController, SampledUpdateIsEq38WithAttitudeGravity) {
  // update() at a regular pose inside every joint's range against eq. (38) formed from M_e, C_e of
  // eq. (39) (task_space_terms: M_m and C_m column by column) and g_m at the hand-computed g_b.
  ImpedanceGains K;
  K.K_P << 120, 10, -5, 10, 90, 3, -5, 3, 150;
  K.K_D << 40, 2, 1, 2, 30, -1, 1, -1, 50;
  ImpedanceController c(arm(), K);
  Sensors s;
  s.Phi = Vector3d(0.1, -0.2, 0.7);
  s.q = {0.1, 1.2, -0.6};
  s.qd = {0.3, -0.2, 0.5};
  ArmReference r;
  r.p_e_d = Vector3d(0.01, 0.25, 0.18);
  r.pd_e_d = Vector3d(0.0, 0.1, -0.05);
  r.pdd_e_d = Vector3d(0.2, 0.0, 0.1);
  const Vector3d q(0.1, 1.2, -0.6), qd(0.3, -0.2, 0.5);
  const TaskSpaceTerms t = task_space_terms(arm(), q, qd, {});
  ASSERT_EQ(t.lambda, 0.0);  // undamped: J^# = J^-1, where (38) and the bounded form agree
  const Vector3d g_b = gravity_b(s.Phi);
  const Vector3d F = t.M_e * r.pdd_e_d + t.C_e * r.pd_e_d + K.K_D * (r.pd_e_d - t.pd_e) + K.K_P * (r.p_e_d - t.p_e);
  const Vector3d ref = t.J.transpose() * F + g_m(arm(), q, g_b);
  const auto tau = c.update(s, r);
  EXPECT_EQ(c.status(), 0u);
  // As in EqualsEq38WithTheTaskSpaceTermsOfEq39: the reference goes through J^-T twice.
  const double cond = cond2(t.J);
  const double scale = t.J.norm() * (t.M_e.norm() * r.pdd_e_d.norm() + t.C_e.norm() * r.pd_e_d.norm() +
                                     K.K_D.norm() * (r.pd_e_d - t.pd_e).norm() + K.K_P.norm() * (r.p_e_d - t.p_e).norm()) +
                       g_m(arm(), q, g_b).norm();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(tau[static_cast<std::size_t>(i)], ref(i), 64 * kEps * cond * cond * scale) << i;
  for (int i = 3; i < kMaxArmDof; ++i) EXPECT_EQ(tau[static_cast<std::size_t>(i)], 0.0);
  // The attitude matters: level gravity would give another torque (g_m changes by ~m g l sin 0.2).
  Sensors level = s;
  level.Phi.setZero();
  EXPECT_GT(std::abs(c.update(level, r)[1] - tau[1]), 0.05);
  // No checks per step (the composite controller checks the inputs and refuses non-finite outputs):
  // a non-finite attitude gives non-finite torques, and no exception.
  s.Phi(0) = NAN;
  const auto bad = c.update(s, r);
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(std::isfinite(bad[static_cast<std::size_t>(i)])) << i;
}

TEST(ImpedanceController, ServoVirtualStopPushesBackBeyondTheJointRange) {
  // impedance.h: beyond [q_min, q_max] update() adds -kStopStiffness (q_i - q_lim,i), 20 N m/rad
  // (the documented value), to the law's torque, and nothing inside the range or on its boundary.
  // The law's part is impedance_torque at the same state (checked against eq. (38) above), so the
  // difference is the stop alone, exact to the rounding of one subtraction.
  const double k_stop = 20.0;
  EXPECT_EQ(ImpedanceController::kStopStiffness, k_stop);
  ImpedanceController c(arm(), ImpedanceGains{});
  ArmReference r;
  r.p_e_d = contact_target();
  const Vector3d base(0.2, deg(70), deg(-60));  // inside every range
  for (int j = 0; j < 3; ++j) {
    const ArmLink& L = arm().links[static_cast<std::size_t>(j)];
    struct Probe {
      double q, excess;  // excess: q - q_lim beyond the range, 0 inside or on the boundary
    };
    const Probe probes[] = {{L.q_max + 0.05, 0.05}, {L.q_min - 0.03, -0.03}, {L.q_max, 0.0}, {L.q_min, 0.0},
                            {0.5 * (L.q_min + L.q_max), 0.0}};
    for (const Probe& pr : probes) {
      Vector3d q = base;
      q(j) = pr.q;
      Sensors s;
      for (int i = 0; i < 3; ++i) s.q[static_cast<std::size_t>(i)] = q(i);
      s.qd = {0.1, -0.2, 0.3};
      const Vector3d qd(0.1, -0.2, 0.3);
      const auto tau = c.update(s, r);  // level platform: g_b = [0 0 g]
      const Vector3d law_tau = impedance_torque(arm(), ImpedanceGains{}, {}, q, qd, kLevelGravity, r.p_e_d,
                                                r.pd_e_d, r.pdd_e_d);
      for (int i = 0; i < 3; ++i) {
        const double stop = tau[static_cast<std::size_t>(i)] - law_tau(i);
        const double want = i == j ? -k_stop * pr.excess : 0.0;
        // Rounding: the subtraction tau - law_tau, and q_lim +- excess stored as q (eps |q|, times k_stop).
        EXPECT_NEAR(stop, want, 4 * kEps * (std::abs(law_tau(i)) + std::abs(want)) + 2 * kEps * k_stop * std::abs(pr.q))
            << "joint " << j << " at " << pr.q << " rad, torque on joint " << i;
      }
      // Restoring: the stop's torque points back into the range.
      if (pr.excess != 0.0) {
        EXPECT_LT((tau[static_cast<std::size_t>(j)] - law_tau(j)) * pr.excess, 0.0) << j;
      }
    }
  }
}

TEST(ImpedanceController, StatusTellsWhenTheInverseWasDamped) {
  ImpedanceController c(arm(), ImpedanceGains{});
  Sensors s;
  ArmReference r;
  r.p_e_d = contact_target();
  for (int i = 0; i < 3; ++i) s.q[static_cast<std::size_t>(i)] = kQ0(i);  // straight elbow: singular
  c.update(s, r);
  EXPECT_EQ(c.status(), kStatusArmDamped);
  const Vector3d q = contact_pose();  // w ~ 4.4e-3 m^3 > w0
  for (int i = 0; i < 3; ++i) s.q[static_cast<std::size_t>(i)] = q(i);
  c.update(s, r);
  EXPECT_EQ(c.status(), 0u);
}

// ---------------------------------------------------------------------------------------------
// 3. Closed loop against eq. (40).

// Effective mass along unit u: 1 / (u^T J M^-1 J^T u) = 1 / (u^T M_e^-1 u).
double effective_mass(const Matrix3d& M_e, const Vector3d& u) { return 1.0 / u.dot(M_e.ldlt().solve(u)); }

TEST(ImpedanceClosedLoop, ContactPoseNumbers) {
  const Vector3d q = contact_pose();
  EXPECT_LE((p_e(q) - contact_target()).norm(), 1e-6);
  const TaskSpaceTerms t = task_space_terms(arm(), q, Vector3d::Zero(), {});
  const double m_y = effective_mass(t.M_e, Vector3d::UnitY());
  // 1 / (u^T A^-1 u) <= u^T A u for SPD A and unit u (Cauchy-Schwarz in the A inner product).
  EXPECT_GT(m_y, 0.0);
  EXPECT_LE(m_y, t.M_e(1, 1) * (1 + 8 * kEps));
  const Eigen::VectorXd eig = symmetric_eigenvalues(t.M_e);
  std::printf("[ info ] contact pose q = [%.4f %.4f %.4f] rad = [%.2f %.2f %.2f] deg, w = %.3g m^3\n", q(0), q(1),
              q(2), q(0) * 180 / M_PI, q(1) * 180 / M_PI, q(2) * 180 / M_PI, t.manipulability);
  std::printf("[ info ] effective mass along y_b: %.4f kg; M_e eigenvalues %.4f %.4f %.4f kg\n", m_y,
              eig(0), eig(1), eig(2));
  for (int i = 0; i < 3; ++i) {
    const double m = eig(i);
    std::printf("[ info ] paper gains K_P = 100, K_D = 85: mode mass %.4f kg, wn = %.2f rad/s, zeta = %.2f\n", m,
                std::sqrt(100 / m), 85 / (2 * std::sqrt(100 * m)));
  }
  const double my[3] = {effective_mass(t.M_e, Vector3d::UnitX()), m_y, effective_mass(t.M_e, Vector3d::UnitZ())};
  std::printf("[ info ] effective masses x/y/z %.4f %.4f %.4f kg -> zeta %.2f %.2f %.2f\n", my[0], my[1], my[2],
              85 / (2 * std::sqrt(100 * my[0])), 85 / (2 * std::sqrt(100 * my[1])), 85 / (2 * std::sqrt(100 * my[2])));
}

// Max deviation of the closed-loop end-effector error from the linear model of eq. (40),
// M_e(q0) e'' + K_D e' + K_P e = 0, after a step of p_d.
double step_deviation(const Vector3d& q0, const ImpedanceGains& K, const Vector3d& step, double T, double h) {
  const TaskSpaceTerms t = task_space_terms(arm(), q0, Vector3d::Zero(), {});
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  A.topRightCorner<3, 3>().setIdentity();
  A.bottomLeftCorner<3, 3>() = -t.M_e.ldlt().solve(K.K_P);
  A.bottomRightCorner<3, 3>() = -t.M_e.ldlt().solve(K.K_D);
  const Eigen::Matrix<double, 6, 6> Phi = expm(A * h);
  Eigen::Matrix<double, 6, 1> e_lin;
  e_lin << step, Vector3d::Zero();
  const Ref r{p_e(q0) + step, Vector3d::Zero(), Vector3d::Zero()};
  State x{q0, Vector3d::Zero()};
  double dev = 0;
  for (double time = 0; time < T; time += h) {
    x = rk4(x, time, h, [&](const State& s, double) { return law(K, s, r); });
    e_lin = Phi * e_lin;
    dev = std::max(dev, (r.p - p_e(x.q) - e_lin.head<3>()).norm());
  }
  return dev;
}

TEST(ImpedanceClosedLoop, StepResponseMatchesEq40) {
  // Eq. (40) holds exactly for the nonlinear loop with M_e(q) and C_e(q, qd); it differs from the
  // frozen linear model only through (M_e(q) - M_e(q0)) e'' = O(|dq|) O(step) and C_e(q, qd) e' =
  // O(step^2): the deviation is second order in the step, i.e. a fraction ~ step / L of it, L the
  // length over which the arm's inertia changes. Measured here (the [ info ] lines): L ~ 0.09 m
  // along y_b (the radial direction, where M_e changes fastest), ~0.25 m along z_b, ~0.7 m along
  // x_b. Hence 2 % holds for a 5 mm step with the paper's heavily damped gains (inertia barely
  // matters: 0.04 %), but the lightly damped case (zeta = 0.5, where inertia shapes the response)
  // deviates 5.9 % along y_b at 5 mm; it is run at 1 mm (~1.2 %), and the second-order claim itself
  // is checked: doubling the step quadruples the deviation.
  const Vector3d q0 = contact_pose();
  const TaskSpaceTerms t = task_space_terms(arm(), q0, Vector3d::Zero(), {});
  for (int axis = 0; axis < 3; ++axis) {
    const Vector3d u = Vector3d::Unit(axis);
    // Paper: overdamped (slow pole K_P / K_D = 1.2 /s, fast ~K_D / m ~ 400 /s): 3 s, h = 0.5 ms
    // (h * 400 = 0.2, RK4 local error ~ 0.2^5 / 120 per step).
    const double dev_paper = step_deviation(q0, gains(100, 85), 0.005 * u, 3.0, 5e-4);
    // zeta = 0.5 on this axis: K_D = 2 zeta sqrt(K_P m), m the effective mass along u; settles in 1.5 s.
    const double m = effective_mass(t.M_e, u);
    const double kd = 2 * 0.5 * std::sqrt(100 * m);
    const double dev_1 = step_deviation(q0, gains(100, kd), 0.001 * u, 1.5, 5e-4);
    const double dev_2 = step_deviation(q0, gains(100, kd), 0.002 * u, 1.5, 5e-4);
    std::printf("[ info ] step %c: deviation from eq. (40): paper gains, 5 mm: %.3f %%; zeta 0.5 (K_D = %.2f), "
                "1 mm: %.3f %%, 2 mm: %.3f %%\n",
                "xyz"[axis], 100 * dev_paper / 0.005, kd, 100 * dev_1 / 0.001, 100 * dev_2 / 0.002);
    EXPECT_LE(dev_paper, 0.02 * 0.005);
    EXPECT_LE(dev_1, 0.02 * 0.001);
    // Second order: dev(2 mm) / dev(1 mm) = 4 up to the third-order terms, O(step / L) ~ 2 %.
    // Along y_b at this pose the second-order deviation itself is ten times smaller (0.017 % of the step
    // against 0.16 % on x_b, z_b), so the third-order terms weigh more in the ratio: measured 4.19, and
    // the 2 % estimate above does not hold there (kept at the earlier 10 %; x_b, z_b measured 4.01).
    EXPECT_NEAR(dev_2 / dev_1, 4.0, 4.0 * (axis == 1 ? 0.1 : 0.02));
  }
}

// ---------------------------------------------------------------------------------------------
// 4. Through the singularity.

struct DriveResult {
  double tau_max = 0, dtau_max = 0, err_max = 0, err_end = 0;
  Vector3d q_end = Vector3d::Zero();
};

// Drives the arm from x0 along ref(t) for T s, the law evaluated at every RK4 stage (h = 0.25 ms),
// sampling the torque at 1 kHz.
template <class RefFn>
DriveResult drive(State x, RefFn&& ref, double T) {
  const ImpedanceGains K = gains(100, 85);
  DriveResult out;
  Vector3d prev = law(K, x, ref(0.0));
  const double h = 2.5e-4;
  const int sub = 4;
  for (int k = 0; k < static_cast<int>(std::lround(T * 1000)); ++k) {
    for (int j = 0; j < sub; ++j) {
      const double t = (k * sub + j) * h;
      x = rk4(x, t, h, [&](const State& s, double tt) { return law(K, s, ref(tt)); });
    }
    const double t = (k + 1) * 1e-3;
    const Vector3d tau = law(K, x, ref(t));
    EXPECT_TRUE(tau.allFinite());
    out.tau_max = std::max(out.tau_max, tau.cwiseAbs().maxCoeff());
    out.dtau_max = std::max(out.dtau_max, (tau - prev).cwiseAbs().maxCoeff());
    out.err_end = (ref(t).p - p_e(x.q)).norm();
    out.err_max = std::max(out.err_max, out.err_end);
    prev = tau;
  }
  out.q_end = x.q;
  return out;
}

// The reference of a joint path q(t): p = p_e(q), pd = J qd, pdd = J qdd + Jdot qd.
Ref joint_path_ref(const Vector3d& qa, const Vector3d& qb, double t, double T) {
  const Vector3d s = min_jerk(t, T);
  const Vector3d q = qa + s(0) * (qb - qa), qd = s(1) * (qb - qa), qdd = s(2) * (qb - qa);
  const ArmKinematics k = arm_kinematics(arm(), q);
  return Ref{k.p_e, k.J_eb * qd, k.J_eb * qdd + J_eb_dot(arm(), q, qd) * qd};
}

TEST(ImpedanceClosedLoop, BoundedAndContinuousThroughTheStraightElbow) {
  // q3 from +0.05 rad through 0 (w = 0) to -0.4 rad in 1 s, q1 = 0.3, q2 = 60 deg held.
  const Vector3d qa(0.3, deg(60), 0.05), qb(0.3, deg(60), -0.4);
  const DriveResult r = drive(State{qa, Vector3d::Zero()}, [&](double t) { return joint_path_ref(qa, qb, t, 1.0); }, 1.5);
  std::printf("[ info ] elbow crossing: max |tau| %.3f N m, max step %.4f N m per ms, max error %.2f mm, final %.3f mm\n",
              r.tau_max, r.dtau_max, 1e3 * r.err_max, 1e3 * r.err_end);
  // Bounds: the servos' tau_max = 4.1 N m; per-sample steps well below the 0.04 N m that 4.1 N m
  // ramped over 100 ms would take (a J^-1 feed-forward blowing up, or a switch between J^-1 and
  // the damped inverse, would show as spikes far above it).
  EXPECT_LE(r.tau_max, 4.1);
  EXPECT_LE(r.dtau_max, 0.04);
  EXPECT_LE(r.err_max, 0.01);
  // The elbow did bend through q3 = 0 to the other side. (Not to -0.4 yet: near the straight
  // elbow a radial error of a few mm is ~0.1 rad of q3, d(radial)/dq3 ~ l2 l3 sin q3 / r ~ 0.02 m,
  // and it decays with the slow pole K_P / K_D.)
  EXPECT_LT(r.q_end(2), -0.1);
}

TEST(ImpedanceClosedLoop, ExtendsFromThePaperInitialPoseToTheWall) {
  // q0 = [0, 90, 0] deg is doubly singular (straight elbow, end effector on joint 1's axis Z_b):
  // J has rank 1. Straight-line reference to the contact point in 2 s (minimum jerk), 2 s hold
  // (the lag left at the end of the motion decays with the slow pole K_P / K_D = 1.18 /s).
  const Vector3d pa = p_e(kQ0), pb = contact_target();
  auto ref = [&](double t) {
    const Vector3d s = min_jerk(t, 2.0);
    return Ref{pa + s(0) * (pb - pa), s(1) * (pb - pa), s(2) * (pb - pa)};
  };
  const DriveResult r = drive(State{kQ0, Vector3d::Zero()}, ref, 4.0);
  std::printf("[ info ] extension from q0: max |tau| %.3f N m, max step %.4f N m per ms, max error %.2f mm, final %.3f mm\n",
              r.tau_max, r.dtau_max, 1e3 * r.err_max, 1e3 * r.err_end);
  EXPECT_LE(r.tau_max, 4.1);
  EXPECT_LE(r.dtau_max, 0.04);
  EXPECT_LE(r.err_end, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// 5. The sampled implementation at the spec's 400 Hz.

// Spectral radius of the sampled loop linearised at the equilibrium q* (p_d = p_e(q*)), torque
// held over Ts: plant M dq'' = dtau - G dq (G = dg_m/dq), law dtau_k = (G - J^T K_P J) dq_k -
// J^T K_D J dq'_k (g_m(q_k) tracks the sampled pose; feed-forward terms vanish at rest).
double sampled_spectral_radius(const Vector3d& q, const ImpedanceGains& K, double Ts) {
  const Matrix3d M = plant_inertia(q), J = jacobian(q);
  Matrix3d G;
  const double d = 1e-6;  // central difference: error O(d^2 g''') ~ 1e-12 relative
  for (int j = 0; j < 3; ++j) {
    Vector3d qp = q, qm = q;
    qp(j) += d;
    qm(j) -= d;
    G.col(j) = (g_m(arm(), qp, kLevelGravity) - g_m(arm(), qm, kLevelGravity)) / (2 * d);
  }
  const Matrix3d Minv = M.inverse();
  Eigen::Matrix<double, 9, 9> Ab = Eigen::Matrix<double, 9, 9>::Zero();
  Ab.block<3, 3>(0, 3).setIdentity();
  Ab.block<3, 3>(3, 0) = -Minv * G;
  Ab.block<3, 3>(3, 6) = Minv;
  const Eigen::Matrix<double, 9, 9> E = expm(Ab * Ts);
  Eigen::Matrix<double, 3, 6> F;
  F << G - J.transpose() * K.K_P * J, -J.transpose() * K.K_D * J;
  const Eigen::Matrix<double, 6, 6> Acl = E.topLeftCorner<6, 6>() + E.topRightCorner<6, 3>() * F;
  return eigenvalues(Acl).cwiseAbs().maxCoeff();
}

TEST(ImpedanceSampled, StableAt400HzWithArmature) {
  const double Ts = 1.0 / 400;
  const ImpedanceGains K = gains(100, 85);
  // Linearised, over a grid of the joint ranges. At poses with w >= w0 the continuous loop is
  // asymptotically stable and the sampled one must be too (rho < 1). At singular poses J^T K J
  // leaves the null-space motion of J without stiffness or damping in the continuous loop as
  // well: a double eigenvalue at 1. That Jordan pair moves by ~sqrt of any perturbation (here the
  // finite-difference G, ~1e-10 relative), so it is checked against rho <= 1 + 1e-6: growth below
  // 0.04 %/s at 400 Hz, i.e. sampling adds no instability the nonlinear terms would not decide.
  double rho_regular = 0, rho_singular = 0, lam_max = 0;
  Vector3d q_worst = Vector3d::Zero(), q_fast = Vector3d::Zero();
  for (int i = 0; i <= 6; ++i)
    for (int j = 0; j <= 10; ++j)
      for (int k = 0; k <= 10; ++k) {
        const Vector3d q(deg(-90 + 30 * i), deg(15 * j), deg(-15 * k));
        const double rho = sampled_spectral_radius(q, K, Ts);
        const Matrix3d J = jacobian(q);
        const double lam = eigenvalues(plant_inertia(q).inverse() * J.transpose() * K.K_D * J).real().maxCoeff();
        if (lam > lam_max) {
          lam_max = lam;
          q_fast = q;
        }
        if (std::abs(J.determinant()) >= DlsOptions{}.w0) {
          if (rho > rho_regular) {
            rho_regular = rho;
            q_worst = q;
          }
        } else {
          rho_singular = std::max(rho_singular, rho);
        }
      }
  // The margin at the fastest pose: the largest K_D scale that stays stable at 400 Hz, and the
  // lowest stable rate with the paper's gains (bisection on rho = 1).
  auto bisect = [](auto&& rho_of, double lo, double hi) {
    for (int it = 0; it < 30; ++it) {
      const double mid = 0.5 * (lo + hi);
      (rho_of(mid) < 1.0 ? lo : hi) = mid;
    }
    return lo;
  };
  const Vector3d q_probe = q_fast + Vector3d(0, 0, -deg(5));  // just off the singular pose
  const double kd_scale = bisect([&](double c) { return sampled_spectral_radius(q_probe, gains(100, 85 * c), Ts); }, 1.0, 10.0);
  const double ts_max = bisect([&](double T) { return sampled_spectral_radius(q_probe, K, T); }, Ts, 10 * Ts);
  const double rho_contact = sampled_spectral_radius(contact_pose(), K, Ts);
  std::printf("[ info ] 400 Hz ZOH, paper gains: rho %.5f at the contact pose, worst regular %.5f at q = "
              "[%.0f %.0f %.0f] deg, singular poses %.12f\n",
              rho_contact, rho_regular, q_worst(0) * 180 / M_PI, q_worst(1) * 180 / M_PI, q_worst(2) * 180 / M_PI,
              rho_singular);
  std::printf("[ info ] fastest damping mode eig(M^-1 J^T K_D J) = %.0f rad/s at q = [%.0f %.0f %.0f] deg "
              "(x Ts = %.3f, first-order limit 2); 5 deg off it: stable up to K_D x %.2f, or down to %.0f Hz\n",
              lam_max, q_fast(0) * 180 / M_PI, q_fast(1) * 180 / M_PI, q_fast(2) * 180 / M_PI, lam_max * Ts, kd_scale,
              1.0 / ts_max);
  EXPECT_LT(rho_contact, 1.0);
  EXPECT_LT(rho_regular, 1.0);
  EXPECT_LE(rho_singular, 1.0 + 1e-6);
  EXPECT_GT(kd_scale, 1.0);

  // Nonlinear: 5 mm steps at the contact pose, torque computed at 400 Hz and held, plant by RK4
  // at 4 substeps per period. The error must decay: after 5 s the overdamped slow mode
  // (K_P / K_D = 1.18 /s) leaves exp(-5.9) = 0.3 % of the step; require < 1 %.
  const Vector3d q0 = contact_pose();
  for (int axis = 0; axis < 3; ++axis) {
    const Ref r{p_e(q0) + 0.005 * Vector3d::Unit(axis), Vector3d::Zero(), Vector3d::Zero()};
    State x{q0, Vector3d::Zero()};
    double err = 0;
    for (int k = 0; k < 2000; ++k) {
      const Vector3d tau = law(K, x, r);
      for (int j = 0; j < 4; ++j) x = rk4(x, 0, Ts / 4, [&](const State&, double) { return tau; });
    }
    err = (r.p - p_e(x.q)).norm();
    EXPECT_LE(err, 0.01 * 0.005) << "axis " << axis;
    EXPECT_LE(x.qd.norm(), 1e-3);
  }

  // Nonlinear through the singular start: the extension from q0 (test 4's path) sampled at 400 Hz.
  const Vector3d pa = p_e(kQ0), pb = contact_target();
  State x{kQ0, Vector3d::Zero()};
  double tau_max = 0;
  for (int k = 0; k < 1600; ++k) {  // 4 s
    const Vector3d s3 = min_jerk(k * Ts, 2.0);
    const Vector3d tau = law(K, x, Ref{pa + s3(0) * (pb - pa), s3(1) * (pb - pa), s3(2) * (pb - pa)});
    tau_max = std::max(tau_max, tau.cwiseAbs().maxCoeff());
    for (int j = 0; j < 4; ++j) x = rk4(x, 0, Ts / 4, [&](const State&, double) { return tau; });
  }
  std::printf("[ info ] 400 Hz extension from q0: max |tau| %.3f N m, final error %.3f mm\n", tau_max,
              1e3 * (pb - p_e(x.q)).norm());
  EXPECT_LE(tau_max, 4.1);
  EXPECT_LE((pb - p_e(x.q)).norm(), 1e-3);
}

}  // namespace
}  // namespace amcgen
