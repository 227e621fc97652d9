#pragma once
// The L1 norm (peak-to-peak gain) of a stable system, as a certified bracket.
//
//   continuous:  ||G||_L1 = max_i sum_j ( int_0^inf |g_ij(t)| dt + |D_ij| ),
//                g(t) = C e^{At} B  (the impulse response without its D delta(t))
//   discrete:    ||G||_L1 = max_i sum_j sum_{k>=0} |h_ij[k]|,
//                h[0] = D, h[k] = C A^{k-1} B
//
// It is the gain induced by the L-infinity (l-infinity) signal norm with the max
// norm on vectors, sup ||y||_inf / ||u||_inf, and the norm in which L1-adaptive
// control states its small-gain condition ||G(s) C(s)||_L1 * L < 1.
// Reference: N. Hovakimyan, C. Cao, "L1 Adaptive Control Theory", SIAM 2010,
// sec. A.7.1 and Lemma A.7.1; M. A. Dahleh, I. J. Diaz-Bobillo, "Control of
// Uncertain Systems: A Linear Programming Approach", Prentice Hall 1995, ch. 3.
#include <vector>

#include "amcgen/numerics/state_space.h"

namespace amcgen {

/// Result of l1_norm.
struct L1Bracket {
  /// lower <= ||G||_L1 <= upper, and (upper - lower) <= rel_gap * lower when
  /// `converged`. lower = max_i row_lower[i], upper = max_i row_upper[i].
  double lower, upper;
  /// row_lower[i] <= sum_j ||g_ij||_1 + |D_ij| <= row_upper[i] for every output i
  /// (size p). Every row bracket is valid, but only rows that can attain the
  /// maximum are refined to the requested gap: a row whose upper bound is already
  /// below (1 + rel_gap) * lower is left as it is.
  std::vector<double> row_lower, row_upper;
  /// Length of the stretch integrated exactly before the tail bound takes over:
  /// seconds (continuous) or number of Markov parameters h[1..] summed (discrete).
  double horizon;
  /// Number of exact exponential steps taken: the march X_{k+1} = Phi X_k (one
  /// per step for all m columns) plus one matrix-vector step per bisection
  /// (continuous); the number of products A X_k (discrete).
  long steps;
  /// False when the requested gap was not reached: a work limit was hit (10^6
  /// march steps or 2 10^5 bisections, e.g. a spectral abscissa within ~1e-6
  /// ||A|| of zero), or rel_gap is below 4x the rounding allowance u (below).
  /// The bracket is still valid, only wider.
  bool converged = true;
};

/// The L1 norm (peak-to-peak gain) of the stable proper system G as a bracket
/// [lower, upper] with upper - lower <= rel_gap * lower.
///
/// Dimensions: G is p x m with n states; n = 0 (a static gain) gives
/// lower = upper = max_i sum_j |D_ij|; p = 0 gives 0.
///
/// Continuous method (cost about (n^2 m + 2 p n m) per step + n^2 per bisection):
///  0. Coordinates. g is invariant under z = R x. If mu(A) = lambda_max((A + A^T)/2)
///     > 0, the work is done for R A R^-1, R B, C R^-1 with R the best-scoring of
///     I, D^-1 (diagonal balancing in powers of 2, exact) and P^{1/2} D^-1 with
///     (D^-1 A D)^T P + P (D^-1 A D) = -I (then mu <= 0, ||e^{As}||_2 <= 1); the
///     score cond(R) e^{max(mu,0) H_big}, H_big = 1/(2 min|lambda|), is the factor
///     on the derivative bounds of step 2 at the longest expected step. This keeps
///     the bounds tight for non-normal A (companion forms, Jordan blocks).
///  1. Exact steps. Phi_l = e^{A H_l}, Psi_l = int_0^{H_l} e^{As} ds on a ladder of
///     step lengths H_l = H_0 2^(l - base), H_0 = 1/(2 ||A||_F): the base and finer
///     levels by the Taylor series Psi = H sum_k (AH)^k/(k+1)! (||AH||_F <= 1/2,
///     truncated below eps) and Phi = I + A Psi; coarser levels by doubling,
///     Phi_{2H} = Phi_H^2, Psi_{2H} = Psi_H + Phi_H Psi_H. The states
///     X_k = e^{A t_k} B propagate as X_{k+1} = Phi X_k, g(t_k) = C X_k, and the
///     exact integrals over a step are I_k = C Psi X_k.
///  2. Per entry and step [t_k, t_k + H] the integral of |g| is bracketed from
///     a = g(t_k), b = g(t_k + H), I = int g and rigorous derivative bounds
///       K2 >= sup |g''| = sup |C_i A^2 e^{As} x|, K3 >= sup |g'''|,
///       K2 = M min(||C_i A^2|| ||x||, ||C_i|| ||A^2 x||),
///       K3 = M min(||C_i A^3|| ||x||, ||C_i A|| ||A^2 x||),
///     with x = X_k e_j and M >= sup_{0<=s<=H} ||e^{As}||_2: M = e^{max(mu,0) H}
///     for the base and finer levels (mu = lambda_max((A + A^T)/2), the
///     logarithmic norm) and M_{2H} = min(e^{max(mu,0) 2H}, M_H max(1, ||Phi_H||_F)).
///     (a) Linear interpolant p: |g - p| <= K2 s (H - s)/2, so
///         |int|g| - int|p|| <= K2 H^3/12, and g has no zero when a, b have one
///         sign and min(|a|, |b|) > K2 H^2/8.
///     (b) Quadratic q with q(0) = a, q(H) = b, int q = I: g - q vanishes at 0, H
///         and (zero mean) at some xi inside, so by the interpolation remainder
///         |g - q| <= K3 |s (s - xi)(s - H)|/6 <= 2 K3 H^3/81 and
///         |int|g| - int|q|| <= K3 H^4/72; g has no zero when q has none on [0, H]
///         and min |q| > 2 K3 H^3/81.
///     Without a zero, int|g| = |I| exactly. Otherwise
///       lower = max(|I|, int|p| - K2 H^3/12, int|q| - K3 H^4/72),
///       upper = min(int|p| + K2 H^3/12, int|q| + K3 H^4/72)
///     (int|p|, int|q| exact for polynomials, through their roots).
///  3. Tail. For output row i, alpha = -max Re lambda(A)/2 and
///     (A + alpha I)^T W_i + W_i (A + alpha I) = -C_i^T C_i (Bartels-Stewart on
///     the complex Schur form), Cauchy-Schwarz gives
///       int_T^inf |C_i e^{At} x| dt <= sqrt(x^T W_i x / (2 alpha)),  x = X_T e_j.
///     This bound B(t) also satisfies B(t1) - B(t2) >= int_{t1}^{t2} |g| (dB/dt <=
///     -|g| by AM-GM): a longer horizon never loosens the tail's share. The march
///     stops when sum_j of the tails of every row is <= rel_gap lower / 5.
///  4. Step length: every 8 steps H is set to about 1/(2 w), w^2 = ||A^2 X||_F /
///     ||X||_F (the current time scale of the response; it falls as fast modes
///     decay), between H_0 and 2^20 H_0. The horizon is where the tail test passes
///     (checked at times predicted from the observed decay of the tail bound).
///  5. Refinement: uncertain steps are kept (state, a, b, I, K2, K3) and, once the
///     march is done and the attained lower bound known, bisected greedily,
///     largest gap first in the row of largest upper bound, using the ladder
///     levels below (one n x n matrix-vector product per bisection), until the
///     gap target holds. This puts work only next to zero crossings of g_ij. Each
///     half's bracket is intersected with [P.lo - other.hi, P.hi - other.lo] from
///     its parent P. Uncertain steps whose gaps sum to <= rel_gap lower / 20 per
///     row (against the lower bound attained so far) are not stored at all.
///  6. D contributes |D_ij| exactly.
/// Discrete method: h[k] = C X_k, X_{k+1} = A X_k summed exactly; tail by
/// sum_k |c A^k x| <= sqrt(x^T W x / (1 - rho^2)), (A/rho)^T W (A/rho) - W = -c^T c,
/// rho = max(sqrt(spectral radius), 1/2); stop when the tails are
/// <= rel_gap lower / 2.
///
/// Certification: every bound above is rigorous in exact arithmetic for the
/// computed Phi, Psi, W and transformed (A, B, C). Rounding is covered by an
/// outward relative allowance u = 4 n eps (N + n cond(R)) on both ends (N the
/// number of base-length steps H_0 marched, counting a doubled step as two: the
/// first-order forward-error growth of the recurrence and of the doublings; R the
/// change of coordinates); this is an estimate, not an interval enclosure.
/// Discrete: u = 4 n eps (k + n + 2) after k steps.
///
/// @param G stable proper system (continuous or discrete).
/// Thread-safe: scratch buffers are per thread (thread_local) and keep their
/// capacity between calls, so repeated calls do not allocate them again.
///
/// @param rel_gap requested relative width, > 0 (1e-6: ~1.5 ms for n = 12, 4 x 9).
/// @throws std::invalid_argument if G is malformed (check_state_space: dimensions,
///         non-finite entries) or rel_gap is not a finite number > 0.
/// @throws std::domain_error if G is not asymptotically stable (a pole with
///         Re >= 0, resp. |z| >= 1, is named); unstable systems are never integrated.
L1Bracket l1_norm(const StateSpace& G, double rel_gap = 1e-6);

}  // namespace amcgen
