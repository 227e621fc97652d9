#pragma once
// H-infinity and L-infinity norms of state-space systems, and fast frequency
// evaluation of sigma_max(G(jw)).
//
//   ||G||_inf = sup_w sigma_max(G(jw))              (continuous, Ts == 0)
//   ||G||_inf = sup_{|theta| <= pi} sigma_max(G(e^{j theta}))  (discrete, theta = w Ts)
//
// The norm is computed by the level-set iteration of Bruinsma and Steinbuch
// (1990) on the Hamiltonian H(gamma), whose imaginary eigenvalues j w are
// exactly the frequencies where gamma is a singular value of G(jw)
// (Boyd, Balakrishnan and Kabamba, 1989). Discrete systems are first mapped to
// continuous time by the Cayley transform z = (1 + s) / (1 - s), which maps the
// unit circle onto the imaginary axis and so preserves the L-infinity norm.
#include <Eigen/Dense>
#include <complex>

#include "amcgen/numerics/state_space.h"

namespace amcgen {

/// Result of linf_norm / hinf_norm.
struct HinfNorm {
  /// The norm, reported as `lower`: an attained value sigma_max(G(j omega)).
  double value;
  /// Frequency in rad/s where `value` is attained: 0 for DC; +infinity when the
  /// supremum is approached only as w -> infinity (then value = sigma_max(D));
  /// for discrete systems in [0, pi / Ts].
  double omega;
  /// Certified bracket lower <= ||G|| <= upper. lower is an attained
  /// sigma_max; upper <= lower * (1 + rel_tol) is a level at which the
  /// Hamiltonian has no imaginary eigenvalues; upper = lower when the norm is
  /// exact (a system with no states, or B = 0 or C = 0); upper = +infinity if
  /// the iteration limit (60) was hit (never observed).
  double lower, upper;
  /// Number of Hamiltonian eigenvalue problems solved.
  int iterations;
};

/// Evaluates G(jw) (continuous) or G(e^{jw Ts}) (discrete) in O(n^2 m + n m p)
/// per frequency. The constructor reduces A to upper Hessenberg form once,
///   A = Q T Q^T,  G(s) = (C Q) (s I - T)^-1 (Q^T B) + D   (O(n^3)),
/// and every evaluation then solves the Hessenberg system (s I - T) X = Q^T B by
/// Gaussian elimination with adjacent-row partial pivoting (n^2/2 complex
/// multiply-adds plus n^2 m / 2 for the back substitution). Work arrays are
/// allocated once, so evaluations do not allocate (the p x m SVD is
/// preallocated too). Not thread-safe: use one evaluator per thread.
/// Reference: G. H. Golub, S. Nash, C. Van Loan, "A Hessenberg-Schur method for
/// the problem AX + XB = C", IEEE TAC 24 (1979) (Hessenberg frequency response);
/// A. J. Laub, "Efficient multivariable frequency response computations",
/// IEEE TAC 26 (1981).
class FrequencyEvaluator {
 public:
  /// Throws std::invalid_argument if G is malformed (check_state_space).
  explicit FrequencyEvaluator(const StateSpace& G);

  /// G at the complex point s (continuous) or z (discrete), p x m. The reference
  /// stays valid until the next call. Throws std::domain_error if s is a pole
  /// (a zero pivot in the Hessenberg elimination).
  const Eigen::MatrixXcd& evaluate(std::complex<double> s);
  /// G(jw) (continuous) or G(e^{jw Ts}) (discrete); w = +infinity gives D (continuous).
  const Eigen::MatrixXcd& response(double omega);
  /// sigma_max of response(omega). Throws std::domain_error at a pole.
  double sigma_max(double omega);

  Eigen::Index states() const { return T_.rows(); }
  bool discrete() const { return Ts_ > 0.0; }

