#pragma once
// Disk margins at the plant input of a loop closed by a static gain (u = -K y).
//
// A disk margin is the largest disk D(alpha, sigma) of complex multiplicative
// perturbations f (u -> f u, one f per plant input) that the loop tolerates:
//
//   D(alpha, sigma) = { (1 + (1 - sigma)/2 delta) / (1 - (1 + sigma)/2 delta) : |delta| < alpha }.
//
// The skew sigma places the disk: sigma = 0 is the balanced disk (gain interval
// symmetric in dB), sigma = 1 the disk centred on the Nyquist point test of
// |S| (gain margin [1/(1+alpha), 1/(1-alpha)]), sigma = -1 the one of |T|.
// With S = (I + L)^-1 the input sensitivity of L = K P and the closed loop stable,
//
//   stable for all Delta = diag(f_i), f_i in D(alpha, sigma)
//     <=>  alpha < alpha_max = 1 / sup_w mu_Delta( S(jw) + (sigma - 1)/2 I ),
//
// the structured singular value mu taken over diagonal complex Delta (multiloop) or
// over a single channel (loop-at-a-time: loop i perturbed, the others closed, which
// leaves the scalar S_ii(jw) + (sigma - 1)/2).
// Reference: P. Seiler, A. Packard, P. Gahinet, "An Introduction to Disk Margins",
// IEEE Control Systems Magazine 40(5), 2020 (the disk D(alpha, sigma), its SISO and
// multiloop margins);
// J. D. Blight, R. L. Dailey, D. Gangsaas, "Practical control law design for aircraft
// using multivariable techniques", Int. J. Control 59(1), 1994.
#include <Eigen/Dense>
#include <vector>

#include "amcgen/numerics/state_space.h"

