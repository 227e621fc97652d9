#pragma once
// The floating platform and its serial arm as one multibody system (paper Sections 2.2-2.3).
//
// Generalised velocity nu = [omega_b; v_b; qd] with omega_b, v_b the platform's angular and linear
// velocity in the body frame (x forward, y right, z down) and qd the joint rates. Forward dynamics
// by Featherstone's articulated-body algorithm for a floating base (R. Featherstone, "Rigid Body
// Dynamics Algorithms", Springer 2008, Table 9.6): O(dof), no mass-matrix factorisation, no heap. Every
// spatial quantity is in the body frame's coordinates, so the inward pass adds the links' articulated
// inertias without a coordinate transform; 3 x 3 blocks and a fixed 6 x 6 Cholesky for the base.
//
// The coupling of eqs. (3) and (9)-(13) is exact here: the arm's wrench on the platform
// (f_arm, n_arm) is not an input computed from a guessed base acceleration but emerges from the
// joint constraints. Gravity acts on every body; since it is a uniform field it is applied as a
// fictitious acceleration of the base (Featherstone Sec. 5.3), which leaves the joint dynamics exact.
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <array>

#include "amcgen/model/arm_model.h"
#include "amcgen/model/spatial.h"

namespace amcgen {

/// Precomputed model. Link i's body frame is its joint frame J_i = Sigma_{i-1} rotated by Rz(theta_i):
/// its joint axis is then the local z axis, and Sigma_i = J_i * Tz(d_i) Tx(a_i) Rx(alpha_i) is fixed in it.
struct MultibodyModel {
  int dof = 0;
  double g = 9.81;                          ///< m/s^2, along the earth z axis (NED: down)
  Matrix6d I_base;                          ///< platform spatial inertia about the body origin
  std::array<Matrix6d, kMaxArmDof> I_link;  ///< link i about J_i's origin, in J_i
  std::array<Eigen::Isometry3d, kMaxArmDof> T_fix;  ///< ^{J_i}T_{Sigma_i}, constant
  std::array<double, kMaxArmDof> theta_offset{};
  std::array<double, kMaxArmDof> armature{};  ///< reflected rotor inertia, added to the joint's articulated inertia
  Eigen::Isometry3d T_b0 = Eigen::Isometry3d::Identity();  ///< ^bT_0
  double m_total = 0.0;
};

/// Builds the model of a platform (mass m_b, inertia I_b about its centre of mass, which is the
/// body origin: paper Section 2.1) carrying arm. Throws std::invalid_argument if arm.dof() > kMaxArmDof.
MultibodyModel make_multibody(double m_b, const Eigen::Matrix3d& I_b, const ArmModel& arm, double g = 9.81);

struct MultibodyState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();                 ///< body origin in the earth frame (NED), m
  Eigen::Quaterniond att = Eigen::Quaterniond::Identity();     ///< rotation body -> earth (^nR_b)
  Eigen::Vector3d v_b = Eigen::Vector3d::Zero();               ///< body-frame linear velocity of the origin
  Eigen::Vector3d w_b = Eigen::Vector3d::Zero();               ///< body-frame angular velocity
  std::array<double, kMaxArmDof> q{}, qd{};
};

struct MultibodyInput {
  Eigen::Vector3d F_b = Eigen::Vector3d::Zero();  ///< force on the platform at the body origin, body frame (no gravity)
  Eigen::Vector3d M_b = Eigen::Vector3d::Zero();  ///< moment on the platform, body frame
  std::array<double, kMaxArmDof> tau{};           ///< joint torques
  Eigen::Vector3d f_ext_n = Eigen::Vector3d::Zero();  ///< force on the end effector (origin of Sigma_dof), earth frame
};

struct MultibodyAccel {
  Eigen::Vector3d v_b_dot, w_b_dot;  ///< time derivatives of the body-frame components (eq. (3)'s v_b_dot, omega_b_dot)
  std::array<double, kMaxArmDof> qdd{};
};

/// The spatial inertia about the body origin, in body axes ([angular; linear], Featherstone eq. 2.63), of
/// the platform and the arm locked at joint angles q: the rigid body "the vehicle" is when the arm is held
/// (Featherstone Sec. 6.2's composite inertia; 6 x 6, symmetric positive definite).
Matrix6d composite_inertia(const MultibodyModel& model, const std::array<double, kMaxArmDof>& q);

/// Forward dynamics of the whole system (ABA, floating base).
MultibodyAccel forward_dynamics(const MultibodyModel& model, const MultibodyState& s, const MultibodyInput& u);

