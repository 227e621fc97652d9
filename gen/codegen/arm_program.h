#pragma once
// The arm's half of the generated step (controller_program.h, step 4): the impedance law of
// eqs. (38)-(39) in the bounded form of control/impedance.h, and the joint PID.
#include "codegen/builder.h"
#include "codegen/design_data.h"

namespace amcgen::codegen {

struct ArmLawInputs {
  V3 q, qd;                // measured joints
  V3 p_d, pd_d, pdd_d;     // body-frame end-effector reference (after the drift compensation)
  V3 g_b;                  // gravity in the body frame, R_nb(Phi)^T [0 0 g]
};

struct ArmLawOut {
  V3 tau;        ///< joint torques before saturation
  Val damped;    ///< flag: J^# is damped (manipulability below w0)
};

/// Eq. (38) evaluated as
///   tau = M a + C_m x + g_m + J^T (K_D (pd_d - J qd) + K_P (p_d - p_e)) - k_stop (q - q_lim),
///   x = J^# pd_d, a = J^# (pdd_d - Jdot x),
/// with M a + C_m x + g_m from two Newton-Euler passes with the base at rest (the polarisation of the
/// velocity-product term, control/impedance.h), M including the armature, and the damped least-squares
///   J^# = J^-1 (cofactors)                                      where w = |det J| >= w0,
///   J^# = J^T (J J^T + lambda^2 I)^-1, lambda^2 = lambda_max^2 (1 - (w / w0)^2)   below,
/// (Nakamura & Hanafusa 1986; equal to V diag(s / (s^2 + lambda^2)) U^T of the reference's SVD).
ArmLawOut impedance_law(Builder& b, const DesignData& d, const ArmLawInputs& in);

/// The joint PID of Sec. 3.4.2: tau = K_p e + K_i integral + K_d (qd_d - qd), e = q_d - q, integral' = integral + e Ts
/// (the integral state is declared here; its next value is returned in `integral_next`).
struct PidOut {
  V3 tau, integral, integral_next;
};
PidOut joint_pid(Builder& b, const DesignData& d, const V3& q, const V3& qd, const V3& q_d, const V3& qd_d);

}  // namespace amcgen::codegen
