#pragma once
// The composite controller of Fig. 3 (paper Section 3.1): the per-period arm reference, the platform
// controller (basic or adaptive, Sec. 3.2) and the arm controller (impedance, Sec. 3.3, or the
// ordinary joint PID), run once per control period on the motion planner's reference (planner.h,
// which runs beside it in the flight runtime). This is the double-precision reference
// implementation that generated flight code is checked against, and the controller the simulator
// flies; it owns no plant knowledge beyond the spec.
//
// Flight-code contract of step() (the generated code copies it):
//   inputs   Sensors (p_n, Phi, v_b, w_b, and q, qd of the arm's dof joints) and the planner's
//            PeriodReference (arm_reference.h); Sensors::t is not used.
//   outputs  ControlOutput: u_b (4), tau (dof; the rest 0), status (StatusBit flags, controllers.h).
//   order    arm reference (body_frame_reference for an earth-frame target) -> vehicle -> arm -> saturation.
//   no heap, no exceptions, bounded time.
// Status and bad input:
//   kStatusNonFiniteInput   any of the inputs above is not finite (NaN or Inf): the controllers are not
//                           run (every state unchanged), u_b = 0 (trim), tau = 0, status = this bit only.
//   kStatusNonFiniteOutput  the computed u_b or tau is not finite: both controllers revert() to their
//                           state before this step (every state unchanged), u_b = 0, tau = 0,
//                           status = this bit only.
//   otherwise               u_b clipped to [-1, 1] per channel (kStatusUbSaturated when any was beyond),
//                           tau_i clipped to [-tau_max_i, tau_max_i] (kStatusTauSaturated when any was
//                           beyond), plus the controllers' bits: kStatusMuHatOnBoundary (adaptive: the
//                           projection of eqs. (19)-(20) was active), kStatusArmDamped (impedance: J^# damped),
//                           and kStatusArmRefHeld when the reference says the planner held it.
#include <array>
#include <cstdint>

#include "amcgen/control/arm_reference.h"
#include "amcgen/control/controllers.h"
#include "amcgen/model/arm_model.h"

namespace amcgen {

/// One control period's commands (see the contract above).
struct ControlOutput {
  Eigen::Vector4d u_b = Eigen::Vector4d::Zero();  ///< normalised input deviation from trim (eq. (4)), in [-1, 1]
  std::array<double, kMaxArmDof> tau{};           ///< N m, within the servos' tau_max
  std::uint32_t status = 0;                       ///< StatusBit flags
};

/// What flies one control period in the simulator: the reference CompositeController below, or the
/// generated code through its C ABI (gen/codegen/loaded_controller.h). Same contract as step() above.
class PeriodController {
 public:
  virtual ~PeriodController() = default;
  virtual ControlOutput step(const Sensors& s, const PeriodReference& r) = 0;
  /// For logs (the disturbance estimate mu_hat of an adaptive loop); empty by default.
  virtual Diagnostics diagnostics() const { return Diagnostics(); }
};

/// The controllers are referenced, not owned (the caller builds them, e.g. with controller_factory.h).
/// The saturation is the flight code's own: commands beyond the actuators' range are never sent.
class CompositeController : public PeriodController {
 public:
  /// Throws std::invalid_argument if the arm has more than kMaxArmDof joints or a tau_max is not positive and finite.
  CompositeController(const ArmModel& arm, VehicleController& vehicle, ArmController& arm_ctrl);
  ControlOutput step(const Sensors& s, const PeriodReference& r) override;
  Diagnostics diagnostics() const override { return vehicle_.diagnostics(); }

  const VehicleController& vehicle() const { return vehicle_; }
  int dof() const { return dof_; }

 private:
  bool inputs_finite(const Sensors& s, const PeriodReference& r) const;

  std::array<double, kMaxArmDof> tau_max_{};
  int dof_ = 0;
  VehicleController& vehicle_;
  ArmController& arm_;
};

}  // namespace amcgen
