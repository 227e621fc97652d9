#include "amcgen/control/composite_controller.h"

#include <gtest/gtest.h>

#include "amcgen/model/spec.h"

namespace amcgen {
namespace {

const Spec& spec() {
  static const Spec s = load_spec(std::string(AMCGEN_SOURCE_DIR) + "/design/specs/ducted_fan_am.yaml");
  return s;
}

// Records what it was given and answers with a fixed command, so the test sees the wiring.
class EchoVehicle : public VehicleController {
 public:
  explicit EchoVehicle(Eigen::Vector4d u) : u_(std::move(u)) {}
  Eigen::Vector4d update(const Sensors& s, const VehicleReference& r) override {
    seen_t = s.t;
    seen_ref = r;
    return u_;
  }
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
  ArmReference seen_ref;

 private:
  std::array<double, kMaxArmDof> tau_;
};

TEST(CompositeController, PlansThenRunsBothControllersThenSaturates) {
  const Scenario sc = load_scenario("approach-contact");
  EchoVehicle veh(Eigen::Vector4d(0.5, -2.0, 3.0, -0.25));
  const double tau_max0 = spec().arm.links[0].tau_max;
  EchoArm arm({0.1, -10.0 * spec().arm.links[1].tau_max, 10.0 * spec().arm.links[2].tau_max});
  CompositeController c(spec().arm, MotionPlanner(spec().arm, sc), veh, arm);
  MotionPlanner reference(spec().arm, sc);  // the same planner, run by hand

  Sensors s;
  s.t = 0.5;
  s.p_n = sc.p0;
  const ControlOutput out = c.step(s);
  const Plan by_hand = reference.plan(s);

  // The controllers saw this period's sensors and the planner's references.
  EXPECT_EQ(veh.seen_t, 0.5);
  EXPECT_EQ(veh.seen_ref.p_d, by_hand.vehicle.p_d);
  EXPECT_EQ(arm.seen_ref.p_e_d, by_hand.arm.p_e_d);
  EXPECT_STREQ(out.plan.phase, "approach");
  // u_b clipped to [-1, 1] per channel; torques to each servo's limit, the rest untouched.
  EXPECT_EQ(out.u_b, Eigen::Vector4d(0.5, -1.0, 1.0, -0.25));
  EXPECT_EQ(out.tau[0], std::min(0.1, tau_max0));
  EXPECT_EQ(out.tau[1], -spec().arm.links[1].tau_max);
  EXPECT_EQ(out.tau[2], spec().arm.links[2].tau_max);
}

}  // namespace
}  // namespace amcgen
