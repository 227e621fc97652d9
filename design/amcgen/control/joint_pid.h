#pragma once
// The "ordinary" arm controller of Section 3.4.2: an independent PID per joint, as a position-mode
// servo would run it (no model, no gravity compensation): tau = K_p e + K_i int e + K_d e_dot.
#include <array>

#include "amcgen/control/controllers.h"

namespace amcgen {

struct JointPidGains {
  std::array<double, kMaxArmDof> K_p{}, K_i{}, K_d{};
};

/// Gains for the paper's arm with servo armature J_a ~ 0.003 kg m^2: K_p = 30 N m/rad gives ~100 rad/s
/// on the hanging arm (J ~ J_a) and ~30 rad/s extended (J ~ 0.033 kg m^2); K_d = 0.6 N m s/rad damps
/// those at zeta ~ 1 and ~ 0.3 and keeps K_d Ts / J_a = 0.5 < 2, inside the sampled PD's stability
/// limit at 400 Hz; K_i = 20 N m/(rad s) removes the gravity sag within a second. These stand for
/// the stiff position mode of the XH430 servos.
JointPidGains default_joint_pid_gains(int dof);

/// The integrals are the state: revert() restores them to before the last update().
class JointPid : public ArmController {
 public:
  /// Throws std::invalid_argument unless 0 <= dof <= kMaxArmDof, dt > 0 and the gains are finite.
  JointPid(JointPidGains gains, int dof, double dt);
  std::array<double, kMaxArmDof> update(const Sensors& s, const ArmReference& r) override;
  void revert() override { integral_ = previous_; }
  const std::array<double, kMaxArmDof>& integral() const { return integral_; }
  /// The integrals of the joint errors (dof entries).
  ControllerState state() const override;
  void set_state(const ControllerState& x) override;

 private:
  JointPidGains g_;
  int dof_;
  double dt_;
  std::array<double, kMaxArmDof> integral_{}, previous_{};
};

}  // namespace amcgen
