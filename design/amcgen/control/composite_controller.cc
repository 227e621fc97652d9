#include "amcgen/control/composite_controller.h"

#include <algorithm>
#include <utility>

namespace amcgen {

CompositeController::CompositeController(const ArmModel& arm, MotionPlanner planner, VehicleController& vehicle,
                                         ArmController& arm_ctrl)
    : dof_(arm.dof()), planner_(std::move(planner)), vehicle_(vehicle), arm_(arm_ctrl) {
  for (int i = 0; i < dof_; ++i) tau_max_[static_cast<std::size_t>(i)] = arm.links[static_cast<std::size_t>(i)].tau_max;
}

ControlOutput CompositeController::step(const Sensors& s) {
  ControlOutput out;
  out.plan = planner_.plan(s);
  out.u_b = vehicle_.update(s, out.plan.vehicle).cwiseMax(-1.0).cwiseMin(1.0);
  const std::array<double, kMaxArmDof> tau = arm_.update(s, out.plan.arm);
  for (int i = 0; i < dof_; ++i) {
    const auto j = static_cast<std::size_t>(i);
    out.tau[j] = std::clamp(tau[j], -tau_max_[j], tau_max_[j]);
  }
  return out;
}

}  // namespace amcgen
