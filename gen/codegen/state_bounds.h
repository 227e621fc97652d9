#pragma once
// The declared ranges of the controller's states (controller_program.h), computed from the design:
// the analytic bounds that the Q formats (formats.h) and the rounding bounds rest on, one set of numbers.
//
//   mu_hat    |mu_hat_i| <= |mu_hat|_2 <= M: the radial clip of eq. (18) ends every step.
//   x_ck, x_cf, eta_hat: the filters (C K_des)_d (driven by zeta_d), (C F)_d (driven by mu_hat) and
//             the predictor (16) (driven by u_ad, mu_hat and, through its error feedback, eta) are one
//             stable discrete system,
//               [x_ck; x_cf; eta_hat]' = [[A_k, 0, 0], [0, A_f, 0], [G_u C_k, -G_u C_f, Phi]] [...]
//                                        + [[B_k, 0, 0], [0, B_f, 0], [G_u D_k, G_mu - G_u D_f, G_eta]]
//                                          [zeta_d; mu_hat; eta],
//             started from x_ck = x_cf = 0 and eta_hat = eta (the first measurement), paused when a step
//             is refused and restarted when the mode is switched on again; each state's bound is its
//             worst-case peak (wcpg.h) for |zeta_d,i| <= zeta_max,i, |mu_hat_i| <= M, |eta_j| <= eta_max,j.
//   integral  the joint PID's integral has no bound (the reference integrates without anti-windup).
//             The declared bound is the integral beyond which K_i integral alone saturates the output,
//             whatever the other terms: |K_i| I_max = tau_max + |K_p| e_max + |K_d| edot_max. Beyond
//             it the torque is saturated anyway; fixed32 represents up to twice I_max (the guard bit),
//             then saturates the integral: the torque stays saturated, only the unwinding after a
//             windup beyond 2 I_max is shorter than the reference's.
#include <vector>

#include "codegen/design_data.h"
#include "codegen/wcpg.h"

namespace amcgen::codegen {

struct AdaptiveStateBounds {
  std::vector<double> x_ck, x_cf, eta_hat;  ///< per state, sup |x_i|
  PeakBound peak;                           ///< of the combined system, in the order x_ck, x_cf, eta_hat
};

/// The bounds above for zeta_max (one per output) and eta_max (9 entries). Throws std::invalid_argument
/// when the dimensions disagree with the design or the combined system is not stable (wcpg.h).
AdaptiveStateBounds adaptive_state_bounds(const DesignData& d, const std::vector<double>& zeta_max,
                                          const std::vector<double>& eta_max);

/// I_max of joint i for |e| <= e_max and |qd_d - qd| <= edot_max. A joint without integral action
/// (K_i = 0) gets e_max: its integral reaches no output, and 1 s of the largest error is stored exactly.
double pid_integral_bound(const DesignData& d, std::size_t joint, double e_max, double edot_max);

}  // namespace amcgen::codegen
