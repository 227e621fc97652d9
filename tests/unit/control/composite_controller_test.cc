#include "amcgen/control/composite_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>

#include "amcgen/control/adaptive_controller.h"
#include "amcgen/control/joint_pid.h"
#include "amcgen/control/planner.h"
#include "amcgen/model/arm_kinematics.h"
#include "amcgen/model/spec.h"
#include "amcgen/sim/controller_factory.h"
#include "amcgen/sim/scenario.h"
#include "default_spec.h"

namespace amcgen {
namespace {

using test::spec;  // design/specs/ducted_fan_am.yaml

// Records what it was given and answers with a fixed command, so the test sees the wiring.
class EchoVehicle : public VehicleController {
 public:
  explicit EchoVehicle(Eigen::Vector4d u) : u_(std::move(u)) {}
  Eigen::Vector4d update(const Sensors& s, const VehicleReference& r) override {
    seen_t = s.t;
    seen_ref = r;
    return u_;
  }
  void revert() override {}
  double seen_t = -1.0;
  VehicleReference seen_ref;

 private:
  Eigen::Vector4d u_;
};

class EchoArm : public ArmController {
 public:
  explicit EchoArm(std::array<double, kMaxArmDof> tau) : tau_(tau) {}
  std::array<double, kMaxArmDof> update(const Sensors& /*s*/, const ArmReference& r) override {
    seen_ref = r;
    return tau_;
  }
  void revert() override {}
  ArmReference seen_ref;

 private:
  std::array<double, kMaxArmDof> tau_;
};

TEST(CompositeController, RunsBothControllersOnThePeriodReferenceThenSaturates) {
  const Scenario sc = load_scenario("contact");
  EchoVehicle veh(Eigen::Vector4d(0.5, -2.0, 3.0, -0.25));
  const double tau_max0 = spec().arm.links[0].tau_max;
  EchoArm arm({0.1, -10.0 * spec().arm.links[1].tau_max, 10.0 * spec().arm.links[2].tau_max});
  CompositeController c(spec().arm, veh, arm);
  MotionPlanner planner(spec().arm, planner_config(sc, spec().arm));

  Sensors s;
  s.t = 2.0;  // inside the ramp: an earth-frame target
  s.p_n = sc.p0 + Eigen::Vector3d(0.01, -0.02, 0.03);
  s.Phi = Eigen::Vector3d(0.02, -0.01, 0.05);
  s.v_b = Eigen::Vector3d(0.1, 0.0, -0.1);
  s.w_b = Eigen::Vector3d(0.0, 0.2, 0.0);
  const PeriodReference ref = planner.plan(s);
  ASSERT_EQ(ref.frame, ArmTargetFrame::earth);
  const ControlOutput out = c.step(s, ref);

  // The controllers saw this period's sensors, the vehicle reference, and the arm reference turned
  // into the body frame by the per-period function.
  EXPECT_EQ(veh.seen_t, 2.0);
  EXPECT_EQ(veh.seen_ref.p_d, ref.vehicle.p_d);
  Eigen::Vector3d p_b, pd_b;
  body_frame_reference(ref.p_e_d, ref.pd_e_d, s, p_b, pd_b);
  EXPECT_EQ(arm.seen_ref.p_e_d, p_b);
  EXPECT_EQ(arm.seen_ref.pd_e_d, pd_b);
  EXPECT_EQ(arm.seen_ref.pdd_e_d, ref.pdd_e_d);
  EXPECT_EQ(arm.seen_ref.q_d, ref.q_d);
  // u_b clipped to [-1, 1] per channel; torques to each servo's limit, the rest untouched.
  EXPECT_EQ(out.u_b, Eigen::Vector4d(0.5, -1.0, 1.0, -0.25));
  EXPECT_EQ(out.tau[0], std::min(0.1, tau_max0));
  EXPECT_EQ(out.tau[1], -spec().arm.links[1].tau_max);
  EXPECT_EQ(out.tau[2], spec().arm.links[2].tau_max);
  EXPECT_EQ(out.status, kStatusUbSaturated | kStatusTauSaturated);
}

TEST(CompositeController, PerPeriodFunctionIsTheEarthTargetSeenFromTheMeasuredPose) {
  // ^b p = R^T (p^n - p_b) inverts p^n = p_b + R ^b p, and the rate is the derivative along the motion.
  Sensors s;
  s.p_n = Eigen::Vector3d(0.3, -1.2, -1.0);
  s.Phi = Eigen::Vector3d(0.1, -0.05, 0.7);
  s.v_b = Eigen::Vector3d(0.2, -0.1, 0.05);
  s.w_b = Eigen::Vector3d(0.3, 0.1, -0.2);
  const Eigen::Vector3d target(0.5, -0.9, -0.8), rate(0.01, 0.02, -0.03);
  Eigen::Vector3d p_b, pd_b;
  body_frame_reference(target, rate, s, p_b, pd_b);
  const Eigen::Matrix3d R = R_nb(s.Phi);
  EXPECT_LE((s.p_n + R * p_b - target).norm(), 16 * std::numeric_limits<double>::epsilon() * target.norm());
  EXPECT_LE((pd_b - (R.transpose() * rate - s.v_b - s.w_b.cross(p_b))).norm(), 1e-15);
}

// A wrapper that can make the arm's output non-finite while the real controller underneath runs.
class PoisonArm : public ArmController {
 public:
  explicit PoisonArm(std::unique_ptr<ArmController> inner) : inner_(std::move(inner)) {}
  std::array<double, kMaxArmDof> update(const Sensors& s, const ArmReference& r) override {
    std::array<double, kMaxArmDof> tau = inner_->update(s, r);
    if (poison) tau[1] = std::numeric_limits<double>::quiet_NaN();
    return tau;
  }
  void revert() override { inner_->revert(); }
  std::uint32_t status() const override { return inner_->status(); }
  bool poison = false;

