#include "amcgen/control/joint_pid.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace amcgen {

JointPidGains default_joint_pid_gains(int dof) {
  JointPidGains g;
  for (int i = 0; i < dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    g.K_p[k] = 30.0;
    g.K_i[k] = 20.0;
    g.K_d[k] = 0.6;
  }
  return g;
}

JointPid::JointPid(JointPidGains gains, int dof, double dt) : g_(gains), dof_(dof), dt_(dt) {
  if (dof < 0 || dof > kMaxArmDof || !(std::isfinite(dt) && dt > 0.0))
    throw std::invalid_argument("JointPid: needs 0 <= dof <= " + std::to_string(kMaxArmDof) + " and dt > 0, got dof " +
                                std::to_string(dof) + ", dt " + std::to_string(dt));
  for (int i = 0; i < dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!std::isfinite(g_.K_p[k]) || !std::isfinite(g_.K_i[k]) || !std::isfinite(g_.K_d[k]))
      throw std::invalid_argument("JointPid: the gains of joint " + std::to_string(i + 1) + " are not finite");
  }
}

std::array<double, kMaxArmDof> JointPid::update(const Sensors& s, const ArmReference& r) {
  previous_ = integral_;
  std::array<double, kMaxArmDof> tau{};
  for (int i = 0; i < dof_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double e = r.q_d[k] - s.q[k];
    integral_[k] += e * dt_;
    tau[k] = g_.K_p[k] * e + g_.K_i[k] * integral_[k] + g_.K_d[k] * (r.qd_d[k] - s.qd[k]);
  }
  return tau;
}

ControllerState JointPid::state() const {
  ControllerState x(dof_);
  for (int i = 0; i < dof_; ++i) x(i) = integral_[static_cast<std::size_t>(i)];
  return x;
}

void JointPid::set_state(const ControllerState& x) {
  if (x.size() != dof_) return;
  for (int i = 0; i < dof_; ++i) integral_[static_cast<std::size_t>(i)] = x(i);
  previous_ = integral_;
}

}  // namespace amcgen
