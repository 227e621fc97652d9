#include "amcgen/model/arm_kinematics.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace amcgen {
namespace {

void check_joint_vector(const ArmModel& arm, const Eigen::VectorXd& v, const char* who,
                        const char* name) {
  if (arm.dof() <= 0) throw std::invalid_argument(fmt::format("{}: the arm has no links", who));
  if (v.size() != arm.dof())
    throw std::invalid_argument(fmt::format("{}: {} has {} entries, the arm has {} joints", who,
                                            name, v.size(), arm.dof()));
  if (!v.allFinite())
    throw std::invalid_argument(fmt::format("{}: {} is not finite: [{}]", who, name,
                                            fmt::join(v.data(), v.data() + v.size(), ", ")));
}

void check_euler(const Eigen::Vector3d& Phi_b, const char* who) {
  if (!Phi_b.allFinite())
    throw std::invalid_argument(
        fmt::format("{}: Phi_b is not finite: [{}, {}, {}]", who, Phi_b.x(), Phi_b.y(), Phi_b.z()));
}

// Z axis and origin of every frame: the columns of J_eb are built from them.
Eigen::Matrix3Xd jacobian_from_frames(const std::vector<Eigen::Isometry3d>& T,
                                      const Eigen::Vector3d& p_e) {
  const int n = static_cast<int>(T.size()) - 1;
  Eigen::Matrix3Xd J(3, n);
  for (int j = 0; j < n; ++j) J.col(j) = T[j].linear().col(2).cross(p_e - T[j].translation());
  return J;
}

}  // namespace

Eigen::Isometry3d dh_transform(const ArmLink& link, double q) {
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

void arm_frames(const ArmModel& arm, const Eigen::VectorXd& q,
                std::vector<Eigen::Isometry3d>& T_b_i) {
  check_joint_vector(arm, q, "arm_frames", "q");
  const int n = arm.dof();
  T_b_i.resize(n + 1);
  T_b_i[0].setIdentity();
  T_b_i[0].linear() =
      Eigen::AngleAxisd(arm.base_rotation_z, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_b_i[0].translation() = arm.base_offset;
  for (int i = 0; i < n; ++i) T_b_i[i + 1] = T_b_i[i] * dh_transform(arm.links[i], q(i));
}

ArmKinematics arm_kinematics(const ArmModel& arm, const Eigen::VectorXd& q) {
  ArmKinematics k;
  arm_frames(arm, q, k.T_b_i);
  k.p_e = k.T_b_i.back().translation();
  k.J_eb = jacobian_from_frames(k.T_b_i, k.p_e);
  return k;
}

Eigen::Matrix3Xd J_eb_dot(const ArmModel& arm, const Eigen::VectorXd& q,
                          const Eigen::VectorXd& qd) {
  check_joint_vector(arm, qd, "J_eb_dot", "qd");
  std::vector<Eigen::Isometry3d> T;
  arm_frames(arm, q, T);
  const int n = arm.dof();
  // Body-relative angular velocity w_j and origin velocity o_dot_j of Sigma_j, outward (eq. (6)
  // with the base at rest).
  Eigen::Matrix3Xd w(3, n + 1), o_dot(3, n + 1);
  w.col(0).setZero();
  o_dot.col(0).setZero();
  for (int j = 1; j <= n; ++j) {
    w.col(j) = w.col(j - 1) + T[j - 1].linear().col(2) * qd(j - 1);
    o_dot.col(j) = o_dot.col(j - 1) + w.col(j).cross(T[j].translation() - T[j - 1].translation());
  }
  const Eigen::Vector3d p_e = T[n].translation();
  const Eigen::Vector3d p_e_dot = o_dot.col(n);
  Eigen::Matrix3Xd Jd(3, n);
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d z = T[j].linear().col(2);
    const Eigen::Vector3d z_dot = w.col(j).cross(z);
    Jd.col(j) = z_dot.cross(p_e - T[j].translation()) + z.cross(p_e_dot - o_dot.col(j));
  }
  return Jd;
}

Eigen::Matrix3d R_nb(const Eigen::Vector3d& Phi_b) {
  check_euler(Phi_b, "R_nb");
  const double cf = std::cos(Phi_b(0)), sf = std::sin(Phi_b(0));
  const double ct = std::cos(Phi_b(1)), st = std::sin(Phi_b(1));
  const double cp = std::cos(Phi_b(2)), sp = std::sin(Phi_b(2));
  Eigen::Matrix3d R;
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,   //
      -st, ct * sf, ct * cf;
  return R;
}

Eigen::Matrix3d Q_b(const Eigen::Vector3d& Phi_b) {
  check_euler(Phi_b, "Q_b");
  const double cf = std::cos(Phi_b(0)), sf = std::sin(Phi_b(0));
  const double ct = std::cos(Phi_b(1)), st = std::sin(Phi_b(1));
  Eigen::Matrix3d Q;
  Q << 1.0, 0.0, -st,    //
      0.0, cf, ct * sf,  //
      0.0, -sf, ct * cf;
  return Q;
}

Eigen::Matrix3d T_b(const Eigen::Vector3d& Phi_b) { return R_nb(Phi_b) * Q_b(Phi_b); }

Eigen::Matrix<double, 3, 6> J_b(const ArmModel& arm, const Eigen::VectorXd& q,
                                const Eigen::Vector3d& Phi_b) {
  check_euler(Phi_b, "J_b");
  std::vector<Eigen::Isometry3d> T;
  arm_frames(arm, q, T);
  const Eigen::Matrix3d R = R_nb(Phi_b);
  const Eigen::Vector3d r = R * T.back().translation();
  // omega_n x r = -r x omega_n = -[r]x T_b Phi_dot; assembled column by column without a skew.
  const Eigen::Matrix3d Tb = R * Q_b(Phi_b);
  Eigen::Matrix<double, 3, 6> J;
  J.leftCols<3>().setIdentity();
  for (int k = 0; k < 3; ++k) J.col(3 + k) = Tb.col(k).cross(r);
  return J;
}

Eigen::Matrix3Xd J_e(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::Vector3d& Phi_b) {
  check_euler(Phi_b, "J_e");
  return R_nb(Phi_b) * arm_kinematics(arm, q).J_eb;
}

}  // namespace amcgen
