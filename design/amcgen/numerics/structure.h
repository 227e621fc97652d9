#pragma once
// System structure at s = infinity and at the finite zeros: Markov parameters,
// relative degrees, the decoupling matrix, invariant (transmission) zeros, Laurent
// expansions at infinity, and the structural properness decision used by the
// L1-adaptive design of the paper (Sec. 3.2, eqs. (22)-(23)): is C(s) H_b^-1(s)
// (and C(s) F(s), F = H_b^-1 C_b (sI - A_bc)^-1) proper / strictly proper?
//
// Properness is decided from the Laurent coefficients of the product, never by
// realising or integrating an improper factor.
//
// Round-off model used throughout ("magnitude bounds"). A computed Markov
// parameter fl(C A^{k-1} B) differs from the exact one entrywise by at most
// gamma_k * (|C| |A|^{k-1} |B|), |.| taken entrywise, with
// gamma_k ~ k * (n + 1) * eps (k products of inner dimension n, plus rounding of the
// data). An entry is declared structurally zero when it is below that bound. The
// bound is exactly 0 where sparsity makes the entry exactly 0, and it is invariant
// under diagonal scaling of states, inputs and outputs, so a small but genuine
// coupling (the hover model's 0.0015 yaw -> w) is not mistaken for round-off.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "amcgen/numerics/state_space.h"

