#include "amcgen/control/mission.h"

#include <algorithm>
#include <cmath>

namespace amcgen {

VehicleReference platform_reference(const PlannerConfig& c, double t) {
  VehicleReference r;
  const PlatformStep* cur = &c.platform.front();
  for (const auto& s : c.platform)
    if (s.t <= t) cur = &s;
  r.p_d = cur->p;
  r.psi_d = cur->psi;
  return r;
}

ArmReference joint_reference(const PlannerConfig& c, int dof, double t) {
  ArmReference r;
  r.q_d = c.q0;
  switch (c.joints) {
    case JointMotion::hold: break;
    case JointMotion::eq42: {
      // Eq. (42): the joints swing about q0 = [0, 90, 0] deg at different frequencies.
      const double a[3] = {M_PI / 6, M_PI / 4, M_PI / 3}, w[3] = {M_PI / 10, M_PI / 6, M_PI / 4};
      const double ph[3] = {0.0, 0.0, M_PI / 2}, off[3] = {0.0, M_PI / 2, -M_PI / 3};
      for (std::size_t i = 0; i < 3 && i < static_cast<std::size_t>(dof); ++i) {
        r.q_d[i] = a[i] * std::sin(w[i] * t + ph[i]) + off[i];
        r.qd_d[i] = a[i] * w[i] * std::cos(w[i] * t + ph[i]);
        r.qdd_d[i] = -a[i] * w[i] * w[i] * std::sin(w[i] * t + ph[i]);
      }
      break;
    }
    case JointMotion::random: {
      for (std::size_t k = 0; k < static_cast<std::size_t>(dof); ++k) {
        const JointSinusoids& j = c.random[k];
        double q = 0.0, qd = 0.0, qdd = 0.0;
        for (std::size_t m = 0; m < 3; ++m) {
          const double w = j.omega[m], a = j.c[m];
          q += a * std::sin(w * t + j.phase[m]);
          qd += a * w * std::cos(w * t + j.phase[m]);
          qdd -= a * w * w * std::sin(w * t + j.phase[m]);
        }
        r.q_d[k] = j.centre + q;
        r.qd_d[k] = qd;
        r.qdd_d[k] = qdd;
      }
      break;
    }
  }
  return r;
}

void end_effector_reference(const EndEffectorRamp& ramp, double t, Eigen::Vector3d& p, Eigen::Vector3d& pd,
                            Eigen::Vector3d& pdd) {
  // s(tau) = 3 tau^2 - 2 tau^3 on [0, 1]: starts and ends at rest.
  const double tau = std::clamp((t - ramp.t_start) / ramp.t_ramp, 0.0, 1.0);
  const double s = tau * tau * (3.0 - 2.0 * tau);
  const bool moving = tau > 0.0 && tau < 1.0;
  const double sd = moving ? 6.0 * tau * (1.0 - tau) / ramp.t_ramp : 0.0;
  const double sdd = moving ? (6.0 - 12.0 * tau) / (ramp.t_ramp * ramp.t_ramp) : 0.0;
  const Eigen::Vector3d d = ramp.target_b - ramp.start_b;
  p = ramp.start_b + s * d;
  pd = sd * d;
  pdd = sdd * d;
}

}  // namespace amcgen
