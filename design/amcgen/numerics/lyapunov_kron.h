#pragma once
// Lyapunov equations through their Kronecker (vectorised) form, solved by a
// sparse LU (SuiteSparse UMFPACK). O(n^6) in the worst case: an independent
// cross-check of the Schur solvers in lyapunov.h for small n, not a production path.
//
//   continuous:  (I (x) A^T + A^T (x) I) vec(X) = -vec(Q)     <=>  A^T X + X A = -Q
//   discrete:    (A^T (x) A^T - I) vec(X) = -vec(Q)           <=>  A^T X A - X = -Q
//
// vec stacks columns, vec(B X C) = (C^T (x) B) vec(X). Only the nonzeros of A
// generate entries: the matrix has at most 2 n nnz(A) (continuous) or
// nnz(A)^2 + n^2 (discrete) nonzeros.
#include <Eigen/Dense>

namespace amcgen {

/// Solves A^T X + X A = -Q through the n^2 x n^2 Kronecker system, by UMFPACK.
/// The result is symmetrised, (X + X^T) / 2.
/// @param A n x n, finite. @param Q n x n, finite, symmetric (the checks of
///        solve_continuous_lyapunov); n^2 must fit in an int.
/// @throws std::invalid_argument on bad dimensions, non-finite entries, asymmetric Q,
///         or n too large.
/// @throws std::domain_error if UMFPACK finds the matrix singular, or the estimated
///         reciprocal condition number 1 / (||K||_1 ||K^-1||_1) (Hager/Higham, with
///         UMFPACK solves) is below n eps.
/// @throws std::runtime_error if UMFPACK fails otherwise (e.g. out of memory).
Eigen::MatrixXd solve_continuous_lyapunov_kron(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

/// Solves A^T X A - X = -Q through the Kronecker system, by UMFPACK.
/// Arguments, result and exceptions as solve_continuous_lyapunov_kron.
Eigen::MatrixXd solve_discrete_lyapunov_kron(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

}  // namespace amcgen
