#pragma once
// Dynamics of the manipulator on the moving vehicle (paper Section 2.3.2, eqs. (9)-(13)):
// floating-base recursive Newton-Euler, and the joint-space terms M_m, C_m, g_m of eq. (13).
//
// Frames and D-H conventions as in arm_kinematics.h. Link i's mass, centre of mass com_i and
// inertia about com_i (both in Sigma_i) come from ArmModel.
//
// SIGN CONVENTION for the arm/platform interaction. ArmWrench::f_arm and n_arm are the force
// and the moment (about the body origin O_b) that the arm exerts ON the platform, in Sigma_b,
// which is what the paper's text calls ^b f_arm, ^b n_arm. With that meaning the platform's
// Newton-Euler equations (paper eq. (3)) read
//     m_b (v_dot + omega x v)              = F_uav + m_b g_b + f_arm,
//     I_b omega_dot + omega x I_b omega    = M_uav + n_arm.
// The paper's equations carry the opposite sign: its eq. (12) sets ^b f_arm = ^bR_0 ^0f_0,
// where by eq. (11) ^0f_0 is the force the platform exerts on the arm (the recursion's f_i is
// "exerted on link i by link i-1"), and its eq. (3) then subtracts it. So, numerically,
// f_arm = -(paper's ^b f_arm) and, for base_offset = 0, n_arm = -(paper's ^b n_arm); the
// physics is the same. Check: a motionless arm in gravity pushes a level platform down with
// its weight, f_arm = m_arm g_b (along +Z_b), and n_arm = r_com x (m_arm g_b), r_com the arm's
// centre of mass in Sigma_b.
//
// External force: f_ext_b is the force the environment applies to the end effector (at p_e),
// in Sigma_b. rne returns the joint torques the actuators must produce, so
//     tau = M_m qdd + C_m qd + g_m - J_eb^T f_ext_b
// (eq. (13) with J_e^T f_ext^n = J_eb^T f_ext_b) for a base at rest.
//
// All functions throw std::invalid_argument when the arm has no links, a vector has the wrong
// length, an input is not finite, or a link has a negative or non-finite mass, or a non-finite
// com or inertia.
#include <Eigen/Dense>

#include "amcgen/model/arm_model.h"

