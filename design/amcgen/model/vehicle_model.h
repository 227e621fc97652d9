#pragma once
// The vehicle's force and moment model (paper eqs. (1)-(3)), built from the identified hover model of
// eq. (5) so that the nonlinear multibody plant linearises back to it at hover.
//
// With eta = [v_b; omega_b; Phi_b] (state order u v w p q r phi theta psi) and u_b the normalised input
// deviation from trim, eq. (5) gives the identified accelerations a = A_b eta + B_b u_b of a rigid body
// whose spatial inertia about the body origin is M_id (hover_model.identified_on, spec.h):
//   vehicle:  the platform and the arm locked at its initial pose q0 (composite_inertia, multibody.h):
//             total mass, composite inertia with the parallel-axis terms, centre of mass c below the origin;
//   platform: the platform alone, spatial_inertia(m_b, 0, I_b).
// The aerodynamic wrench on the platform (at the body origin, body axes, [moment; force]) is then
//   W_uav = M_id [a_omega; a_v] - [c x f_tilt; f_tilt] - W_trim,   f_tilt = m_id g [-theta, phi, 0]^T,
// where the second term takes out of A_b the rigid-body gravity coupling of that body at hover (the
// identified -9.8010 against g = 9.81 leaves +-0.009: an aerodynamic attitude term), which the plant's
// own gravity supplies, and W_trim is the weight the trim input carries: the whole vehicle's gravity
// wrench at q0 (vehicle), or the total weight at the origin (platform). In the multibody plant the arm's
// wrench on the platform emerges from the joints; with the arm held at q0 the platform and arm move as
// M_id and the linearisation at hover is exactly (A_b, B_b) (tests/unit/model/vehicle_model_test.cc).
// omega x v, omega x I omega, R^T g and the Euler kinematics (eq. (1)) stay nonlinear.
#include <Eigen/Dense>
#include <array>

#include "amcgen/model/multibody.h"
#include "amcgen/model/spec.h"

namespace amcgen {

struct VehicleModel {
  HoverReading reading = HoverReading::vehicle;
  double m_b = 0.0;                               ///< kg, the platform
  Eigen::Matrix3d I_b = Eigen::Matrix3d::Zero();  ///< kg m^2, the platform about its C.G. (the body origin)
  double g = 9.81;
  Eigen::Matrix<double, 9, 9> A_b;  ///< eq. (5) as identified
  Eigen::Matrix<double, 9, 4> B_b;
  Matrix6d M_id = Matrix6d::Zero();            ///< the body eq. (5) describes, about the body origin
  double m_id = 0.0;                           ///< its mass, kg
  Eigen::Vector3d c_id = Eigen::Vector3d::Zero();  ///< its centre of mass, body frame, m
  Vector6d W_trim = Vector6d::Zero();          ///< [moment; force] the trim input carries, body frame
  /// M_id [a_omega; a_v] as a map of eta and u_b: M_id P A_b and M_id P B_b with P taking eq. (5)'s rows
  /// [v; omega] to [omega; v] (the product formed once, so that vehicle_wrench needs 6 rows, not 9 + 6).
  Eigen::Matrix<double, 6, 9> K_eta = Eigen::Matrix<double, 6, 9>::Zero();
  Eigen::Matrix<double, 6, 4> K_u = Eigen::Matrix<double, 6, 4>::Zero();
};

/// M_id above for the spec's reading, the arm at joint angles q0 (rad). Throws std::invalid_argument
/// when the arm has more than kMaxArmDof joints.
Matrix6d identified_inertia(const Spec& spec, const std::array<double, kMaxArmDof>& q0);
/// The same with q0 as a vector of the arm's dof entries; throws std::invalid_argument for another length.
Matrix6d identified_inertia(const Spec& spec, const Eigen::VectorXd& q0);

/// Requires the spec's hover model to have the state order u v w p q r phi theta psi and 4 inputs;
/// throws std::invalid_argument otherwise. body: the spec's multibody plant (its m_total is the weight
/// the trim carries); q0: the arm's pose at trim.
VehicleModel make_vehicle_model(const Spec& spec, const MultibodyModel& body, const std::array<double, kMaxArmDof>& q0);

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