namespace amcgen {

/// Markov parameters M_0 = D, M_k = C A^{k-1} B (k >= 1), k = 0 .. count-1; each p x m.
/// (Discrete systems: the impulse response samples.) Throws std::invalid_argument for
/// count < 0 or an inconsistent system.
std::vector<Eigen::MatrixXd> markov_parameters(const StateSpace& G, int count);

/// Relative degree of each output i: the smallest k >= 0 with row i of M_k nonzero, or
/// -1 if row i of M_k is zero for all k <= n (then, by Cayley-Hamilton, for all k: output
/// i is unaffected by every input). Entry (i, j) of M_k counts as nonzero when
///   |M_k(i,j)| > max( g_k (|C| |A|^{k-1} |B|)(i,j),  tol * s_{k,i} ),
/// g_k = 4 (k+1)(n+1) eps the round-off level (|D|(i,j) replaces the magnitude for k = 0),
/// s_{k,i} = ||C_i|| ||A||^{k-1} ||B|| (k >= 1) or ||D|| (k = 0), Frobenius norms. The
/// default tol <= 0 decides exact structure to round-off; tol > 0 additionally treats
/// couplings below tol relative to that scale as absent.
/// State feedback A - B K leaves the result unchanged (C_i (A - BK)^j B = C_i A^j B for
/// j < r_i). Reference: Isidori, Nonlinear Control Systems, Sec. 5.1 (linear case).
std::vector<int> relative_degrees(const StateSpace& G, double tol = -1);

/// Decoupling (interactor) matrix, p x m: row i is row i of M_{r_i}, i.e. D_i if r_i = 0,
/// else C_i A^{r_i - 1} B, with r = relative_degrees(G, tol).
/// Throws std::domain_error naming the outputs with r_i = -1.
Eigen::MatrixXd decoupling_matrix(const StateSpace& G, double tol = -1);

/// Invariant (transmission) zeros: the finite values z where the Rosenbrock system matrix
/// [A - zI, B; C, D] loses rank below its normal rank (the finite generalised eigenvalues of
/// the pencil ([A B; C D], [I 0; 0 0]) in the square regular case), with multiplicity.
/// Algorithm (all systems, square or not): Emami-Naeini & Van Dooren, "Computation of zeros
/// of linear multivariable systems", Automatica 18(4), 1982 — orthogonal row/column
/// compressions remove the infinite and the left/right Kronecker structure, first until D
/// has full row rank, then on the dual, leaving [A_f - zI, B_f; C_f, D_f] with D_f square
/// invertible; a last column compression of [C_f D_f] gives a regular n_f x n_f pencil whose
/// generalised eigenvalues (QZ, Eigen::GeneralizedEigenSolver) are the zeros. Square systems
/// are reduced too: their unreduced pencil may be singular (normal rank of G below m; QZ then
/// returns arbitrary values), and rounding may split an infinite zero of order r (relative
/// degree r) into eigenvalues as large as ~eps^(-1/r), which a |beta| threshold cannot
/// reliably tell from finite ones. Rank decisions: singular values > (n+p)(n+m) eps
/// ||[A B; C D]||_F. An eigenvalue of the final pencil is discarded as infinite when
/// |beta| <= 16 n_f eps ||B_f~||_F (cannot happen for exact data: B_f~ is then nonsingular),
/// or when |z| > ||[A B; C D]||_F / sqrt(eps): in badly conditioned coordinates a rank
/// decision of the reduction can miss an infinite zero by a few ulps, which then surfaces as
/// |z| ~ 1e11..1e14 (seen in seeded stress tests); a genuine zero that large needs D to be
/// singular to ~sqrt(eps) and is not resolved by the data in double precision anyway.
/// A static gain (n = 0) has no finite zeros. Uncontrollable / unobservable modes are
/// invariant zeros (decoupling zeros) and are returned.
Eigen::VectorXcd transmission_zeros(const StateSpace& G);

/// True if every invariant zero z satisfies Re z < -delta (continuous) or |z| < 1 - delta
/// (discrete), delta = 16 (n+1) eps ||[A B; C D]||_F (zeros on the boundary, to round-off,
/// are not minimum phase). A system without finite zeros is minimum phase.
bool is_minimum_phase(const StateSpace& G);

/// Laurent expansion at s = infinity: G(s) = sum_{k>=0} coeffs[k] * s^{top - k}.
struct LaurentSeries {
  int top;
  std::vector<Eigen::MatrixXd> coeffs;
};

/// Expansion of a proper system: top = 0, coeffs = markov_parameters(G, terms).
LaurentSeries laurent_series(const StateSpace& G, int terms);

/// Expansion of H^-1(s) for square H (m x m) with nonsingular decoupling matrix Dec and
/// vector relative degree r. With R(s) = diag(s^{r_i}),
///   R H = Dec + sum_{k>=1} E_k s^-k,   E_k row i = C_i A^{r_i - 1 + k} B,
/// so H^-1 = (R H)^-1 R, (R H)^-1 = sum_k F_k s^-k with F_0 = Dec^-1,
/// F_k = -Dec^-1 sum_{l=1..k} E_l F_{k-l}; column j of F_k multiplies s^{r_j - k}. Returned
/// with top = max_i r_i; coeffs[t](:, j) = F_{t - top + r_j}(:, j) (zero where the index is < 0).
/// Throws std::invalid_argument for terms < 0; std::domain_error when H is not square, an
/// output has r_i = -1, or Dec is singular (sigma_min / sigma_max of the row- and
/// column-equilibrated Dec <= 8 m eps; the message gives r, Dec and that ratio).
/// Reference: Falb & Wolovich (1967) decoupling; the interactor of Wolovich & Falb (1976).
LaurentSeries inverse_laurent_series(const StateSpace& H, int terms);

/// Product of expansions: top = L.top + R.top, coeffs[t] = sum_{a+b=t} L_a R_b, t < terms.
/// Throws std::invalid_argument when terms < 0, terms exceeds the coefficients available in
/// L or R, or the inner dimensions differ.
LaurentSeries multiply(const LaurentSeries& L, const LaurentSeries& R, int terms);

/// Highest power of s with a nonzero coefficient in each row, INT_MIN for a row that is zero
/// in all terms. An entry counts as nonzero when its magnitude exceeds tol (absolute, in the
/// series' own units) if tol >= 0; by default tol = 8 * terms * eps * (largest entry of any
/// coefficient). The default suits series whose terms have comparable size; decisions about
/// products that cancel to round-off are made by filter_inverse_product_properness, which
/// carries a rigorous per-entry round-off bound instead.
std::vector<int> row_degrees(const LaurentSeries& L, double tol = -1);

/// Result of the structural properness decision.
struct Properness {
  bool proper;                  ///< every row of the product has degree <= 0
  bool strictly_proper;         ///< every row has degree < 0
  std::vector<int> row_degree;  ///< per row: degree in s of row i of C H^-1 W (INT_MIN: row is 0)
  std::string why;              ///< one plain-English line per row
};

/// Decides whether P(s) = C(s) H^-1(s) W(s) is proper / strictly proper, where
/// C(s) = diag(c_i(s)) with c_i of exact relative degree rho_i >= 0 (c_i ~ s^-rho_i at
/// infinity), H square m x m with nonsingular decoupling matrix, W proper with m outputs
/// (pass static_gain(I) for C H^-1). Row i of P has degree deg_i(H^-1 W) - rho_i.
/// deg_i(H^-1 W) is read from the first K = max r + 2 + n_H + n_W Laurent coefficients:
/// row i of H^-1 W = (polynomial of degree <= max r) + (strictly proper part with a
/// realisation of order <= n_H + n_W: (R H)^-1 has an n_H-state realisation
/// (A - B Dec^-1 C~, C~ rows C_i A^{r_i}) and W adds n_W), and a strictly proper rational
/// row whose first n_H + n_W Markov parameters vanish is zero (Cayley-Hamilton); one spare
/// term is taken. Nonzero is decided against a first-order round-off bound carried with
/// every coefficient (magnitudes |Dec^-1|, |E_l|, |C||A|^k|B|, propagated through the
/// recursion and the product), scaled by 4 (n_H + n_W + m + 1)(K + 1) eps, so coefficients
/// that cancel to round-off (e.g. W = H) are recognised as zero.
/// Limitation: when the product cancels across widely separated frequency scales (zeros of H
/// far above its poles, badly conditioned coordinates), a coefficient can be below its own
/// round-off bound although it is not zero, and is then reported as zero. A seeded stress
/// test (W = H, random normal forms with <= 5 channels and relative degrees <= 4 in dense
/// coordinates) hit this in 5 of 2000 cases, all with cond(Dec) ~ 1e3..6e3 and H^-1
/// coefficients up to 1e17, where the series arithmetic had lost the identity coefficient of
/// H^-1 H to errors of 1e-3..1e-2: no decision from the series is trustworthy there.
/// row_names (empty, or one per row of P = input of H) label the rows in `why`.
/// Throws std::invalid_argument for mismatched sizes / sample times or rho_i < 0, and the
/// std::domain_error of inverse_laurent_series.
Properness filter_inverse_product_properness(const std::vector<int>& rho, const StateSpace& H,
                                             const StateSpace& W,
                                             const std::vector<std::string>& row_names = {});

}  // namespace amcgen
