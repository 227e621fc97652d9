#pragma once
// The design-time half of the sampled adaptive controller (paper Sec. 3.2, Fig. 4): its
// discretisation into the per-step law of control/adaptive_controller.h, and the analyses of that
// sampled law (stability at the rate, the largest stable Gamma, the time-delay margin).
//
// The adaptive law uses the newest error (mu_hat[k] from eta_tilde[k]): its linearised error
// dynamics are  [e; m][k+1] = [[Phi - Ts Gamma G_mu P, G_mu], [-Ts Gamma P, I]] [e; m][k],
// whose spectral radius decides stability at the rate (adaptation_spectral_radius).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "amcgen/control/adaptive_controller.h"
#include "amcgen/numerics/state_space.h"

namespace amcgen {

/// Discretises the continuous design at Ts: Phi, [G_u, G_mu] the exact ZOH of (A_bc, [B_bc, I]), and
/// (C K_des)_d, (C F)_d the ZOH of the proper continuous systems CK and CF. Throws std::invalid_argument
/// for Ts <= 0, mismatched sizes, sizes beyond the law's capacities (adaptive_controller.h) or an
/// unknown output name.
AdaptiveLaw make_adaptive_law(const Eigen::MatrixXd& K, const Eigen::MatrixXd& A_bc, const Eigen::MatrixXd& B_bc,
                              const Eigen::MatrixXd& P, double Gamma, double M, double epsilon_mu,
                              const StateSpace& CK, const StateSpace& CF, const std::vector<std::string>& outputs,
                              double Ts, OuterLoopGains outer = {});

/// A filter of the law as a discrete StateSpace with sample time Ts (for analyses and reports).
StateSpace filter_state_space(const DiscreteFilter<kMaxOutputs>& f, double Ts);
StateSpace filter_state_space(const DiscreteFilter<kMaxEta>& f, double Ts);

/// Spectral radius of the linearised discrete error dynamics above for a given Gamma.
double adaptation_spectral_radius(const AdaptiveLaw& law, double Gamma);
/// The largest Gamma with spectral radius < 1 (bisection to 1e-6 relative; +inf if none up to 1e12).
double adaptation_gamma_max(const AdaptiveLaw& law);
/// The same error dynamics with explicit Euler for both (16) and (18) (the naive discretisation),
/// for the refusal check.
double euler_spectral_radius(const Eigen::MatrixXd& A_bc, const Eigen::MatrixXd& P, double Gamma, double Ts);

/// Time-delay margin (s) of the sampled adaptive loop broken at the plant input: plant (A_b, B_b)
/// discretised by ZOH at Ts, the controller linearised (projection inactive, zeta_d = 0). Each input
/// channel i is opened with the others closed, l_i = L_ii - L_io (I + L_oo)^-1 L_oi with L the
/// loop transfer, and tau_i = PM_i / w_c at every gain crossover of l_i (the smallest counts);
/// the result is min_i tau_i (+inf when none crosses). The closed loop must be stable without delay.
/// Crossovers are found on a log grid of 4000 points from 1e-3 rad/s to Nyquist and refined by
/// bisection to 1e-10 relative.
double time_delay_margin(const AdaptiveLaw& law, const Eigen::MatrixXd& A_b, const Eigen::MatrixXd& B_b);

}  // namespace amcgen
