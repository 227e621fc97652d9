#include "amcgen/synthesis/disturbance_bound.h"

#include "amcgen/model/vehicle_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "amcgen/model/spec.h"
#include "arm_test_model.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {


// Table 1's platform: m_b = 4.6 kg, I_b = diag(0.092, 0.283, 0.245) kg m^2.
constexpr double kMb = 4.6;
Eigen::Matrix3d paper_I_b() { return Eigen::Vector3d(0.092, 0.283, 0.245).asDiagonal(); }

Spec default_spec() {
  return load_spec(std::string(AMCGEN_SOURCE_DIR) + "/design/specs/ducted_fan_am.yaml");
}

// A point mass m at the end of a massless rod of length l, turning about Z_b (vertical):
// a single D-H link a = l with the centre of mass at o_1 and no rotational inertia.
ArmModel point_mass_arm(double m, double l, double q_min, double q_max, double qd_max,
                        double qdd_max) {
  ArmModel arm;
  ArmLink L;
  L.a = l;
  L.q_min = q_min;
  L.q_max = q_max;
  L.mass = m;
  L.qd_max = qd_max;
  L.qdd_max = qdd_max;
  L.tau_max = 1.0;
  arm.links.push_back(L);
  return arm;
}

// By hand for point_mass_arm: with c = l (cos q, sin q, 0) and z = Z_b, the mass accelerates
// a_c = qdd z x c - qd^2 c, and the arm pushes the platform with f_arm = m (g_b - a_c) and
// n_arm = c x f_arm = -m qdd l^2 z + m l g (sin q, -cos q, 0) (c x c = 0, c x (z x c) = l^2 z).
Vector9d point_mass_mu(double m, double l, double m_b, const Eigen::Matrix3d& I_b, double q,
                       double qd, double qdd, double q_trim, double g) {
  const Eigen::Vector3d c(std::cos(q), std::sin(q), 0.0), t(-std::sin(q), std::cos(q), 0.0);
  const Eigen::Vector3d df = -m * l * (qdd * t - qd * qd * c);
  const Eigen::Vector3d dn(m * l * g * (std::sin(q) - std::sin(q_trim)),
                           -m * l * g * (std::cos(q) - std::cos(q_trim)), -m * qdd * l * l);
  Vector9d mu = Vector9d::Zero();
  mu.segment<3>(0) = df / m_b;
  mu.segment<3>(3) = I_b.inverse() * dn;
  return mu;
}

TEST(ArmDisturbanceStatic, ExactlyZeroAtTheTrimPoseAtRest) {
  // The trim wrench and the wrench at the same (q, 0, 0) come from identical floating-point
  // operations, so their difference is exactly zero, not just small.
  const ArmModel arm = test::paper_arm();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3);
  const Vector9d mu =
      arm_disturbance_static(arm, kMb, paper_I_b(), paper_trim_pose(), zero, zero, paper_trim_pose(), 9.81);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(mu(i), 0.0) << i;
  std::mt19937 rng(11);
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd q = test::random_q(rng, arm);
    EXPECT_EQ(arm_disturbance_static(arm, kMb, paper_I_b(), q, zero, zero, q, 9.81).norm(), 0.0);
  }
}

TEST(ArmDisturbanceStatic, PointMassMatchesTheHandFormula) {
  const double m = 0.7, l = 0.3, g = 9.81;
  const ArmModel arm = point_mass_arm(m, l, -M_PI, M_PI, 5.0, 20.0);
  const Eigen::Matrix3d I_b = Eigen::Vector3d(0.05, 0.2, 0.3).asDiagonal();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const double q = M_PI * u(rng), qt = M_PI * u(rng), qd = 5.0 * u(rng), qdd = 20.0 * u(rng);
    const Vector9d mu = arm_disturbance_static(arm, 1.3, I_b, Eigen::VectorXd::Constant(1, q),
                                               Eigen::VectorXd::Constant(1, qd),
                                               Eigen::VectorXd::Constant(1, qdd),
                                               Eigen::VectorXd::Constant(1, qt), g);
    const Vector9d expect = point_mass_mu(m, l, 1.3, I_b, q, qd, qdd, qt, g);
    // Both sides are a few dozen flops on terms no larger than `scale`, each rounding by at
    // most eps relative; 64 eps covers the accumulation and the cos/sin of q.
    const double scale = m * l * (std::abs(qdd) + qd * qd + l * std::abs(qdd) + 2 * g) / 0.05;
    EXPECT_LE((mu - expect).cwiseAbs().maxCoeff(), 64 * kEps * scale) << "q " << q;
    EXPECT_EQ(mu.tail<3>().norm(), 0.0);  // the Euler-angle rows carry no disturbance
  }
}

