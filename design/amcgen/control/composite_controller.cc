#include "amcgen/control/composite_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace amcgen {

CompositeController::CompositeController(const ArmModel& arm, VehicleController& vehicle, ArmController& arm_ctrl)
    : dof_(arm.dof()), vehicle_(vehicle), arm_(arm_ctrl) {
  if (dof_ > kMaxArmDof)
    throw std::invalid_argument("CompositeController: the arm has " + std::to_string(dof_) + " joints, at most " +
                                std::to_string(kMaxArmDof));
  for (int i = 0; i < dof_; ++i) {
    const double t = arm.links[static_cast<std::size_t>(i)].tau_max;
    if (!(std::isfinite(t) && t > 0.0))
      throw std::invalid_argument("CompositeController: joint " + std::to_string(i + 1) + " has tau_max " +
                                  std::to_string(t) + ", not positive and finite");
    tau_max_[static_cast<std::size_t>(i)] = t;
  }
}

bool CompositeController::inputs_finite(const Sensors& s, const PeriodReference& r) const {
  bool ok = s.p_n.allFinite() && s.Phi.allFinite() && s.v_b.allFinite() && s.w_b.allFinite() &&
            r.vehicle.p_d.allFinite() && r.vehicle.v_d.allFinite() && std::isfinite(r.vehicle.psi_d) &&
            r.p_e_d.allFinite() && r.pd_e_d.allFinite() && r.pdd_e_d.allFinite();
  for (int i = 0; i < dof_; ++i) {
    const auto j = static_cast<std::size_t>(i);
    ok = ok && std::isfinite(s.q[j]) && std::isfinite(s.qd[j]) && std::isfinite(r.q_d[j]) && std::isfinite(r.qd_d[j]) &&
         std::isfinite(r.qdd_d[j]);
  }
  return ok;
}

ControlOutput CompositeController::step(const Sensors& s, const PeriodReference& r) {
  ControlOutput out;
  if (!inputs_finite(s, r)) {
    out.status = kStatusNonFiniteInput;
    return out;
  }
  const ArmReference arm_ref = arm_reference(r, s);
  const Eigen::Vector4d u = vehicle_.update(s, r.vehicle);
  const std::array<double, kMaxArmDof> tau = arm_.update(s, arm_ref);
  bool finite = u.allFinite();
  for (int i = 0; i < dof_; ++i) finite = finite && std::isfinite(tau[static_cast<std::size_t>(i)]);
  if (!finite) {
    vehicle_.revert();
    arm_.revert();
    out.status = kStatusNonFiniteOutput;
    return out;
  }
  out.status = vehicle_.status() | arm_.status() | (r.held ? kStatusArmRefHeld : 0u);
  out.u_b = u.cwiseMax(-1.0).cwiseMin(1.0);
  if (out.u_b != u) out.status |= kStatusUbSaturated;
  for (int i = 0; i < dof_; ++i) {
    const auto j = static_cast<std::size_t>(i);
    out.tau[j] = std::clamp(tau[j], -tau_max_[j], tau_max_[j]);
    if (out.tau[j] != tau[j]) out.status |= kStatusTauSaturated;
  }
  return out;
}

}  // namespace amcgen
