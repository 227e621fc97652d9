#pragma once
// Continuous-to-discrete conversion of state-space systems and the matrix
// exponential it rests on.
//
//   zero-order hold:  Ad = e^{A Ts},  Bd = int_0^Ts e^{A t} dt B,  Cd = C, Dd = D
//   Tustin:           s = alpha (z - 1) / (z + 1),  alpha = 2 / Ts, or
//                     alpha = omega_p / tan(omega_p Ts / 2) when pre-warped at omega_p
#include <Eigen/Dense>

#include "amcgen/numerics/state_space.h"

namespace amcgen {

/// Matrix exponential e^M of a square matrix M (n x n, n >= 0).
///
/// Scaling and squaring with the diagonal Pade approximants r_m, m in
/// {3, 5, 7, 9, 13} and their backward-error bounds theta_m (Higham 2005): the
/// smallest m with d <= theta_m is used directly; otherwise M is scaled by 2^-s so
/// that d / 2^s <= theta_13 and r_13 is squared s times. Following Al-Mohy & Higham
/// (2009, Algorithm 5.1), d is max(||M^k||_1^{1/k}) over a pair of even powers
/// rather than ||M||_1, with the ell safeguard on the leading Pade error term: for
/// non-normal M this avoids the overscaling (too many squarings, lost accuracy) of
/// the 2005 algorithm. The backward error is at most unit roundoff u: the result is
/// e^{M + E} with ||E||_1 <= u ||M||_1 up to the rounding of the evaluation itself.
/// Own implementation; the unit test uses Eigen's unsupported MatrixFunctions
/// (also Higham 2005) as an independent oracle.
///
/// References: N. J. Higham, "The scaling and squaring method for the matrix
/// exponential revisited", SIAM J. Matrix Anal. Appl. 26(4):1179-1193, 2005
/// (Pade coefficients, theta_m in Table 2.3); A. H. Al-Mohy and N. J. Higham,
/// "A new scaling and squaring algorithm for the matrix exponential", SIAM J. Matrix
/// Anal. Appl. 31(3):970-989, 2009.
///
/// @throws std::invalid_argument if M is not square or has a non-finite entry.
Eigen::MatrixXd expm(const Eigen::MatrixXd& M);

/// Zero-order-hold discretisation of a continuous system G with sample time Ts:
///
///   [Ad Bd; 0 I] = expm([A B; 0 0] Ts)   ((n+m) x (n+m), Van Loan's block form),
///   Cd = C, Dd = D, result Ts = Ts.
///
/// Exact for inputs that are constant over each sample interval; the poles map
/// as z = e^{lambda Ts}.
///
/// @throws std::invalid_argument if G is malformed, already discrete (G.Ts > 0),
///         or Ts is not a finite positive number.
StateSpace c2d_zoh(const StateSpace& G, double Ts);

/// Tustin (bilinear) discretisation with optional frequency pre-warping.
///
/// Substitutes s = alpha (z - 1)/(z + 1) with alpha = 2/Ts (prewarp_omega = 0) or
/// alpha = omega_p / tan(omega_p Ts / 2), so that Gd(e^{j omega_p Ts}) = G(j omega_p)
/// exactly. With M = (alpha I - A)^{-1} the realisation is
///
///   Ad = (alpha I + A) M = 2 alpha M - I,   Bd = 2 M B,
///   Cd = alpha C M,                         Dd = D + C M B,
///
/// the scaling of SciPy's cont2discrete(method='bilinear') (for alpha = 2/Ts it
/// makes Bd ~ Ts B and Cd ~ C, so the discrete state approximates x). Poles map
/// as z = (alpha + lambda)/(alpha - lambda); the left half plane goes to the unit
/// disc, so stability is preserved, and the DC gain is preserved (z = 1 <-> s = 0).
///
/// @throws std::invalid_argument if G is malformed or discrete, Ts is not finite
///         positive, prewarp_omega is negative or non-finite, or
///         prewarp_omega Ts / 2 >= pi/2 (beyond the Nyquist frequency).
/// @throws std::domain_error if alpha I - A is singular (A has the eigenvalue alpha,
///         which the map sends to z = infinity).
StateSpace c2d_tustin(const StateSpace& G, double Ts, double prewarp_omega = 0.0);

}  // namespace amcgen