TEST(DisturbanceBound, PointMassClosedFormInteriorMaximum) {
  // With I_x = I_y = I, ||mu||^2 = (m l qdd / m_b)^2 + (m l^2 qdd / I_z)^2
  //                               + (m l g / I)^2 |e^{iq} - e^{iq_t}|^2,
  // and |e^{iq} - e^{iq_t}|^2 = 4 sin^2((q - q_t)/2), largest (4) at q = q_t + pi. The range
  // [-1, 4] rad holds q_t + pi = pi inside, so the maximiser is interior (no corner has it),
  // and the sign of qdd does not matter.
  const double m = 0.6, l = 0.25, g = 9.81, qdd_max = 12.0, I = 0.1, Iz = 0.2;
  const ArmModel arm = point_mass_arm(m, l, -1.0, 4.0, 5.0, qdd_max);
  const Eigen::Matrix3d I_b = Eigen::Vector3d(I, I, Iz).asDiagonal();
  const DisturbanceBound b = disturbance_bound(arm, kMb, I_b, Eigen::VectorXd::Zero(1), 1.2, g);
  const double a = m * l * qdd_max / kMb, c = m * l * l * qdd_max / Iz, d = m * l * g / I;
  const double expect = std::sqrt(a * a + c * c + 4 * d * d);
  // The polish stops within xtol_rel = 1e-10 of the maximiser where the objective is flat to
  // second order, so the value is exact to rounding (a few eps); 1e-12 leaves room for rne.
  EXPECT_NEAR(b.max_norm, expect, 1e-12 * expect);
  // The maximiser itself is only determined to about sqrt(eps) by a flat maximum.
  EXPECT_NEAR(b.q_worst(0), M_PI, 1e-6);
  EXPECT_EQ(std::abs(b.qdd_worst(0)), qdd_max);
  EXPECT_EQ(b.qd_worst(0), 0.0);
  EXPECT_DOUBLE_EQ(b.M, 1.2 * expect);
  EXPECT_GT(b.evaluations, 0);
}

TEST(DisturbanceBound, PointMassWithJointSpeedAddsTheCentripetalForce) {
  // With speeds searched, |Delta f| = m l sqrt(qdd^2 + qd^4) (tangential and centripetal
  // parts are orthogonal) and the moment is unchanged (c x c = 0): largest at |qd| = qd_max.
  const double m = 0.6, l = 0.25, g = 9.81, qdd_max = 12.0, qd_max = 4.0, I = 0.1, Iz = 0.2;
  const ArmModel arm = point_mass_arm(m, l, -1.0, 4.0, qd_max, qdd_max);
  const Eigen::Matrix3d I_b = Eigen::Vector3d(I, I, Iz).asDiagonal();
  DisturbanceBoundOptions opt;
  opt.include_joint_speed = true;
  const DisturbanceBound b = disturbance_bound(arm, kMb, I_b, Eigen::VectorXd::Zero(1), 1.0, g, opt);
  const double a2 = std::pow(m * l / kMb, 2) * (qdd_max * qdd_max + std::pow(qd_max, 4));
  const double c = m * l * l * qdd_max / Iz, d = m * l * g / I;
  const double expect = std::sqrt(a2 + c * c + 4 * d * d);
  // The speed maximum sits on its bound, where the value error is first order in the polish
  // step: |d||mu||/d qd| qd_max xtol_rel is ~1e-10 relative; 1e-9 leaves a factor of ten.
  EXPECT_NEAR(b.max_norm, expect, 1e-9 * expect);
  EXPECT_NEAR(std::abs(b.qd_worst(0)), qd_max, 1e-6);
  EXPECT_NEAR(b.q_worst(0), M_PI, 1e-5);
}

