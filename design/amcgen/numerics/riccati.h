#pragma once
// Continuous algebraic Riccati equation (CARE) and the linear-quadratic regulator.
//
//   A^T X + X A - (X B + N) R^{-1} (B^T X + N^T) + Q = 0,    A - B R^{-1} (B^T X + N^T) stable.
#include <Eigen/Dense>

namespace amcgen {

/// The stabilising CARE solution and its normalised residual.
struct CareResult {
  Eigen::MatrixXd X;  ///< n x n, symmetric
  /// ||Res(X)||_F / (||Q~||_F + 2 ||A~||_F ||X||_F + ||X G X||_F) with G = B R^{-1} B^T,
  /// Res(X) = A~^T X + X A~ - X G X + Q~, A~ = A - B R^{-1} N^T, Q~ = Q - N R^{-1} N^T
  /// (the N-free form of the same equation; A~ = A, Q~ = Q when N = 0). A backward
  /// error: values of a few n eps mean X solves a nearby equation to working precision.
  double residual = 0.0;
};

/// Stabilising solution X = X^T of
///
///   A^T X + X A - (X B + N) R^{-1} (B^T X + N^T) + Q = 0,
///
/// A n x n, B n x m, Q = Q^T n x n, R = R^T > 0 m x m, N n x m (empty = zero).
/// "Stabilising" means A - B R^{-1}(B^T X + N^T) is Hurwitz; it exists and is unique
/// iff (A, B) is stabilisable and the Hamiltonian
///
///   H = [A~  -G; -Q~  -A~^T],  A~ = A - B R^{-1} N^T, G = B R^{-1} B^T, Q~ = Q - N R^{-1} N^T,
///
/// has no eigenvalue on the imaginary axis.
///
/// Method: the matrix sign function S = sign(H) by the Newton iteration
/// Z <- (Z/c + c Z^{-1})/2 with Byers' determinantal scaling c = |det Z|^{1/(2n)},
/// iterated in the symmetric form W = J Z (J = [0 I; -I 0]) so that the Hamiltonian
/// structure is kept to rounding (Roberts 1971; Byers 1987). The stable invariant
/// subspace is the null space of S + I, from which X is the least-squares solution of
/// the 2n x n system [S12; S22 + I] X = -[S11 + I; S21] (Gardiner & Laub 1986).
/// X is then refined by Newton-Kleinman steps (Kleinman 1968) in correction form,
/// (A~ - G X)^T D + D (A~ - G X) = -Res(X), X <- X + D, each Lyapunov equation solved
/// by complex-Schur Bartels-Stewart, until the residual stops decreasing. (That
/// Lyapunov solver is private to riccati.cc because it reuses the Schur form already
/// computed to verify that A~ - G X is stable; it could be replaced by
/// solve_continuous_lyapunov from amcgen/lyapunov.h at the cost of one more Schur
/// decomposition per step.)
///
/// References: J. D. Roberts, Int. J. Control 32 (1980) 677-687 (report 1971);
/// R. Byers, "Solving the algebraic Riccati equation with the matrix sign function",
/// Linear Algebra Appl. 85 (1987) 267-279; J. D. Gardiner & A. J. Laub, "A generalization
/// of the matrix-sign-function solution for algebraic Riccati equations", Int. J.
/// Control 44 (1986) 823-832; D. L. Kleinman, IEEE TAC 13 (1968) 114-115.
///
/// @throws std::invalid_argument for non-conformant dimensions, non-finite entries,
///         Q or R not symmetric (relative asymmetry > sqrt(eps)), or R not positive
///         definite.
/// @throws std::domain_error when no stabilising solution exists: (A, B) not
///         stabilisable (an uncontrollable eigenvalue with Re >= 0 is named), or H has
///         eigenvalues on (numerically: too near) the imaginary axis.
CareResult solve_care(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                      const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                      const Eigen::MatrixXd& N = Eigen::MatrixXd());

/// Continuous-time LQR gain and its by-products.
struct LqrResult {
  Eigen::MatrixXd K;                    ///< m x n, u = -K x
  Eigen::MatrixXd X;                    ///< n x n CARE solution; optimal cost x0^T X x0
  Eigen::VectorXcd closed_loop_poles;   ///< eigenvalues of A - B K
  double residual = 0.0;                ///< CareResult::residual
};

/// u = -K x minimising J = int_0^inf (x^T Q x + u^T R u + 2 x^T N u) dt subject to
/// x' = A x + B u, with K = R^{-1} (B^T X + N^T) and X = solve_care(A, B, Q, R, N).
/// Dimensions and throws as solve_care.
LqrResult lqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
              const Eigen::MatrixXd& R, const Eigen::MatrixXd& N = Eigen::MatrixXd());

}  // namespace amcgen