namespace amcgen {

/// Motion of the body frame Sigma_b relative to the earth, in Sigma_b components.
/// v, omega: linear velocity of the body origin and angular velocity (paper's ^b v_b, ^b omega_b).
/// v_dot, omega_dot: time derivatives of those body-frame components (as in eq. (3)); the
/// inertial acceleration of the body origin, in Sigma_b, is therefore a_b = v_dot + omega x v.
/// (omega_dot is both the component derivative and the inertial one, since omega x omega = 0.)
/// g_b = ^nR_b^T g, gravity in the body frame (m/s^2); (0, 0, 9.81) when the platform is level.
struct BaseMotion {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_dot = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_dot = Eigen::Vector3d::Zero();
  Eigen::Vector3d g_b = Eigen::Vector3d(0.0, 0.0, 9.81);
};

/// Eqs. (11)-(12): joint torques (dof) and the force (N) and moment (N m, about the body origin)
/// that the arm exerts ON the platform, in Sigma_b (see the sign convention above).
struct ArmWrench {
  Eigen::VectorXd tau;
  Eigen::Vector3d f_arm;
  Eigen::Vector3d n_arm;
};

/// Floating-base recursive Newton-Euler, eqs. (9)-(12) (Craig/Siciliano RNE with the base's
/// motion as the boundary condition and gravity folded into the base acceleration).
///
/// Outward, for link i = 1..dof with joint i about z_{i-1} at o_{i-1} (all vectors resolved in
/// Sigma_b at the current instant, which is eq. (10) with every ^iR applied; the result does
/// not depend on the frame the recursion is resolved in):
///   w_0 = omega, w_0_dot = omega_dot, a_0 = (v_dot + omega x v) + omega_dot x o_0
///                                           + omega x (omega x o_0) - g_b,
///   w_i = w_{i-1} + qd_i z_{i-1},
///   w_i_dot = w_{i-1}_dot + qdd_i z_{i-1} + qd_i w_{i-1} x z_{i-1},
///   a_i = a_{i-1} + w_i_dot x (o_i - o_{i-1}) + w_i x (w_i x (o_i - o_{i-1})),
///   a_ci = a_i + w_i_dot x (c_i - o_i) + w_i x (w_i x (c_i - o_i)),
///   F_i = m_i a_ci (gravity included through a_0),  M_i = A_i w_i_dot + w_i x A_i w_i,
/// with A_i = R_i I_i R_i^T and c_i link i's centre of mass. (The paper's e_zi is joint i's
/// axis, which under standard D-H is Z_{i-1}.) Inward, force f_i and moment n_i (about o_{i-1})
/// that link i-1 exerts on link i, with f_{dof+1} = -f_ext_b at p_e = o_dof and n_{dof+1} = 0:
///   f_i = F_i + f_{i+1},
///   n_i = M_i + (c_i - o_{i-1}) x F_i + n_{i+1} + (o_i - o_{i-1}) x f_{i+1},
///   tau_i = z_{i-1} . n_i,
///   f_arm = -f_1,  n_arm = -(n_1 + o_0 x f_1)   (reaction on the platform, about O_b).
/// q, qd, qdd: dof each (rad, rad/s, rad/s^2). O(dof). With the base at rest this is
/// tau = M_m qdd + C_m qd + g_m(g_b) - J_eb^T f_ext_b; a moving base adds its inertial
/// couplings to tau, f_arm and n_arm (the paper's xi_b, xi_b_dot arguments of eq. (13)).
/// Throws std::invalid_argument on bad sizes, non-finite inputs or a bad link (see above).
ArmWrench rne(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
              const Eigen::VectorXd& qdd, const BaseMotion& base,
              const Eigen::Vector3d& f_ext_b = Eigen::Vector3d::Zero());

/// Joint-space inertia matrix of eq. (13), dof x dof, symmetric positive semi-definite
/// (definite for a physical arm). Independent of the base state (the paper's xi_b argument):
/// M_m = sum_i m_i Jv_i^T Jv_i + Jw_i^T A_i Jw_i, computed by the composite-rigid-body
/// algorithm (Featherstone, "Rigid Body Dynamics Algorithms", 2008, Sec. 6.2):
///   M_jk = S_j^T I^C_k S_k (j <= k), I^C_k = sum_{i>=k} I_i,
/// with S_j the spatial axis of joint j and I_i the spatial inertia of link i, both at O_b.
/// Exactly symmetric (the upper triangle is mirrored). O(dof^2).
/// Throws std::invalid_argument on a bad q or link.
Eigen::MatrixXd M_m(const ArmModel& arm, const Eigen::VectorXd& q);

/// Coriolis/centrifugal MATRIX of eq. (13) for a base at rest: the Christoffel form
///   C_ij = sum_k Gamma_ijk qd_k,  Gamma_ijk = (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i) / 2,
/// so that C_m qd is the velocity-product torque and dM_m/dt - 2 C_m is skew-symmetric.
/// dM/dq_l is analytical, from the spatial derivatives dS_j/dq_l = S_l x S_j (l < j) and
/// dI_i/dq_l = S_l x* I_i - I_i S_l x (l <= i), which for j <= k give
///   dM_jk/dq_l = 0                                        (l < j),
///              = -(S_l x S_j)^T I^C_k S_k                  (j <= l <= k),
///              = S_j^T (S_l x* I^C_l - I^C_l S_l x) S_k    (l > k).
/// Then C_m = (Mdot + W - W^T) / 2, Mdot = sum_l dM/dq_l qd_l, W(:, j) = dM/dq_j qd.
/// dof x dof. O(dof^3). Throws std::invalid_argument on a bad q, qd or link.
Eigen::MatrixXd C_m(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& qd);

/// Gravity torques of eq. (13): the torques that hold the arm still in gravity g_b (body frame,
/// m/s^2; g_b = ^nR_b(Phi_b)^T [0 0 9.81] gives the paper's g_m(q, Phi_b)):
///   g_j = -z_{j-1} . ((c^C_j - o_{j-1}) x m^C_j g_b),
/// m^C_j, c^C_j the mass and centre of mass of links j..dof. dof. O(dof).
/// Throws std::invalid_argument on a bad q, g_b or link.
Eigen::VectorXd g_m(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::Vector3d& g_b);

}  // namespace amcgen