// The largest ||mu|| over a grid of poses (n points per joint, bounds included) and all qdd
// sign patterns: feasible points, so it can never exceed the true maximum.
template <class Mu>
double grid_max_of(const ArmModel& arm, int n, Mu&& mu) {
  const int dof = arm.dof();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(dof);
  Eigen::VectorXd q(dof), qdd(dof);
  double best = 0.0;
  long cells = 1;
  for (int i = 0; i < dof; ++i) cells *= n;
  for (long k = 0; k < cells; ++k) {
    long r = k;
    for (int i = 0; i < dof; ++i) {
      const ArmLink& L = arm.links[static_cast<size_t>(i)];
      q(i) = L.q_min + (L.q_max - L.q_min) * static_cast<double>(r % n) / (n - 1);
      r /= n;
    }
    for (int s = 0; s < (1 << dof); ++s) {
      for (int i = 0; i < dof; ++i)
        qdd(i) = ((s >> i) & 1) ? -arm.links[static_cast<size_t>(i)].qdd_max
                                : arm.links[static_cast<size_t>(i)].qdd_max;
      best = std::max(best, mu(q, zero, qdd).norm());
    }
  }
  return best;
}

double grid_max(const ArmModel& arm, double m_b, const Eigen::Matrix3d& I_b, const Eigen::VectorXd& q_trim, double g,
                int n) {
  return grid_max_of(arm, n, [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) {
    return arm_disturbance_static(arm, m_b, I_b, q, qd, qdd, q_trim, g);
  });
}

Matrix6d identified_inertia_at_trim(const Spec& spec) {
  return identified_inertia(spec, std::array<double, kMaxArmDof>{0.0, 0.5 * M_PI, 0.0});
}

// A grid point can beat the search by at most the polish error: second order in the final
// step at an interior maximum, first order (|grad| * xtol_rel * |q|, ~1e-10 relative) when
// the maximum sits on a joint limit. 1e-9 is ten times that.
constexpr double kPolishTol = 1e-9;

void expect_consistent(const DisturbanceBound& b, const ArmModel& arm, double m_b,
                       const Eigen::Matrix3d& I_b, const Eigen::VectorXd& q_trim, double g) {
  ASSERT_EQ(b.q_worst.size(), arm.dof());
  for (int i = 0; i < arm.dof(); ++i) {
    const ArmLink& L = arm.links[static_cast<size_t>(i)];
    EXPECT_GE(b.q_worst(i), L.q_min);
    EXPECT_LE(b.q_worst(i), L.q_max);
    EXPECT_EQ(std::abs(b.qdd_worst(i)), L.qdd_max);
  }
  const Vector9d mu = arm_disturbance_static(arm, m_b, I_b, b.q_worst, b.qd_worst, b.qdd_worst, q_trim, g);
  EXPECT_EQ(mu, b.mu_worst);
  EXPECT_EQ(mu.norm(), b.max_norm);
  EXPECT_EQ(b.M, b.relaxation * b.max_norm);
}

TEST(DisturbanceBound, PaperArmIsNotBeatenByADenseGrid) {
  const ArmModel arm = test::paper_arm();
  const DisturbanceBound b = disturbance_bound(arm, kMb, paper_I_b(), paper_trim_pose(), 1.2, 9.81);
  expect_consistent(b, arm, kMb, paper_I_b(), paper_trim_pose(), 9.81);
  const double grid = grid_max(arm, kMb, paper_I_b(), paper_trim_pose(), 9.81, 25);
  EXPECT_LE(grid, b.max_norm * (1 + kPolishTol));
  // And the search is not vacuous: the grid comes close (its spacing is 7.5 deg at most).
  EXPECT_GE(grid, 0.9 * b.max_norm);
}

// The default spec reads eq. (5) as the whole vehicle's (hover_model.identified_on: vehicle): mu_m is the
// arm's wrench beyond its trim as accelerations of the composite body at q0.
TEST(DisturbanceBound, DefaultSpecIsNotBeatenByADenseGrid) {
  const Spec spec = default_spec();
  ASSERT_EQ(spec.hover_model.identified_on, HoverReading::vehicle);
  const DisturbanceBound b = disturbance_bound(spec);
  const Matrix6d M_id = identified_inertia_at_trim(spec);
  const double g = spec.frames.gravity;
  const Vector9d mu = arm_disturbance_static(spec.arm, M_id, b.q_worst, b.qd_worst, b.qdd_worst, paper_trim_pose(), g);
  EXPECT_EQ(mu, b.mu_worst);
  EXPECT_EQ(mu.norm(), b.max_norm);
  EXPECT_EQ(b.relaxation, spec.adaptive.bound_relaxation);
  const double grid =
      grid_max_of(spec.arm, 25, [&](const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd) {
        return arm_disturbance_static(spec.arm, M_id, q, qd, qdd, paper_trim_pose(), g);
      });
  EXPECT_LE(grid, b.max_norm * (1 + kPolishTol));
  EXPECT_GE(grid, 0.9 * b.max_norm);
  std::cout << "default spec: M = " << b.M << " (max ||mu_m|| " << b.max_norm << ", relaxation "
            << b.relaxation << ") at q = [" << b.q_worst.transpose() * 180 / M_PI
            << "] deg, qdd = [" << b.qdd_worst.transpose() << "] rad/s^2, mu = ["
            << b.mu_worst.transpose() << "], " << b.evaluations << " evaluations\n";
  DisturbanceBoundOptions opt;
  opt.include_joint_speed = true;
  const DisturbanceBound bs = disturbance_bound(spec, paper_trim_pose(), opt);
  std::cout << "with joint speeds: M = " << bs.M << " at q = [" << bs.q_worst.transpose() * 180 / M_PI
            << "] deg, qd = [" << bs.qd_worst.transpose() << "], " << bs.evaluations << " evaluations\n";
  // qd = 0 is inside the larger search box, so the larger search must not come out lower.
  EXPECT_GE(bs.max_norm, b.max_norm * (1 - kPolishTol));
}

