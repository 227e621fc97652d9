#include "amcgen/control/planner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "amcgen/model/arm_kinematics.h"
#include "amcgen/model/spec.h"
#include "amcgen/sim/scenario.h"
#include "default_spec.h"

namespace amcgen {
namespace {

using test::spec;  // design/specs/ducted_fan_am.yaml

Eigen::VectorXd vec(const std::array<double, kMaxArmDof>& a, int n) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = a[static_cast<std::size_t>(i)];
  return v;
}

Eigen::Vector3d fk(const std::array<double, kMaxArmDof>& q) {
  return arm_kinematics(spec().arm, vec(q, spec().arm.dof())).p_e;
}

Eigen::Matrix3d Rz(double psi) { return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// The IK stops at |e| <= 1e-6 m; the round trip can be no better than that, plus rounding of
// vectors of size ~2 m (1e-15), so 1e-6 is the bound to hold.
constexpr double kIkTol = 1e-6;

TEST(PlannerRoundTrip, SplitThenForwardKinematicsReturnsTheEarthFrameTarget) {
  std::mt19937 rng(7);
  const ArmModel& arm = spec().arm;
  const std::array<double, kMaxArmDof> q0 = load_scenario("approach-contact").q0;  // the hanging arm
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::array<double, kMaxArmDof> q{};
    for (int i = 0; i < arm.dof(); ++i) {
      const ArmLink& L = arm.links[static_cast<std::size_t>(i)];
      // Inside the ranges by 10 %: a target on the range boundary is reachable only up to clamping.
      const double lo = L.q_min + 0.1 * (L.q_max - L.q_min), hi = L.q_max - 0.1 * (L.q_max - L.q_min);
      q[static_cast<std::size_t>(i)] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    const Eigen::Vector3d p_e_b = fk(q);
    const Eigen::Vector3d target_n(std::uniform_real_distribution<double>(-3, 3)(rng),
                                   std::uniform_real_distribution<double>(-3, 3)(rng), -1.0);
    const double psi = std::uniform_real_distribution<double>(-M_PI, M_PI)(rng);
    const PlatformArmSplit s = split_end_effector_reference(arm, target_n, psi, p_e_b, q0);
    const Eigen::Vector3d back = s.p_b_d + Rz(psi) * fk(s.q);
    EXPECT_LE((back - target_n).norm(), kIkTol) << "trial " << trial;
    for (int i = 0; i < arm.dof(); ++i) {
      const ArmLink& L = arm.links[static_cast<std::size_t>(i)];
      EXPECT_GE(s.q[static_cast<std::size_t>(i)], L.q_min);
      EXPECT_LE(s.q[static_cast<std::size_t>(i)], L.q_max);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 200);
}

TEST(PlannerRoundTrip, UnreachableWorkingPoseIsRefusedNotClipped) {
  try {
    split_end_effector_reference(spec().arm, Eigen::Vector3d(0, 2, -1), 0.0, Eigen::Vector3d(0, 1.0, 0.2),
                                 load_scenario("approach-contact").q0);
    FAIL() << "expected std::domain_error";
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("out of reach"), std::string::npos) << e.what();
  }
}

MotionPlanner make_planner(const Scenario& sc) { return MotionPlanner(spec().arm, planner_config(sc, spec().arm)); }

// What the arm controllers get from a period's reference: the body-frame reference at the measured pose.
ArmReference body(const PeriodReference& p, const Sensors& s) { return arm_reference(p, s); }

Sensors at(double t, const Eigen::Vector3d& p, const Eigen::Vector3d& Phi = Eigen::Vector3d::Zero()) {
  Sensors s;
  s.t = t;
  s.p_n = p;
  s.Phi = Phi;
  return s;
}

TEST(MotionPlanner, ApproachThenExtendHoldsTheEarthFrameTarget) {
  const Scenario sc = load_scenario("approach-contact");
  MotionPlanner planner = make_planner(sc);
  const Eigen::Vector3d home = fk(sc.q0);
  // The working pose is `distance` beyond the hanging pose along y_b, at arm_height_b (planner.h).
  EXPECT_NEAR(planner.working_pose_b().y(), home.y() + sc.approach->distance, 1e-15);
  EXPECT_NEAR(planner.working_pose_b().z(), sc.approach->arm_height_b, 1e-15);
  const double flight = std::max(2.0, 1.5 * (planner.approach_platform() - sc.p0).norm() / MotionPlanner::kApproachSpeed);

  // The flight starts at rest where the platform is and ends at rest at the stop, with the arm hanging.
  Sensors s = at(0.0, sc.p0);
  PeriodReference p = planner.plan(s);
  EXPECT_EQ(planner.phase(), PlannerPhase::approach);
  EXPECT_STREQ(phase_name(planner.phase()), "approach");
  EXPECT_EQ(p.frame, ArmTargetFrame::body);
  EXPECT_LE((p.vehicle.p_d - sc.p0).norm(), 1e-15);
  EXPECT_LE(p.vehicle.v_d.norm(), 1e-15);
  EXPECT_LE((body(p, s).p_e_d - home).norm(), 1e-12);
  p = planner.plan(at(0.5 * flight, sc.p0));
  // The cubic's peak speed, 1.5 distance / duration.
  EXPECT_NEAR(p.vehicle.v_d.norm(), 1.5 * (planner.approach_platform() - sc.p0).norm() / flight, 1e-12);
  // Already at the stop before the flight ends: no extension yet (the reference is still moving).
  p = planner.plan(at(0.5 * flight, planner.approach_platform()));
  EXPECT_EQ(planner.phase(), PlannerPhase::approach);
  EXPECT_LT(planner.approach_done_s(), 0.0);

  // Arrived: the arm extends; at the end of the 2 s ramp the reference reaches the target.
  const double t1 = flight + 1.0;
  p = planner.plan(at(t1, planner.approach_platform()));
  EXPECT_EQ(planner.phase(), PlannerPhase::extend);
  EXPECT_DOUBLE_EQ(planner.approach_done_s(), t1);
  EXPECT_TRUE(p.vehicle.p_d.isApprox(planner.approach_platform()));
  s = at(t1 + 3.0, planner.approach_platform());
  p = planner.plan(s);
  EXPECT_EQ(p.frame, ArmTargetFrame::earth);
  EXPECT_LE((p.p_e_d - sc.approach->target_n).norm(), 1e-12);  // the earth-frame target itself
  EXPECT_LE((planner.approach_platform() + body(p, s).p_e_d - sc.approach->target_n).norm(), 1e-12);
  // Round trip through the planner's joint references (the run-time check's tolerance).
  EXPECT_LE((fk(p.q_d) - body(p, s).p_e_d).norm(), MotionPlanner::kRunTimeReachTolerance);

  // The platform drifts 3 cm and rolls 2 deg: the body-frame reference moves so that the earth-frame
  // target stays put (Sec. 4.3: the arm compensates the floating platform).
  const Eigen::Vector3d drift(0.01, -0.03, 0.02), Phi(2.0 * M_PI / 180, 0, 0);
  s = at(t1 + 3.1, planner.approach_platform() + drift, Phi);
  p = planner.plan(s);
  EXPECT_FALSE(p.held);
  const ArmReference a = body(p, s);
  const Eigen::Vector3d back = planner.approach_platform() + drift + R_nb(Phi) * a.p_e_d;
  EXPECT_LE((back - sc.approach->target_n).norm(), 1e-12);
  EXPECT_LE((fk(p.q_d) - a.p_e_d).norm(), MotionPlanner::kRunTimeReachTolerance);
  EXPECT_EQ(planner.refusals(), 0);

  // A drift the arm cannot absorb (1 m): refused, the last reachable body-frame reference held, and counted.
  const Sensors far = at(t1 + 3.2, planner.approach_platform() + Eigen::Vector3d(0, -1.0, 0));
  const PeriodReference held = planner.plan(far);
  EXPECT_TRUE(held.held);
  EXPECT_EQ(held.frame, ArmTargetFrame::body);
  EXPECT_EQ(planner.refusals(), 1);
  EXPECT_TRUE(body(held, far).p_e_d.isApprox(a.p_e_d));
  EXPECT_EQ(held.q_d, p.q_d);
}

TEST(MotionPlanner, NonFiniteMeasurementReturnsTheLastReferenceAndChangesNoState) {
  const Scenario sc = load_scenario("contact");
  MotionPlanner planner = make_planner(sc);
  const PeriodReference before = planner.plan(at(2.0, sc.p0));
  Sensors bad = at(2.1, sc.p0);
  bad.Phi(1) = NAN;
  const PeriodReference got = planner.plan(bad);
  EXPECT_EQ(got.p_e_d, before.p_e_d);
  EXPECT_EQ(got.q_d, before.q_d);
  EXPECT_EQ(planner.refusals(), 0);
  // The next good period is what it would have been without the bad one.
  MotionPlanner clean = make_planner(sc);
  clean.plan(at(2.0, sc.p0));
  EXPECT_EQ(planner.plan(at(2.2, sc.p0)).q_d, clean.plan(at(2.2, sc.p0)).q_d);
}

TEST(MotionPlanner, CompensatedReferenceRateIsTheDerivativeOfTheReference) {
  // The platform translates at v_n and rolls at rate w (theta = psi = 0, so omega_b = [w, 0, 0]):
  // ^b p'_{e,d} must be the time derivative of ^b p_{e,d} = R^T (p_{e,d} - p_b) along that motion.
  const Scenario sc = load_scenario("contact");
  const MotionPlanner base = make_planner(sc);
  const Eigen::Vector3d v_n(0.05, 0.12, -0.03);
  const double w = 0.3, t = 2.0, h = 1e-5;
  auto sense = [&](double tt) {
    Sensors s = at(tt, sc.p0 + v_n * (tt - t), Eigen::Vector3d(0.02 + w * (tt - t), 0, 0));
    s.v_b = R_nb(s.Phi).transpose() * v_n;
    s.w_b = Eigen::Vector3d(w, 0, 0);
    return s;
  };
  MotionPlanner a = base, b = base, c = base;
  const ArmReference now = body(a.plan(sense(t)), sense(t));
  const Eigen::Vector3d fd =
      (body(b.plan(sense(t + h)), sense(t + h)).p_e_d - body(c.plan(sense(t - h)), sense(t - h)).p_e_d) / (2 * h);
  // Central difference: truncation h^2 |p'''| / 6 ~ 1e-11, rounding eps |p| / h ~ 1e-11.
  EXPECT_LE((now.pd_e_d - fd).norm(), 1e-8) << now.pd_e_d.transpose() << " vs " << fd.transpose();
  // The platform's motion is really in it: without it the rate would be the ramp's alone.
  Eigen::Vector3d p, pd, pdd;
  end_effector_reference(*sc.end_effector, t, p, pd, pdd);
  EXPECT_GT((now.pd_e_d - pd).norm(), 0.05);
}

TEST(MotionPlanner, JointMotionGivesTheTaskSpaceReferenceOfEqs6To8) {
  const Scenario sc = load_scenario("hover-swing");
  MotionPlanner planner = make_planner(sc);
  const double t = 2.3, h = 1e-5;
  const PeriodReference p = planner.plan(at(t, sc.p0));
  EXPECT_EQ(p.frame, ArmTargetFrame::body);
  EXPECT_LE((fk(p.q_d) - p.p_e_d).norm(), 1e-15);
  // Velocity and acceleration against central differences of the position reference: first
  // difference h = 1e-5, truncation h^2 |p'''| / 6 ~ 1e-10, rounding eps |p| / h ~ 1e-11; second
  // difference h = 1e-3, truncation h^2 |p''''| / 12 ~ 1e-6 (eq. (42)'s ~1 Hz motion), rounding eps |p| / h^2 ~ 1e-10.
  auto pos = [&](double tt) {
    MotionPlanner fresh = make_planner(sc);
    return fresh.plan(at(tt, sc.p0)).p_e_d;
  };
  EXPECT_LE((p.pd_e_d - (pos(t + h) - pos(t - h)) / (2 * h)).norm(), 1e-8);
  const double h2 = 1e-3;
  EXPECT_LE((p.pdd_e_d - (pos(t + h2) - 2 * pos(t) + pos(t - h2)) / (h2 * h2)).norm(), 1e-4);
}

TEST(MotionPlanner, UnreachableScenarioIsRefusedWithItsFileAndKey) {
  Scenario sc = load_scenario("approach-contact");
  sc.approach->arm_height_b = 0.8;  // below the arm's reach (0.39 m)
  try {
    MotionPlanner planner = make_planner(sc);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("approach-contact.yaml"), std::string::npos) << w;
    EXPECT_NE(w.find("approach"), std::string::npos) << w;
    EXPECT_NE(w.find("out of reach"), std::string::npos) << w;
  }
}

}  // namespace
}  // namespace amcgen
