#include "amcgen/control/kinematics.h"

#include <cmath>

namespace amcgen {

JointVector joint_vector_of(const std::array<double, kMaxArmDof>& a, int dof) {
  JointVector v(dof);
  for (int i = 0; i < dof; ++i) v(i) = a[static_cast<std::size_t>(i)];
  return v;
}

Eigen::Matrix3d rotation_nb(const Eigen::Vector3d& Phi_b) {
  const double cf = std::cos(Phi_b(0)), sf = std::sin(Phi_b(0));
  const double ct = std::cos(Phi_b(1)), st = std::sin(Phi_b(1));
  const double cp = std::cos(Phi_b(2)), sp = std::sin(Phi_b(2));
  Eigen::Matrix3d R;
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,   //
      -st, ct * sf, ct * cf;
  return R;
}

Eigen::Isometry3d dh_step(const ArmLink& link, double q) {
  const double theta = q + link.theta_offset;
  const double ct = std::cos(theta), st = std::sin(theta);
  const double ca = std::cos(link.alpha), sa = std::sin(link.alpha);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() << ct, -st * ca, st * sa,  //
      st, ct * ca, -ct * sa,            //
      0.0, sa, ca;
  T.translation() << link.a * ct, link.a * st, link.d;
  return T;
}

void arm_frames_fixed(const ArmModel& arm, const JointVector& q, ArmFrames& T) {
  T[0].setIdentity();
  T[0].linear() = Eigen::AngleAxisd(arm.base_rotation_z, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T[0].translation() = arm.base_offset;
  for (Eigen::Index i = 0; i < q.size(); ++i)
    T[static_cast<std::size_t>(i + 1)] =
        T[static_cast<std::size_t>(i)] * dh_step(arm.links[static_cast<std::size_t>(i)], q(i));
}

void arm_point(const ArmModel& arm, const JointVector& q, ArmPoint& out) {
  const auto n = q.size();
  arm_frames_fixed(arm, q, out.T);
  out.p_e = out.T[static_cast<std::size_t>(n)].translation();
  out.J.resize(3, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const Eigen::Isometry3d& Tj = out.T[static_cast<std::size_t>(j)];
    out.J.col(j) = Tj.linear().col(2).cross(out.p_e - Tj.translation());
  }
}

void arm_point(const ArmModel& arm, const JointVector& q, const JointVector& qd, ArmPoint& out) {
  arm_point(arm, q, out);
  const auto n = q.size();
  const ArmFrames& T = out.T;
  // Body-relative angular velocity w_j and origin velocity o_dot_j of Sigma_j, outward (eq. (6)
  // with the base at rest).
  std::array<Eigen::Vector3d, kMaxArmDof + 1> w, o_dot;
  w[0].setZero();
  o_dot[0].setZero();
  for (Eigen::Index j = 1; j <= n; ++j) {
    const auto k = static_cast<std::size_t>(j);
    w[k] = w[k - 1] + T[k - 1].linear().col(2) * qd(j - 1);
    o_dot[k] = o_dot[k - 1] + w[k].cross(T[k].translation() - T[k - 1].translation());
  }
  out.pd_e = o_dot[static_cast<std::size_t>(n)];
  out.J_dot.resize(3, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto k = static_cast<std::size_t>(j);
    const Eigen::Vector3d z = T[k].linear().col(2);
    out.J_dot.col(j) = w[k].cross(z).cross(out.p_e - T[k].translation()) + z.cross(out.pd_e - o_dot[k]);
  }
}

}  // namespace amcgen
