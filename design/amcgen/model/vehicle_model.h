#pragma once
// The platform's force and moment model (paper eqs. (1)-(3)), built from the identified hover
// model of eq. (5) so that the nonlinear rigid body linearises back to it at hover.
//
// With eta = [v_b; omega_b; Phi_b] (state order u v w p q r phi theta psi) and u_b the normalised
// input deviation from trim, eq. (3) reads
//   m_b (v_b' + omega_b x v_b) = F_uav + m_b R^T g + f_arm,   I_b omega_b' + omega_b x I_b omega_b = M_uav + n_arm
// and we choose
//   F_uav = m_b (A_vx x + A_vPhi_aero Phi + B_v u_b) - T_trim e_z,   x = [v_b; omega_b]
//   M_uav = I_b (A_wx x + B_w u_b),
// where A_vx, A_wx, B_v, B_w are the rows of A_b, B_b, and A_vPhi_aero = A_b[v rows, Phi cols] minus
// the rigid-body gravity coupling d(R^T g)/dPhi at hover (the identified -9.8010 against g = 9.81
// leaves +-0.009: an aerodynamic attitude term). omega x v, omega x I omega, R^T g and the Euler
// kinematics (eq. (1)) stay nonlinear; all vanish or reproduce A_b to first order at hover.
// T_trim balances the platform and the arm's weight at the initial pose (the arm's weight reaches the
// platform as f_arm). f_arm, n_arm are the force/moment the arm exerts ON the platform (body frame).
#include <Eigen/Dense>

#include "amcgen/model/spec.h"

namespace amcgen {

struct VehicleModel {
  double m_b = 0.0;
  Eigen::Matrix3d I_b = Eigen::Matrix3d::Zero();
  double g = 9.81;
  Eigen::Matrix<double, 3, 6> A_vx, A_wx;
  Eigen::Matrix3d A_vPhi_aero;
  Eigen::Matrix<double, 3, 4> B_v, B_w;
  double T_trim = 0.0;  ///< N along -z_b
};

/// Requires the spec's hover model to have the state order u v w p q r phi theta psi and 4 inputs;
/// throws std::invalid_argument otherwise. trim_mass: the mass whose weight the trim thrust carries
/// (platform + arm, kg).
VehicleModel make_vehicle_model(const Spec& spec, double trim_mass);

struct Wrench {
  Eigen::Vector3d F, M;
};

/// F_uav, M_uav above for body velocities, attitude (ZYX Euler phi, theta, psi) and input deviation.
Wrench vehicle_wrench(const VehicleModel& model, const Eigen::Vector3d& v_b, const Eigen::Vector3d& w_b,
                      const Eigen::Vector3d& Phi_b, const Eigen::Vector4d& u_b);

/// eta' of the platform alone (eqs. (1)-(3)) with the arm's wrench as an input (for linearisation).
Eigen::Matrix<double, 9, 1> platform_derivative(const VehicleModel& model, const Eigen::Matrix<double, 9, 1>& eta,
                                                const Eigen::Vector4d& u_b, const Eigen::Vector3d& f_arm,
                                                const Eigen::Vector3d& n_arm);

/// ZYX Euler angles [phi, theta, psi] of a rotation body -> earth (the inverse of eq. (2)'s R).
Eigen::Vector3d euler_from_rotation(const Eigen::Matrix3d& R_nb);

}  // namespace amcgen