/// The state's time derivative (the attitude quaternion's coefficients as a 4-vector,
/// q_dot = q (x) [0, omega_b] / 2), and a state advanced along one.
struct MultibodyDerivative {
  Eigen::Vector3d p_dot, v_dot, w_dot;
  Eigen::Vector4d att_dot;
  std::array<double, kMaxArmDof> q_dot{}, qd_dot{};
};
MultibodyDerivative derivative(const MultibodyModel& model, const MultibodyState& s, const MultibodyInput& u);
/// The same from the accelerations forward_dynamics(model, s, u) gave (when they are needed elsewhere too).
MultibodyDerivative derivative(const MultibodyState& s, const MultibodyAccel& a);
MultibodyState advance(const MultibodyState& s, const MultibodyDerivative& d, double h, int dof);
/// s + dt (k1 + 2 k2 + 2 k3 + k4) / 6 with the quaternion renormalised.
MultibodyState rk4_combine(const MultibodyState& s, const MultibodyDerivative& k1, const MultibodyDerivative& k2,
                           const MultibodyDerivative& k3, const MultibodyDerivative& k4, double dt, int dof);

/// One classical Runge-Kutta step of length dt. input(state) gives the forces at each stage, so
/// state-dependent forces (aerodynamic damping, a wall) are integrated to fourth order; commands
/// inside it are held over the step (zero-order hold).
template <class InputFn>
MultibodyState rk4_step_with(const MultibodyModel& model, const MultibodyState& s, InputFn&& input, double dt);
/// The same with the first stage's derivative k1 = derivative(model, s, input(s)) already at hand.
template <class InputFn>
MultibodyState rk4_step_from(const MultibodyModel& model, const MultibodyState& s, const MultibodyDerivative& k1,
                             InputFn&& input, double dt) {
  const MultibodyState s2 = advance(s, k1, 0.5 * dt, model.dof);
  const MultibodyDerivative k2 = derivative(model, s2, input(s2));
  const MultibodyState s3 = advance(s, k2, 0.5 * dt, model.dof);
  const MultibodyDerivative k3 = derivative(model, s3, input(s3));
  const MultibodyState s4 = advance(s, k3, dt, model.dof);
  const MultibodyDerivative k4 = derivative(model, s4, input(s4));
  return rk4_combine(s, k1, k2, k3, k4, dt, model.dof);
}
template <class InputFn>
MultibodyState rk4_step_with(const MultibodyModel& model, const MultibodyState& s, InputFn&& input, double dt) {
  return rk4_step_from(model, s, derivative(model, s, input(s)), input, dt);
}
/// One RK4 step with an arbitrary derivative function deriv(state) -> MultibodyDerivative (for plant
/// models other than the multibody one, e.g. the identified hover model).
template <class DerivFn>
MultibodyState rk4_step_derivative(const MultibodyState& s, DerivFn&& deriv, double dt, int dof) {
  const MultibodyDerivative k1 = deriv(s);
  const MultibodyDerivative k2 = deriv(advance(s, k1, 0.5 * dt, dof));
  const MultibodyDerivative k3 = deriv(advance(s, k2, 0.5 * dt, dof));
  const MultibodyDerivative k4 = deriv(advance(s, k3, dt, dof));
  return rk4_combine(s, k1, k2, k3, k4, dt, dof);
}
/// The same with a constant input.
MultibodyState rk4_step(const MultibodyModel& model, const MultibodyState& s, const MultibodyInput& u, double dt);

/// The end effector (origin of Sigma_dof; the body origin when there is no arm) in the earth frame: its
/// position p_e = p + R p_e^b and velocity v_e = R (v_n + w_n x p_e^b), with p_e^b its body-frame position
/// and [w_n; v_n] = [w_b; v_b] + sum_i S_i qd_i the last link's spatial velocity in body coordinates (S_i
/// the joint axes, Featherstone eq. 3.33). One pass over the joints for both.
struct EndEffectorMotion {
  Eigen::Vector3d p, v;
};
EndEffectorMotion end_effector_motion(const MultibodyModel& model, const MultibodyState& s);
Eigen::Vector3d end_effector_position(const MultibodyModel& model, const MultibodyState& s);  ///< its p
Eigen::Vector3d end_effector_velocity(const MultibodyModel& model, const MultibodyState& s);  ///< its v

/// Kinetic energy (including the armatures' J_a qd^2 / 2), potential energy (relative to z = 0, NED so U = -m g z), and the total linear
/// momentum and angular momentum about the earth origin, in the earth frame (for conservation tests).
double kinetic_energy(const MultibodyModel& model, const MultibodyState& s);
double potential_energy(const MultibodyModel& model, const MultibodyState& s);
/// The armature model (a rotor inertia on the joint axis without its gyroscopic reaction, Featherstone
/// Sec. 9.7's simplification) does not conserve momentum exactly; with zero armature it does.
Vector6d momentum(const MultibodyModel& model, const MultibodyState& s);  ///< [angular about earth origin; linear]

}  // namespace amcgen
