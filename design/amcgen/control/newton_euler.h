#pragma once
// Recursive Newton-Euler for the flight code with the base at rest (paper Section 2.3.2, eqs. (9)-(13)):
// fixed-capacity types, no heap, no exceptions. The recursion of model/arm_dynamics.h's rne with
// BaseMotion{0, 0, 0, 0, g_b} and no external force, which is this unit's test oracle (and is itself
// checked against KDL). The caller guarantees dof <= kMaxArmDof, finite inputs and good links
// (checked once where the arm is configured).
#include <Eigen/Dense>
#include <array>

#include "amcgen/control/kinematics.h"
#include "amcgen/model/arm_model.h"

namespace amcgen {

/// Link geometry resolved in Sigma_b at one pose, shared by several Newton-Euler passes.
struct LinkTerms {
  int dof = 0;
  std::array<Eigen::Vector3d, kMaxArmDof> z, r, rc;  ///< joint axis z_{i-1}, o_i - o_{i-1}, c_i - o_i
  std::array<Eigen::Matrix3d, kMaxArmDof> A;         ///< R_i I_i R_i^T, kg m^2
};

/// The terms above from the frames ^bT_i of the pose (kinematics.h).
void link_terms(const ArmModel& arm, const ArmFrames& T, int dof, LinkTerms& L);

/// M_m(q) acc + C_m(q, v) v + g_m(q, g_b): joint torques (N m, dof entries) of the arm at the pose of L
/// moving at joint rates v with joint accelerations acc in body-frame gravity g_b (m/s^2). Outward
///   w_i = w_{i-1} + v_i z_{i-1},  w_i_dot = w_{i-1}_dot + acc_i z_{i-1} + v_i w_{i-1} x z_{i-1},
///   a_i = a_{i-1} + w_i_dot x r_i + w_i x (w_i x r_i)  (a_0 = -g_b),
///   F_i = m_i (a_i + w_i_dot x rc_i + w_i x (w_i x rc_i)),  M_i = A_i w_i_dot + w_i x A_i w_i,
/// inward n_i = M_i + (r_i + rc_i) x F_i + n_{i+1} + r_i x f_{i+1},  f_i = F_i + f_{i+1},  tau_i = z_{i-1} . n_i.
/// The armature is not included (it adds diag(armature) acc).
JointVector rne_at_rest(const ArmModel& arm, const LinkTerms& L, const JointVector& v, const JointVector& acc,
                        const Eigen::Vector3d& g_b);

}  // namespace amcgen