 private:
  std::unique_ptr<ArmController> inner_;
};

// Two identical stacks (the adaptive platform loop and the joint PID, both stateful) fly the same
// periods; one of them also gets a bad period. A bad period that changes no state leaves every later
// output bit-identical to the stack that never saw it.
struct Stack {
  std::unique_ptr<VehicleController> vehicle;
  PoisonArm arm;
  CompositeController c;
  explicit Stack(std::unique_ptr<VehicleController> v)
      : vehicle(std::move(v)),
        arm(std::make_unique<JointPid>(default_joint_pid_gains(3), 3, 1.0 / 400)),
        c(spec().arm, *vehicle, arm) {}
};

const AdaptiveVehicleController& adaptive() {
  static const std::unique_ptr<VehicleController> v = [] {
    SimulationOptions o;
    return make_vehicle_controller("adaptive", spec(), o);
  }();
  return dynamic_cast<const AdaptiveVehicleController&>(*v);
}

Sensors sensors(int k) {
  Sensors s;
  s.t = k / 400.0;
  s.p_n = Eigen::Vector3d(0.01 * std::sin(0.1 * k), 0.02 * std::cos(0.07 * k), -1.0);
  s.Phi = Eigen::Vector3d(0.03 * std::sin(0.05 * k), -0.02, 0.01 * k / 100.0);
  s.v_b = Eigen::Vector3d(0.1 * std::cos(0.1 * k), 0.05, -0.02);
  s.w_b = Eigen::Vector3d(0.01, -0.02 * std::sin(0.2 * k), 0.0);
  s.q = {0.1 * std::sin(0.03 * k), 1.5, -0.2};
  s.qd = {0.01, -0.02, 0.03};
  return s;
}

PeriodReference reference() {
  PeriodReference r;
  r.vehicle.p_d = Eigen::Vector3d(0.2, 0.1, -1.1);
  r.vehicle.psi_d = 0.1;
  r.q_d = {0.2, 1.4, -0.1};
  r.p_e_d = Eigen::Vector3d(0.0, 0.26, 0.2);
  return r;
}

void expect_bad_step_changes_nothing(void (*spoil)(Sensors&, PeriodReference&, PoisonArm&), std::uint32_t bit) {
  Stack a(std::make_unique<AdaptiveVehicleController>(adaptive())), b(std::make_unique<AdaptiveVehicleController>(adaptive()));
  for (int k = 0; k < 40; ++k) {
    a.c.step(sensors(k), reference());
    b.c.step(sensors(k), reference());
  }
  Sensors s = sensors(40);
  PeriodReference r = reference();
  spoil(s, r, a.arm);
  const ControlOutput bad = a.c.step(s, r);
  a.arm.poison = false;
  EXPECT_EQ(bad.status, bit);
  EXPECT_EQ(bad.u_b, Eigen::Vector4d::Zero());
  for (double t : bad.tau) EXPECT_EQ(t, 0.0);
  for (int k = 40; k < 80; ++k) {
    const ControlOutput oa = a.c.step(sensors(k), reference()), ob = b.c.step(sensors(k), reference());
    ASSERT_EQ(oa.u_b, ob.u_b) << "period " << k;
    ASSERT_EQ(oa.tau, ob.tau) << "period " << k;
    ASSERT_EQ(oa.status, ob.status) << "period " << k;
  }
  const auto& va = dynamic_cast<const AdaptiveVehicleController&>(*a.vehicle);
  const auto& vb = dynamic_cast<const AdaptiveVehicleController&>(*b.vehicle);
  EXPECT_EQ(va.mu_hat(), vb.mu_hat());
  EXPECT_EQ(va.eta_hat(), vb.eta_hat());
}

TEST(CompositeController, NonFiniteMeasurementHoldsEveryStateAndCommandsTrim) {
  expect_bad_step_changes_nothing([](Sensors& s, PeriodReference&, PoisonArm&) { s.Phi(1) = NAN; }, kStatusNonFiniteInput);
  expect_bad_step_changes_nothing([](Sensors& s, PeriodReference&, PoisonArm&) { s.p_n(2) = INFINITY; },
                                  kStatusNonFiniteInput);
  expect_bad_step_changes_nothing([](Sensors& s, PeriodReference&, PoisonArm&) { s.qd[2] = -INFINITY; },
                                  kStatusNonFiniteInput);
}

TEST(CompositeController, NonFiniteReferenceHoldsEveryStateAndCommandsTrim) {
  expect_bad_step_changes_nothing([](Sensors&, PeriodReference& r, PoisonArm&) { r.vehicle.psi_d = NAN; },
                                  kStatusNonFiniteInput);
  expect_bad_step_changes_nothing([](Sensors&, PeriodReference& r, PoisonArm&) { r.p_e_d(0) = NAN; },
                                  kStatusNonFiniteInput);
  expect_bad_step_changes_nothing([](Sensors&, PeriodReference& r, PoisonArm&) { r.q_d[0] = INFINITY; },
                                  kStatusNonFiniteInput);
}

TEST(CompositeController, NonFiniteOutputRevertsEveryStateAndCommandsTrim) {
  // Finite inputs, a non-finite torque: the adaptive loop and the PID have already stepped and must revert.
  expect_bad_step_changes_nothing([](Sensors&, PeriodReference&, PoisonArm& arm) { arm.poison = true; },
                                  kStatusNonFiniteOutput);
}

TEST(CompositeController, StatusReportsAHeldReference) {
  EchoVehicle veh(Eigen::Vector4d::Zero());
  EchoArm arm({});
  CompositeController c(spec().arm, veh, arm);
  PeriodReference r = reference();
  EXPECT_EQ(c.step(sensors(0), r).status, 0u);
  r.held = true;
  EXPECT_EQ(c.step(sensors(0), r).status, kStatusArmRefHeld);
}

}  // namespace
}  // namespace amcgen