 private:
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> T_;  // Hessenberg
  Eigen::MatrixXd Bq_, Cq_, D_;
  double Ts_;
  // Work arrays (row-major so that row operations of the elimination are contiguous).
  Eigen::Matrix<std::complex<double>, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M_, X_;
  Eigen::MatrixXcd G_;
  // sigma_max^2 = lambda_max of the smaller Gram matrix G^H G or G G^H:
  // relative error ~ k eps in lambda, k eps / 2 in sigma_max, at a fraction of
  // the cost of an SVD (only the small singular values would suffer).
  Eigen::MatrixXcd gram_;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> gram_eig_;
};

/// sigma_max(G(jw)) (continuous) or sigma_max(G(e^{jw Ts})) (discrete) at one
/// frequency w in rad/s; w = +infinity gives sigma_max(D) for continuous systems.
/// O(n^3) (it builds a FrequencyEvaluator); for many frequencies build one
/// FrequencyEvaluator and call its sigma_max. Throws std::domain_error at a pole.
double sigma_max_at(const StateSpace& G, double omega);

/// L-infinity norm sup_w sigma_max(G(jw)) of a system with no poles on the
/// imaginary axis (continuous) or on the unit circle (discrete); G may be
/// unstable. Dimensions: A n x n, B n x m, C p x n, D p x m; n = 0 allowed.
///
/// Algorithm (Bruinsma and Steinbuch 1990): the state coordinates are first
/// balanced by exact powers of two. gamma_lb starts as the largest of
/// sigma_max(G(0)), sigma_max(D), sigma_max(G(j w_p)) at the frequencies of the
/// 16 least damped poles and on a 24-point log grid spanning the pole
/// magnitudes, refined by a golden-section search around the best point (these
/// O(n^2) evaluations only raise the lower bound; a good start usually leaves a
/// single certifying Hamiltonian test). Then, with gamma = gamma_lb (1 + rel_tol),
///   R = gamma^2 I - D^T D,  S = gamma^2 I - D D^T,  F = A + B R^-1 D^T C,
///   H(gamma) = [ F,                   gamma B R^-1 B^T ]
///              [ -gamma C^T S^-1 C,   -F^T             ]   (2n x 2n),
/// and j w is an eigenvalue of H(gamma) iff gamma is a singular value of G(jw).
/// The imaginary eigenvalues w_1 < ... < w_k bound the intervals where
/// sigma_max > gamma; sigma_max at their midpoints (then a golden-section
/// search inside the best interval, as in Benner and Mitchell 2018) gives the
/// next gamma_lb. The iteration stops when no midpoint exceeds gamma, which
/// certifies ||G|| <= gamma = upper. Eigenvalues are taken as imaginary when
/// |Re lambda| <= 1e-8 ||H||_1 (generous: an extra point only subdivides an
/// interval); as a guard against a crossing pair pushed off the axis by
/// rounding, sigma_max is also evaluated at Im lambda of every eigenvalue with
/// |Re lambda| <= 1e-3 |lambda|. Convergence is quadratic (Boyd and
/// Balakrishnan 1990). The eigenvalues of H come from a Hessenberg reduction
/// and an eigenvalue-only Francis double-shift QR (no Schur vectors, active
/// window only). Cost: O(n^3) per iteration, usually 1-2 iterations.
///
/// Discrete systems (Ts > 0) are mapped by z = (1 + s) / (1 - s):
///   A_c = (I + A)^-1 (A - I), B_c = sqrt2 (I + A)^-1 B, C_c = sqrt2 C (I + A)^-1,
///   D_c = D - C (I + A)^-1 B,
/// with G_c(j w_c) = G(e^{j theta}), theta = 2 atan(w_c); the returned omega is
/// theta / Ts in [0, pi / Ts].
///
/// Throws std::invalid_argument if G is malformed or rel_tol is not in
/// [1e-14, 1); std::domain_error naming the pole if A (balanced) has an
/// eigenvalue with |Re lambda| <= tol (continuous) or ||lambda| - 1| <= tol
/// (discrete), tol = 100 eps max(1, ||A||_1) (the eigenvalues' backward error;
/// uncontrollable or unobservable axis modes count too: the realisation is
/// checked, not the transfer function); std::runtime_error if an eigenvalue
/// problem does not converge.
/// References: N. A. Bruinsma, M. Steinbuch, "A fast algorithm to compute the
/// H-infinity-norm of a transfer function matrix", Systems & Control Letters 14
/// (1990) 287-293; S. Boyd, V. Balakrishnan, P. Kabamba, "A bisection method for
/// computing the H-infinity norm of a transfer matrix and related problems",
/// Math. Control Signals Systems 2 (1989) 207-219; P. Benner, T. Mitchell,
/// "Faster and more accurate computation of the H-infinity norm via
/// optimization", SIAM J. Sci. Comput. 40 (2018) A3609-A3635.
HinfNorm linf_norm(const StateSpace& G, double rel_tol = 1e-10);

/// H-infinity norm: as linf_norm, but first requires G asymptotically stable
/// (Re lambda < 0, or |lambda| < 1 when discrete); throws std::domain_error naming
/// the unstable pole otherwise.
HinfNorm hinf_norm(const StateSpace& G, double rel_tol = 1e-10);

}  // namespace amcgen
