#pragma once
// Continuous and discrete algebraic Lyapunov equations by the Bartels-Stewart
// method on the real Schur form, with a condition estimate.
//
//   continuous:  A^T X + X A = -Q        (paper eq. (21): A_bc^T P_bc + P_bc A_bc = -I)
//   discrete:    A^T X A - X = -Q
//
// Dimensions: A n x n, Q n x n symmetric, X n x n symmetric. n may be 0.
//
// Stability is NOT required: the equation has a unique solution whenever no
// two eigenvalues of A satisfy lambda_i + lambda_j = 0 (continuous) or
// lambda_i * lambda_j = 1 (discrete). When Q > 0, the solution X is positive
// definite if and only if A is stable (Re lambda < 0, resp. |lambda| < 1);
// callers that need X > 0 as a stability certificate must check that themselves.
//
// The independent cross-check through the Kronecker form is in lyapunov_kron.h.
#include <Eigen/Dense>

namespace amcgen {

struct LyapunovResult {
  /// The symmetric solution (exactly symmetric: X(i, j) == X(j, i) bit for bit).
  Eigen::MatrixXd X;
  /// Relative residual of X, as continuous_lyapunov_residual / discrete_lyapunov_residual.
  double residual = 0.0;
  /// Estimate of sep = 1 / ||L^-1||_1, with L the Lyapunov operator
  /// (X -> A^T X + X A, resp. X -> A^T X A - X) restricted to symmetric X,
  /// written in the Schur basis of A, in the entrywise 1-norm. With sigma the
  /// Frobenius-norm sep on symmetric X (basis independent; for the full space
  /// it is sep(A^T, -A) = sigma_min of the Kronecker matrix), it satisfies
  /// sigma / n <= sep_estimate, and in practice sep_estimate <= 3 n sigma.
  /// Small => ill-conditioned. For symmetric A it is min |lambda_i + lambda_j|
  /// (resp. min |1 - lambda_i lambda_j|). +infinity for n = 0.
  double sep_estimate = 0.0;
  /// Estimate of the condition number ||L||_1 ||L^-1||_1 in the same (Schur)
  /// basis: ||L||_1 is the exact 1-norm of the n^2 x n^2 Kronecker matrix,
  /// ||L^-1||_1 is the Hager/Higham estimate (a lower bound, in practice within
  /// a factor 3). The forward error of X is about condition * residual. 1 for n = 0.
  double condition = 0.0;
};

/// Solves the continuous Lyapunov equation A^T X + X A = -Q for symmetric X.
///
/// Method: Bartels-Stewart. A = U T U^T (real Schur form, Eigen::RealSchur),
/// C = U^T Q U, solve T^T Y + Y T = -C by block forward substitution over the
/// 1x1 / 2x2 diagonal blocks of T (the lower triangle of Y only, by symmetry;
/// updates from finished columns as matrix products over column panels), then
/// X = U Y U^T. Flops: about 25 n^3 for the Schur form, 8 n^3 for the
/// transformations, n^3 for the triangular stage, 2 n^3 for the residual and
/// 5 n^3 for the condition estimate (Hager's method on the triangular operator,
/// five more triangular solves, as SLICOT SB03MD estimates sep). With Eigen's
/// unblocked RealSchur the Schur form dominates from n ~ 50 on.
/// References: R. H. Bartels, G. W. Stewart, "Solution of the matrix equation
/// AX + XB = C", Algorithm 432, CACM 15(9), 1972; SLICOT SB03MD / SB03MY;
/// N. J. Higham, "FORTRAN codes for estimating the one-norm of a real or complex
/// matrix", ACM TOMS 14(4), 1988.
///
/// @param A n x n, finite.
/// @param Q n x n, finite, symmetric to within 100 n eps ||Q||_F in the
///          Frobenius norm (Q is then symmetrised as (Q + Q^T) / 2).
/// @throws std::invalid_argument if A is not square, Q is not n x n, an entry is
///         not finite, or Q is not symmetric (the message gives the worst pair).
/// @throws std::domain_error if the equation is singular or numerically singular:
///         some eigenvalue pair has |lambda_i + lambda_j| <= n eps ||A||_F
///         (the message names the pair). A = 0 is always rejected.
/// @throws std::runtime_error if the Schur iteration does not converge.
LyapunovResult solve_continuous_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

/// Solves the discrete Lyapunov (Stein) equation A^T X A - X = -Q for symmetric X.
///
/// Method: Bartels-Stewart on the real Schur form as above; the triangular
/// equation T^T Y T - Y = -C is solved column block by column block with the
/// products Y T accumulated once (Barraud's organisation, about 1.7 n^3 flops
/// per triangular solve).
/// References: A. Y. Barraud, "A numerical algorithm to solve A^T X A - X = Q",
/// IEEE TAC 22(5), 1977; G. Kitagawa, "An algorithm for solving the matrix
/// equation X = F X F^T + S", Int. J. Control 25(5), 1977; SLICOT SB03MD / SB03MX.
///
/// @throws std::invalid_argument as solve_continuous_lyapunov.
/// @throws std::domain_error if some eigenvalue pair has
///         |1 - lambda_i lambda_j| <= n eps ||A||_F (|lambda_i| + |lambda_j|)
///         (the message names the pair).
/// @throws std::runtime_error if the Schur iteration does not converge.
LyapunovResult solve_discrete_lyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

/// Relative residual of a candidate X (any n x n, not necessarily symmetric):
///   ||A^T X + X A + Q||_F / (2 ||A||_F ||X||_F + ||Q||_F),
/// 0 when the denominator is 0. Contract: the command line prints this number.
/// @throws std::invalid_argument if the dimensions differ or A is not square.
double continuous_lyapunov_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q,
                                    const Eigen::MatrixXd& X);

/// Relative residual of a candidate X for the discrete equation:
///   ||A^T X A - X + Q||_F / (||A||_F^2 ||X||_F + ||X||_F + ||Q||_F),
/// 0 when the denominator is 0.
/// @throws std::invalid_argument if the dimensions differ or A is not square.
double discrete_lyapunov_residual(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q,
                                  const Eigen::MatrixXd& X);

namespace internal {
/// The argument checks shared by the Schur and the Kronecker solvers (see
/// solve_continuous_lyapunov for what is checked); `who` prefixes the message.
/// @throws std::invalid_argument
void check_lyapunov_arguments(const char* who, const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);
}  // namespace internal

}  // namespace amcgen
