#pragma once
// The arm's kinematics for the flight code (paper Section 2.3.1, eqs. (2), (6)-(7)): fixed-capacity
// types, no heap, no exceptions. The same formulas and conventions as model/arm_kinematics.h, which
// is the general implementation and this unit's test oracle (and is itself checked against KDL).
//
// Frames: Sigma_b body frame (x forward, y right, z down); Sigma_0 the arm base,
// ^bT_0 = [Rz(base_rotation_z), base_offset]; Sigma_i by standard D-H,
// ^{i-1}T_i = Rz(q_i + theta_offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i). Joint i turns about Z_{i-1}.
// The caller guarantees dof <= kMaxArmDof and finite inputs (checked once where the arm is configured).
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <array>

#include "amcgen/model/arm_model.h"

namespace amcgen {

/// Joint vectors and 3 x dof Jacobians of an arm with at most kMaxArmDof joints, on the stack.
using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxArmDof, 1>;
using ArmJacobian = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxArmDof>;

/// ^bT_i for i = 0..dof (dof + 1 entries used).
using ArmFrames = std::array<Eigen::Isometry3d, kMaxArmDof + 1>;

/// The first dof entries of a joint array as a joint vector.
JointVector joint_vector_of(const std::array<double, kMaxArmDof>& a, int dof);

/// Eq. (2): ^nR_b = Rz(psi) Ry(theta) Rx(phi) for Phi_b = [phi theta psi] (ZYX Euler angles, rad).
Eigen::Matrix3d rotation_nb(const Eigen::Vector3d& Phi_b);

/// One D-H step ^{i-1}T_i of `link` at joint angle q.
Eigen::Isometry3d dh_step(const ArmLink& link, double q);

/// ^bT_i = ^bT_0 ^0T_1 ... ^{i-1}T_i, i = 0..dof, into T (q has dof entries).
void arm_frames_fixed(const ArmModel& arm, const JointVector& q, ArmFrames& T);

/// The end effector ^b p_e (origin of Sigma_dof), the Jacobian of eq. (7),
///   J(:, j) = z_{j-1} x (p_e - o_{j-1}),
/// and, when qd is given, its time derivative along (q, qd),
///   Jdot(:, j) = (w_{j-1} x z_{j-1}) x (p_e - o_{j-1}) + z_{j-1} x (pd_e - o_dot_{j-1}),
/// with w_j, o_dot_j the body-relative angular velocity and origin velocity of Sigma_j, and pd_e = J qd.
struct ArmPoint {
  ArmFrames T;
  Eigen::Vector3d p_e = Eigen::Vector3d::Zero();   ///< m
  Eigen::Vector3d pd_e = Eigen::Vector3d::Zero();  ///< m/s, o_dot_dof (only with qd)
  ArmJacobian J, J_dot;                            ///< 3 x dof, m/rad and m/(rad s) (J_dot only with qd)
};
void arm_point(const ArmModel& arm, const JointVector& q, ArmPoint& out);
void arm_point(const ArmModel& arm, const JointVector& q, const JointVector& qd, ArmPoint& out);

}  // namespace amcgen
