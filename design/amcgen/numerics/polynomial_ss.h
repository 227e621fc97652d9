#pragma once
// Transfer matrices that may be improper: a strictly proper state-space part plus a matrix
// polynomial,
//   G(s) = C (sI - A)^-1 B + sum_k P_k s^k.
// This is the algebra that lets the L1 conditions (23) and the control law (22) be built
// exactly: C(s) H_b^-1(s) and C(s) F(s) with F = H_b^-1 C_b (sI - A_bc)^-1 are products of an
// improper inverse with proper factors, and their polynomial parts cancel structurally. Each
// product is formed exactly with
//   C (sI - A)^-1 B s^k = C A^k (sI - A)^-1 B + sum_{l<k} C A^l B s^(k-1-l),
// and only at the end is the result required to be proper (or strictly proper); a surviving
// polynomial coefficient is reported, never integrated. Continuous time only.
#include <string>
#include <vector>

#include "amcgen/numerics/state_space.h"

namespace amcgen {

struct PolynomialSS {
  StateSpace sp;                     ///< strictly proper part (D = 0)
  std::vector<Eigen::MatrixXd> poly; ///< P_0, P_1, ...; at least P_0
  std::vector<double> scale;         ///< per P_k: the sum of the norms of the terms that formed it
  Eigen::Index rows() const { return sp.outputs(); }
  Eigen::Index cols() const { return sp.inputs(); }
};

PolynomialSS to_polynomial(const StateSpace& G);
PolynomialSS multiply(const PolynomialSS& L, const PolynomialSS& R);
PolynomialSS add(const PolynomialSS& L, const PolynomialSS& R, double sign = 1.0);

/// H^-1(s) of a square, strictly proper H with a nonsingular decoupling matrix (vector relative
/// degree r), realised on the zero dynamics (Isidori, Nonlinear Control Systems, Sec. 5.1): with
/// xi = [y_i, s y_i, ..., s^(r_i-1) y_i] and eta = N x (N B = 0, N orthogonal to the xi rows
/// that B does not reach), eta' = Q eta + P xi and u = Dec^-1 (s^r y - C* x), C*_i = C_i A^r_i.
/// The state matrix Q has exactly the transmission zeros as eigenvalues (n - sum r of them).
/// Throws std::domain_error naming the reason (not square, D != 0, an output no input reaches,
/// a singular decoupling matrix).
PolynomialSS inverse(const StateSpace& H);

struct ProperResult {
  StateSpace sys;            ///< the proper realisation (D = P_0)
  bool proper = false;       ///< every P_k, k >= 1, negligible
  bool strictly_proper = false;
  int degree = 0;            ///< highest k with P_k not negligible
  double largest_dropped = 0.0;  ///< the largest |P_k| entry treated as zero
};

/// Drops the polynomial coefficients k >= 1 that are negligible: |P_k| <= tol * scale_k, with
/// scale_k the norm of the terms that were added to form P_k (their cancellation leaves round-off
/// only), tol = 1e3 * eps by default; reports the degree that remains otherwise. The returned sys
/// is then minimal (minimal_realisation) when minimal is true.
ProperResult to_proper(const PolynomialSS& G, bool minimal = true, double tol = -1.0);

/// Evaluates G(s) (for tests and plots).
Eigen::MatrixXcd evaluate(const PolynomialSS& G, std::complex<double> s);

}  // namespace amcgen
