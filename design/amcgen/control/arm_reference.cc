#include "amcgen/control/arm_reference.h"

#include "amcgen/control/kinematics.h"

namespace amcgen {

void body_frame_reference(const Eigen::Vector3d& p_e_d_n, const Eigen::Vector3d& pd_e_d_n, const Sensors& s,
                          Eigen::Vector3d& p_e_d_b, Eigen::Vector3d& pd_e_d_b) {
  const Eigen::Matrix3d Rt = rotation_nb(s.Phi).transpose();
  p_e_d_b = Rt * (p_e_d_n - s.p_n);
  pd_e_d_b = Rt * pd_e_d_n - s.v_b - s.w_b.cross(p_e_d_b);
}

ArmReference arm_reference(const PeriodReference& r, const Sensors& s) {
  ArmReference a;
  a.q_d = r.q_d;
  a.qd_d = r.qd_d;
  a.qdd_d = r.qdd_d;
  a.pdd_e_d = r.pdd_e_d;
  if (r.frame == ArmTargetFrame::earth) {
    body_frame_reference(r.p_e_d, r.pd_e_d, s, a.p_e_d, a.pd_e_d);
  } else {
    a.p_e_d = r.p_e_d;
    a.pd_e_d = r.pd_e_d;
  }
  return a;
}

}  // namespace amcgen
