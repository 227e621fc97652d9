#pragma once
// The manipulator as the spec describes it (paper Table 2), in SI units and radians.
//
// Standard Denavit-Hartenberg: T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), theta_i = q_i + theta_offset_i.
// Sigma_0 sits at the body origin, rotated base_rotation_z about Z_b (paper: 90 deg):
//   ^b T_0 = [Rz(base_rotation_z), base_offset; 0 1].
// Body frame: x forward, y right, z down. Link i's centre of mass com_i and its inertia about
// the com are expressed in link frame Sigma_i.
#include <Eigen/Dense>
#include <vector>

namespace amcgen {

/// The most joints any arm may have: fixed-size joint arrays (flight code has no heap).
constexpr int kMaxArmDof = 6;

struct ArmLink {
  double a = 0.0;             ///< m
  double alpha = 0.0;         ///< rad
  double d = 0.0;             ///< m
  double theta_offset = 0.0;  ///< rad
  double q_min = 0.0;         ///< rad
  double q_max = 0.0;         ///< rad
  double mass = 0.0;          ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          ///< m, in Sigma_i
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      ///< kg m^2, about com, in Sigma_i
  double tau_max = 0.0;       ///< N m, servo torque limit (symmetric)
  double qd_max = 0.0;        ///< rad/s, servo speed limit
  double qdd_max = 0.0;       ///< rad/s^2, the largest joint acceleration (disturbance bound M)
  double armature = 0.0;      ///< kg m^2, the servo rotor's inertia reflected through its gearbox (N^2 J_rotor)
};

struct ArmModel {
  double base_rotation_z = 0.0;                              ///< rad
  Eigen::Vector3d base_offset = Eigen::Vector3d::Zero();     ///< m, origin of Sigma_0 in Sigma_b
  std::vector<ArmLink> links;

  int dof() const { return static_cast<int>(links.size()); }
};

}  // namespace amcgen
