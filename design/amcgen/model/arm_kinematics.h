#pragma once
// Kinematics of the manipulator relative to the vehicle body and in the earth frame
// (paper Section 2.3.1, eqs. (1), (2), (6)-(8)).
//
// Frames: Sigma_n earth-fixed NED (gravity +9.81 along Z_n); Sigma_b body frame, x forward,
// y right, z down; Sigma_0 the arm base, ^bT_0 = [Rz(base_rotation_z), base_offset];
// Sigma_i (i = 1..dof) by standard D-H, ^{i-1}T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),
// theta_i = q_i + theta_offset_i. Joint i turns about Z_{i-1} through the origin of Sigma_{i-1}.
// The end effector is the origin of Sigma_dof (the paper's Sigma_e differs only by a rotation).
//
// All functions throw std::invalid_argument when the arm has no links, a vector has the wrong
// length, or an input is not finite.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <vector>

#include "amcgen/model/arm_model.h"

namespace amcgen {

struct ArmKinematics {
  std::vector<Eigen::Isometry3d> T_b_i;  ///< ^bT_i, i = 0..dof (dof + 1 entries)
  Eigen::Vector3d p_e;                   ///< ^b p_e, origin of Sigma_dof in Sigma_b, m
  Eigen::Matrix3Xd J_eb;                 ///< eq. (7): ^b p_e_dot = J_eb q_dot; 3 x dof, m/rad
};

/// One D-H step ^{i-1}T_i = Rz(q + theta_offset) Tz(d) Tx(a) Rx(alpha) of link `link`.
Eigen::Isometry3d dh_transform(const ArmLink& link, double q);

/// Fills T_b_i (resized to dof + 1; no allocation when it already has that size) with
/// ^bT_i = ^bT_0 ^0T_1 ... ^{i-1}T_i. The allocation-free core of arm_kinematics for loops.
/// Throws std::invalid_argument if q.size() != dof or q is not finite.
void arm_frames(const ArmModel& arm, const Eigen::VectorXd& q,
                std::vector<Eigen::Isometry3d>& T_b_i);

/// Frames, end-effector position and the body-frame Jacobian of eq. (7):
///   J_eb(:, j) = z_{j-1} x (p_e - o_{j-1}),  j = 1..dof,
/// with z_{j-1}, o_{j-1} the Z axis and origin of Sigma_{j-1} in Sigma_b (revolute joints).
/// Throws std::invalid_argument if q.size() != dof or q is not finite.
ArmKinematics arm_kinematics(const ArmModel& arm, const Eigen::VectorXd& q);

/// Time derivative of J_eb along (q, q_dot), needed by the task-space acceleration of eq. (39):
///   d/dt J_eb(:, j) = (w_{j-1} x z_{j-1}) x (p_e - o_{j-1}) + z_{j-1} x (p_e_dot - o_{j-1}_dot),
/// with w_{j-1} = sum_{k<j} z_{k-1} qd_k the angular velocity of Sigma_{j-1} relative to
/// Sigma_b and o_dot the body-relative velocity of a frame origin. 3 x dof.
/// Throws std::invalid_argument if q or qd has the wrong length or is not finite.
Eigen::Matrix3Xd J_eb_dot(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& qd);

/// Eq. (2): ^nR_b for ZYX Euler angles Phi_b = [phi theta psi] (roll, pitch, yaw), rad:
///   ^nR_b = Rz(psi) Ry(theta) Rx(phi).
/// Throws std::invalid_argument if Phi_b is not finite.
Eigen::Matrix3d R_nb(const Eigen::Vector3d& Phi_b);

/// Eq. (2): body rates ^b omega_b = Q_b(Phi_b) Phi_b_dot,
///   Q_b = [1 0 -s_theta; 0 c_phi c_theta s_phi; 0 -s_phi c_theta c_phi].
/// Singular at theta = +-90 deg (not checked: the map itself is well defined there).
/// Throws std::invalid_argument if Phi_b is not finite.
Eigen::Matrix3d Q_b(const Eigen::Vector3d& Phi_b);

/// Eq. (1): earth-frame angular velocity omega_b = T_b(Phi_b) Phi_b_dot, T_b = ^nR_b Q_b.
/// Throws std::invalid_argument if Phi_b is not finite.
Eigen::Matrix3d T_b(const Eigen::Vector3d& Phi_b);

/// Eq. (8), the vehicle Jacobian: with xi_b = [p_b; Phi_b] (p_b the body origin in Sigma_n),
/// p_e^n = p_b + ^nR_b ^b p_e(q) and
///   p_e^n_dot = J_b xi_b_dot + J_e q_dot,   J_b = [I_3, -skew(^nR_b ^b p_e) T_b(Phi_b)],
/// 3 x 6. Throws std::invalid_argument on a bad q or Phi_b.
Eigen::Matrix<double, 3, 6> J_b(const ArmModel& arm, const Eigen::VectorXd& q,
                                const Eigen::Vector3d& Phi_b);

/// Eq. (8), the manipulator Jacobian in the earth frame: J_e = ^nR_b(Phi_b) J_eb(q), 3 x dof.
/// Throws std::invalid_argument on a bad q or Phi_b.
Eigen::Matrix3Xd J_e(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::Vector3d& Phi_b);

}  // namespace amcgen