TEST(DisturbanceBound, RandomArmsAreNotBeatenByRandomSamples) {
  std::mt19937 rng(2024);
  std::uniform_int_distribution<int> sign(0, 1);
  for (int trial = 0; trial < 4; ++trial) {
    ArmModel arm = test::random_arm(rng, 2 + trial % 2);
    for (ArmLink& L : arm.links) L.qdd_max = 15.0;
    const Eigen::VectorXd q_trim = test::random_q(rng, arm);
    const DisturbanceBound b = disturbance_bound(arm, 3.0, paper_I_b(), q_trim, 1.0, 9.81);
    expect_consistent(b, arm, 3.0, paper_I_b(), q_trim, 9.81);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm.dof());
    double sampled = 0.0;
    for (int k = 0; k < 4000; ++k) {
      Eigen::VectorXd qdd(arm.dof());
      for (int i = 0; i < arm.dof(); ++i) qdd(i) = sign(rng) ? 15.0 : -15.0;
      const Eigen::VectorXd q = test::random_q(rng, arm);
      sampled = std::max(sampled, arm_disturbance_static(arm, 3.0, paper_I_b(), q, zero, qdd, q_trim, 9.81).norm());
    }
    EXPECT_LE(sampled, b.max_norm * (1 + kPolishTol)) << "trial " << trial;
  }
}

TEST(DisturbanceBound, RelaxationScalesMExactly) {
  // The search does not depend on the relaxation, so max_norm is bitwise the same and M is
  // exactly one rounded product.
  const ArmModel arm = test::paper_arm();
  const DisturbanceBound b1 = disturbance_bound(arm, kMb, paper_I_b(), paper_trim_pose(), 1.0, 9.81);
  const DisturbanceBound b2 = disturbance_bound(arm, kMb, paper_I_b(), paper_trim_pose(), 2.5, 9.81);
  EXPECT_EQ(b1.M, b1.max_norm);
  EXPECT_EQ(b1.max_norm, b2.max_norm);
  EXPECT_EQ(b2.M, 2.5 * b1.max_norm);
  EXPECT_EQ(b2.relaxation, 2.5);
  EXPECT_EQ(b1.q_worst, b2.q_worst);
  EXPECT_EQ(b1.evaluations, b2.evaluations);
}

TEST(DisturbanceBound, SpecOverloadUsesTheSpecsValuesAndReading) {
  Spec spec = default_spec();
  const DisturbanceBound a = disturbance_bound(spec);
  const DisturbanceBound b = disturbance_bound(spec.arm, identified_inertia_at_trim(spec), paper_trim_pose(),
                                               spec.adaptive.bound_relaxation, spec.frames.gravity);
  EXPECT_EQ(a.M, b.M);
  EXPECT_EQ(a.q_worst, b.q_worst);
  spec.hover_model.identified_on = HoverReading::platform;
  const DisturbanceBound c = disturbance_bound(spec);
  const DisturbanceBound d = disturbance_bound(spec.arm, spec.vehicle.m_b, spec.vehicle.I_b, paper_trim_pose(),
                                               spec.adaptive.bound_relaxation, spec.frames.gravity);
  EXPECT_EQ(c.M, d.M);
  EXPECT_EQ(c.q_worst, d.q_worst);
  // The whole vehicle is heavier than the platform: the same arm disturbs it less.
  EXPECT_LT(a.M, c.M);
  EXPECT_EQ(paper_trim_pose(), Eigen::Vector3d(0.0, test::deg(90.0), 0.0));
}

