#pragma once
// The design-time half of the sampled adaptive controller (paper Sec. 3.2, Fig. 4): its
// discretisation into the per-step law of control/adaptive_controller.h, and the analyses of that
// sampled law (stability at the rate, the largest stable Gamma, the time-delay margin).
//
// THE PREDICTOR (16) with error feedback k_sp >= 0 (1/s; k_sp = 0 is the paper's):
//   eta_hat' = A_bc eta_hat + B_bc u_ad + mu_hat - k_sp (eta_hat - eta)
//            = (A_bc - k_sp I) eta_hat + [B_bc, I, k_sp I] [u_ad; mu_hat; eta],
// sampled exactly with u_ad, mu_hat and eta held over the period: Phi = e^{A_k Ts} with A_k = A_bc - k_sp I,
// [G_u, G_mu, G_eta] = int_0^Ts e^{A_k s} ds [B_bc, I, k_sp I], so G_eta = k_sp G_mu. The reference system
// and conditions (23) do not involve the predictor; the Lyapunov argument of Sec. 3.2 holds with the same P,
// since A_k^T P + P A_k = -I - 2 k_sp P.
//
// THE ERROR DYNAMICS. The plant eta' = A_bc eta + B_bc u_ad + mu written alike,
// eta' = A_k eta + [B_bc, I, k_sp I] [u_ad; mu; eta], with mu constant and its k_sp eta input taken as held
// at eta[k] as the predictor holds it, gives for e = eta_hat - eta, m[k] = mu_hat[k-1] - mu and the law (18)
// with the projection inactive, mu_hat[k] = mu_hat[k-1] - Ts Gamma P e[k] (the newest error):
//   e[k+1] = Phi e[k] + G_mu (mu_hat[k] - mu) = (Phi - Ts Gamma G_mu P) e[k] + G_mu m[k],
//   m[k+1] = m[k] - Ts Gamma P e[k],
// i.e. [e; m][k+1] = [[Phi - Ts Gamma G_mu P, G_mu], [-Ts Gamma P, I]] [e; m][k], whose spectral radius
// decides stability at the rate (adaptation_spectral_radius). For k_sp = 0 this is exact (plant and
// predictor share the ZOH); for k_sp > 0 it leaves out the plant's motion within the period,
// k_sp int_0^Ts e^{A_k (Ts - s)} (eta(t_k + s) - eta[k]) ds = O(k_sp Ts^2 |eta'|), which couples the
// estimator to the plant: time_delay_margin and sim/contact_stability.h close that loop.
// Why k_sp: in continuous time the same loop is e'' + (k_sp I - A_bc) e' + Gamma P e = 0. With
// Gamma lambda(P) far above |A_bc| its modes oscillate at about sqrt(Gamma lambda_i(P)), and only
// k_sp / 2 + (what A_bc adds) damps them; without k_sp they are nearly undamped (zeta ~ 1e-4 in the default
// design at Gamma = 1000), and the weak coupling through the plant can tip them over (README, issue 13).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "amcgen/control/adaptive_controller.h"
#include "amcgen/numerics/state_space.h"

namespace amcgen {

/// Discretises the continuous design at Ts: Phi, [G_u, G_mu, G_eta] the exact ZOH of
/// (A_bc - k_sp I, [B_bc, I, k_sp I]) above (G_eta = k_sp G_mu: zero, and Phi, G_u, G_mu those of
/// (A_bc, [B_bc, I]) bit for bit, when k_sp = 0), and (C K_des)_d, (C F)_d the ZOH of the proper continuous
/// systems CK and CF. Throws std::invalid_argument for Ts <= 0, k_sp < 0 or not finite, mismatched sizes,
/// sizes beyond the law's capacities (adaptive_controller.h) or an unknown output name.
AdaptiveLaw make_adaptive_law(const Eigen::MatrixXd& K, const Eigen::MatrixXd& A_bc, const Eigen::MatrixXd& B_bc,
                              const Eigen::MatrixXd& P, double Gamma, double M, double epsilon_mu, double k_sp,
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
/// [e; m][k+1] = [[I + Ts (A_bc - k_sp I), Ts I], [-Ts Gamma P, I]] [e; m][k], for the refusal check.
double euler_spectral_radius(const Eigen::MatrixXd& A_bc, const Eigen::MatrixXd& P, double Gamma, double Ts,
                             double k_sp);

/// Time-delay margin (s) of the sampled adaptive loop broken at the plant input: plant (A_b, B_b)
/// discretised by ZOH at Ts, the controller linearised (projection inactive, zeta_d = 0; the predictor's
/// G_eta eta input included). Each input
/// channel i is opened with the others closed, l_i = L_ii - L_io (I + L_oo)^-1 L_oi with L the
/// loop transfer, and tau_i = PM_i / w_c at every gain crossover of l_i (the smallest counts);
/// the result is min_i tau_i (+inf when none crosses). The closed loop must be stable without delay.
/// Crossovers are found on a log grid of 4000 points from 1e-3 rad/s to Nyquist and refined by
/// bisection to 1e-10 relative.
double time_delay_margin(const AdaptiveLaw& law, const Eigen::MatrixXd& A_b, const Eigen::MatrixXd& B_b);

}  // namespace amcgen