namespace amcgen {

/// One disk margin and what it implies for pure gain and pure phase perturbations.
struct DiskMargin {
  double alpha;        ///< disk size: stable for every f in D(alpha, sigma) (0 if the loop is unstable)
  double gain_db;      ///< upper gain margin 20 log10(g_max); +inf when the disk reaches infinity
  double gain_db_low;  ///< lower gain margin 20 log10(g_min) (<= 0); -inf when the disk reaches 0
  double phase_deg;    ///< phase margin (degrees, in [0, 180]) of the disk's intersection with |f| = 1
  double omega;        ///< critical frequency in rad/s (0, +inf allowed); NaN when no frequency applies
};

/// Loop-at-a-time margins (one per plant input, in input order) and the multiloop margin.
struct DiskMarginReport {
  std::vector<DiskMargin> loop_at_a_time;
  DiskMargin multiloop;
  double sigma;  ///< the skew the margins were computed for
};

/// Gain interval and phase margin implied by the disk D(alpha, sigma), alpha in [0, inf].
///
///   f(delta) = (2 + (1 - sigma) delta) / (2 - (1 + sigma) delta) is increasing on real
///   delta, so the real gains in the disk are [f(-alpha), f(alpha)]:
///     g_min = (2 - alpha (1 - sigma)) / (2 + alpha (1 + sigma))   (-inf dB when <= 0 or
///             when alpha (1 + sigma) <= -2 puts the pole of f inside the disk),
///     g_max = (2 + alpha (1 - sigma)) / (2 - alpha (1 + sigma))   (+inf when alpha (1 + sigma) >= 2);
///   balanced (sigma = 0): g in [(2 - alpha)/(2 + alpha), (2 + alpha)/(2 - alpha)].
///   e^{j phi} is in the disk iff |f^-1(e^{j phi})|^2 = 4 (1 - cos phi) / ((1 + sigma^2) +
///   (1 - sigma^2) cos phi) < alpha^2, decreasing in cos phi, so
///     cos(phase) = (4 - alpha^2 (1 + sigma^2)) / (4 + alpha^2 (1 - sigma^2)),
///   180 deg when alpha |sigma| >= 2 (the whole unit circle is inside); balanced:
///   phase = 2 atan(alpha / 2). For a bounded disk this is Seiler et al.'s (2020)
///   cos(phase) = (1 + g_min g_max) / (g_min + g_max).
/// Within 16 eps (relative) of reaching the pole of f or f = 0 the disk is taken to reach it
/// (alpha itself is only known to rounding), so g_max = inf or g_min = 0 (-inf dB).
/// omega is returned as NaN.
/// Throws std::invalid_argument if alpha < 0 or NaN, or sigma is not finite.
DiskMargin disk_from_alpha(double alpha, double sigma);

/// Disk margins of the loop u = -K y around P (x' = A x + B u, y = C x + D u; p outputs,
/// m inputs), broken at the plant input: L(s) = K P(s) (m x m), S = (I + L)^-1.
///   loop_at_a_time[i].alpha = 1 / sup_w |S_ii(jw) + (sigma - 1)/2|,
///   multiloop.alpha         = 1 / sup_w mu_upper(S(jw) + (sigma - 1)/2 I)  (a lower bound on
///                             the true multiloop margin; exact for m <= 3),
/// with mu_upper the D-scaling bound of mu_diagonal_upper_bound(). The sup runs over
/// w in [0, inf] (continuous) or [0, pi/Ts] (discrete): w = 0, then a logarithmic grid from
/// 1/100 of the slowest to 100 times the fastest open- or closed-loop pole magnitude (up to
/// pi/Ts), 40 points a decade, plus one point at each closed-loop pole's damped frequency
/// |Im s| (s = log(z)/Ts) and resonance peak w_n sqrt(1 - 2 zeta^2) so that lightly damped
/// poles are seen, and w = inf. Each grid peak within a factor 2 of the largest is refined
/// by golden-section search between its neighbours (to 1e-9 in log w); so are w = 0 and
/// w = pi/Ts towards their neighbour, since mu(w) is even about them and may peak just
/// beside a kink there. Multiloop: grid points where sigma_max under the previous point's
/// D-scaling is already below half the best value so far skip the optimisation (they can
/// matter neither as the sup nor as a peak to refine).
/// The reported omega is where the sup is attained (0, inf or pi/Ts at an endpoint).
///
/// An unstable closed loop (A - B (I + K D)^-1 K C has an eigenvalue with Re >= 0, or |z| >= 1)
/// is reported, not thrown: every alpha is 0 (so gain_db = gain_db_low = 0 dB, phase 0) and
/// omega is NaN.
/// K: m x p. Throws std::invalid_argument on mismatched dimensions, non-finite K or sigma;
/// std::domain_error if I + K D is singular (the loop is ill-posed).
/// Cost per frequency: O(n^2 m) from a Hessenberg form of the closed loop computed once.
DiskMarginReport disk_margins(const StateSpace& P, const Eigen::MatrixXd& K, double sigma = 0.0);

/// alpha(w) curves for plots: at each given w, multiloop_alpha[k] = 1 / mu_upper(M(jw_k)) and
/// loop_alpha[i][k] = 1 / |M_ii(jw_k)| with M = S + (sigma - 1)/2 I (inf where M vanishes).
/// The margin is the minimum of a curve over all w. w may be 0 or +inf (continuous only).
/// For an unstable closed loop every entry is 0, as in disk_margins().
/// Throws std::invalid_argument for a negative, NaN or (discrete) infinite w, and as
/// disk_margins() does; std::domain_error if some w is a closed-loop pole.
struct DiskMarginCurve {
  std::vector<double> omega;
  std::vector<double> multiloop_alpha;
  std::vector<std::vector<double>> loop_alpha;  ///< loop_alpha[i][k]: loop i at omega[k]
};
DiskMarginCurve disk_margin_curve(const StateSpace& P, const Eigen::MatrixXd& K,
                                  const std::vector<double>& omega, double sigma = 0.0);

/// Upper bound on the structured singular value of a square complex M for
/// Delta = diag(delta_1, ..., delta_m), delta_i complex scalars:
///   mu(M) <= min_{D = diag(d_i) > 0} sigma_max(D M D^-1),
/// and rho(M) <= mu(M) <= sigma_max(M). The bound equals mu for m <= 3 (Packard & Doyle,
/// "The complex structured singular value", Automatica 29(1), 1993, 2S + F <= 3).
/// sigma_max(e^X M e^-X) is convex in the diagonal X (Sezginer & Overton, 1990), so the
/// minimisation over log d (d_1 = 1, others within e^{+-30}) has no spurious local minima:
/// it starts from the best of D = I, Osborne's Frobenius-norm balancing of M and the warm
/// start, then runs golden-section search (m = 2) or NLopt LN_BOBYQA (m >= 3). BOBYQA's
/// quadratic model stalls ~1e-6 above the minimum where the two largest singular values
/// coalesce (typical for real M, i.e. w = 0), so when they are within 1% at its point, Shor's
/// ellipsoid method with the subgradient sigma (|u_i|^2 - |v_i|^2) of the top singular pair
/// (u, v) polishes the result to ~1e-12 relative. The result never exceeds sigma_max(M).
/// If log_d is given (size m) it is used as a warm start, and receives the optimal log d
/// (log_d[0] = 0).
/// Throws std::invalid_argument if M is not square or empty.
double mu_diagonal_upper_bound(const Eigen::MatrixXcd& M, Eigen::VectorXd* log_d = nullptr);

}  // namespace amcgen