// With the platform as the identified body the two overloads are the same law: M_id = spatial_inertia(m_b, 0, I_b)
// is block diagonal, so mu_m = [f / m_b; I_b^-1 n] to rounding.
TEST(DisturbanceBound, SpatialOverloadOfThePlatformIsThePlatformLaw) {
  const ArmModel arm = test::paper_arm();
  const Matrix6d M = spatial_inertia(kMb, Eigen::Vector3d::Zero(), paper_I_b());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(3);
  for (const Eigen::Vector3d& q : {Eigen::Vector3d(0.1, 0.4, -0.3), Eigen::Vector3d(-0.9, 2.0, -1.5)}) {
    const Eigen::Vector3d qdd(10, -10, 10);
    const Vector9d a = arm_disturbance_static(arm, kMb, paper_I_b(), q, zero, qdd, paper_trim_pose(), 9.81);
    const Vector9d b = arm_disturbance_static(arm, M, q, zero, qdd, paper_trim_pose(), 9.81);
    EXPECT_LE((a - b).norm(), 64 * kEps * a.norm());
  }
  Matrix6d bad = M;
  bad(0, 3) = 1.0;  // not symmetric
  EXPECT_THROW(arm_disturbance_static(arm, bad, zero, zero, zero, paper_trim_pose(), 9.81), std::invalid_argument);
}

TEST(DisturbanceBound, RejectsBadInput) {
  const ArmModel arm = test::paper_arm();
  const Eigen::Matrix3d I = paper_I_b();
  const Eigen::VectorXd qt = paper_trim_pose(), z = Eigen::VectorXd::Zero(3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(disturbance_bound(arm, kMb, I, Eigen::VectorXd::Zero(2), 1.2, 9.81), std::invalid_argument);
  EXPECT_THROW(disturbance_bound(arm, 0.0, I, qt, 1.2, 9.81), std::invalid_argument);
  EXPECT_THROW(disturbance_bound(arm, kMb, -I, qt, 1.2, 9.81), std::invalid_argument);
  Eigen::Matrix3d asym = I;
  asym(0, 1) = 0.01;
  EXPECT_THROW(disturbance_bound(arm, kMb, asym, qt, 1.2, 9.81), std::invalid_argument);
  EXPECT_THROW(disturbance_bound(arm, kMb, I, qt, 0.9, 9.81), std::invalid_argument);
  EXPECT_THROW(disturbance_bound(arm, kMb, I, qt, nan, 9.81), std::invalid_argument);
  EXPECT_THROW(disturbance_bound(arm, kMb, I, qt, 1.2, -1.0), std::invalid_argument);
  EXPECT_THROW(disturbance_bound(arm, kMb, I, qt, 1.2, nan), std::invalid_argument);
  ArmModel flat = arm;
  flat.links[1].q_max = flat.links[1].q_min;
  EXPECT_THROW(disturbance_bound(flat, kMb, I, qt, 1.2, 9.81), std::invalid_argument);
  ArmModel neg = arm;
  neg.links[2].qdd_max = -1.0;
  EXPECT_THROW(disturbance_bound(neg, kMb, I, qt, 1.2, 9.81), std::invalid_argument);
  DisturbanceBoundOptions opt;
  opt.global_evaluations = 0;
  EXPECT_THROW(disturbance_bound(arm, kMb, I, qt, 1.2, 9.81, opt), std::invalid_argument);
  opt = {};
  opt.include_joint_speed = true;
  ArmModel still = arm;
  still.links[0].qd_max = 0.0;
  EXPECT_THROW(disturbance_bound(still, kMb, I, qt, 1.2, 9.81, opt), std::invalid_argument);
  EXPECT_THROW(arm_disturbance_static(arm, kMb, I, Eigen::VectorXd::Zero(2), z, z, qt, 9.81),
               std::invalid_argument);
  EXPECT_THROW(arm_disturbance_static(arm, kMb, I, Eigen::Vector3d(0, nan, 0), z, z, qt, 9.81),
               std::invalid_argument);
  EXPECT_THROW(disturbance_bound(ArmModel{}, kMb, I, Eigen::VectorXd(0), 1.2, 9.81), std::invalid_argument);
}

}  // namespace
}  // namespace amcgen
