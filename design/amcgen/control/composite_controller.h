#pragma once
// The composite controller of Fig. 3 (paper Section 3.1): the motion planner, the platform
// controller (basic or adaptive, Sec. 3.2) and the arm controller (impedance, Sec. 3.3, or the
// ordinary joint PID), run once per control period. This is the double-precision reference
// implementation that generated flight code is checked against, and the controller the simulator
// flies; it owns no plant knowledge beyond the spec.
#include <array>

#include "amcgen/control/controllers.h"
#include "amcgen/control/planner.h"
#include "amcgen/model/arm_model.h"

namespace amcgen {

/// One control period's commands: u_b (normalised input deviation from trim, eq. (4)) clipped to
/// the actuators' range [-1, 1], and joint torques clipped to the servos' tau_max; the plan they
/// were computed from, for logs.
struct ControlOutput {
  Eigen::Vector4d u_b = Eigen::Vector4d::Zero();
  std::array<double, kMaxArmDof> tau{};
  Plan plan;
};

/// planner -> (vehicle, arm) -> saturation, in that order, each period:
///   plan = planner.plan(s);  u_b = sat(vehicle.update(s, plan.vehicle));  tau = sat(arm.update(s, plan.arm)).
/// The controllers are referenced, not owned (the caller builds them, e.g. with controller_factory.h).
/// The saturation is the flight code's own: commands beyond the actuators' range are never sent.
class CompositeController {
 public:
  CompositeController(const ArmModel& arm, MotionPlanner planner, VehicleController& vehicle, ArmController& arm_ctrl);
  ControlOutput step(const Sensors& s);

  const MotionPlanner& planner() const { return planner_; }
  const VehicleController& vehicle() const { return vehicle_; }

 private:
  std::array<double, kMaxArmDof> tau_max_{};
  int dof_ = 0;
  MotionPlanner planner_;
  VehicleController& vehicle_;
  ArmController& arm_;
};

}  // namespace amcgen
