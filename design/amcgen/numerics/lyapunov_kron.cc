#include "amcgen/numerics/lyapunov_kron.h"

#include <suitesparse/umfpack.h>

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "amcgen/numerics/lyapunov.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

// Compressed-column matrix in UMFPACK's int layout.
struct Csc {
  int n = 0;
  std::vector<int> p, i;
  std::vector<double> x;
  void push(Index row, double value) {
    i.push_back(static_cast<int>(row));
    x.push_back(value);
  }
  void close_column() { p.push_back(static_cast<int>(i.size())); }
  double one_norm() const {
    double norm = 0.0;
    for (int c = 0; c < n; ++c) {
      double s = 0.0;
      for (int k = p[static_cast<size_t>(c)]; k < p[static_cast<size_t>(c) + 1]; ++k)
        s += std::abs(x[static_cast<size_t>(k)]);
      norm = std::max(norm, s);
    }
    return norm;
  }
};

// Hager's 1-norm estimate of K^-1 with Higham's refinements (the iteration of
// LAPACK's dlacn2), from solves with K (UMFPACK_A) and K^T (UMFPACK_At).
// Reference: N. J. Higham, ACM TOMS 14(4), 1988.
template <typename Solve>
double estimate_inverse_one_norm(int N, Solve solve) {
  Eigen::VectorXd x = Eigen::VectorXd::Constant(N, 1.0 / N), y(N), xi(N), z(N);
  solve(UMFPACK_A, x.data(), y.data());
  double est = y.lpNorm<1>();
  if (N == 1) return est;
  auto sign = [](const Eigen::VectorXd& v) {
    return v.unaryExpr([](double t) { return t >= 0.0 ? 1.0 : -1.0; }).eval();
  };
  xi = sign(y);
  solve(UMFPACK_At, xi.data(), z.data());
  Eigen::Index j = 0;
  z.cwiseAbs().maxCoeff(&j);
  for (int iter = 2;; ++iter) {
    x.setZero();
    x(j) = 1.0;
    solve(UMFPACK_A, x.data(), y.data());
    const double est_new = y.lpNorm<1>();
    const Eigen::VectorXd s = sign(y);
    const bool repeated = (s.array() == xi.array()).all();
    const bool increased = est_new > est;
    est = std::max(est, est_new);
    if (repeated || !increased) break;
    xi = s;
    solve(UMFPACK_At, xi.data(), z.data());
    const double zlast = std::abs(z(j));
    z.cwiseAbs().maxCoeff(&j);
    if (zlast == std::abs(z(j)) || iter >= 5) break;
  }
  for (int i = 0; i < N; ++i) x(i) = (i % 2 == 0 ? 1.0 : -1.0) * (1.0 + static_cast<double>(i) / (N - 1));
  solve(UMFPACK_A, x.data(), y.data());
  return std::max(est, y.lpNorm<1>() / x.lpNorm<1>());
}

// Nonzeros of each row of A, by ascending column: row b of A is column b of A^T,
// which is what both Kronecker factors are built from.
std::vector<std::vector<std::pair<Index, double>>> sparse_rows(const MatrixXd& A) {
  std::vector<std::vector<std::pair<Index, double>>> rows(static_cast<size_t>(A.rows()));
  for (Index r = 0; r < A.rows(); ++r)
    for (Index c = 0; c < A.cols(); ++c)
      if (A(r, c) != 0.0) rows[static_cast<size_t>(r)].emplace_back(c, A(r, c));
  return rows;
}

// Column (b, c) (index b n + c, the unknown X(c, b)) of I (x) A^T + A^T (x) I:
// e_b (x) A(c, :)^T puts row c of A into block b; A(b, :)^T (x) e_c puts row b of A
// at position c of every block; both meet at the diagonal, A(c, c) + A(b, b).
// Emitted in ascending row order, as UMFPACK requires.
Csc continuous_kronecker(const MatrixXd& A) {
  const Index n = A.rows();
  const auto rows = sparse_rows(A);
  Csc K;
  K.n = static_cast<int>(n * n);
  K.p.push_back(0);
  for (Index b = 0; b < n; ++b)
    for (Index c = 0; c < n; ++c) {
      const auto& rb = rows[static_cast<size_t>(b)];
      const auto& rc = rows[static_cast<size_t>(c)];
      for (const auto& [bp, v] : rb)
        if (bp < b) K.push(bp * n + c, v);
      bool diagonal_done = false;
      for (const auto& [r, v] : rc) {
        if (r == c) continue;
        if (r > c && !diagonal_done) {
          K.push(b * n + c, A(c, c) + A(b, b));
          diagonal_done = true;
        }
        K.push(b * n + r, v);
      }
      if (!diagonal_done) K.push(b * n + c, A(c, c) + A(b, b));
      for (const auto& [bp, v] : rb)
        if (bp > b) K.push(bp * n + c, v);
      K.close_column();
    }
  return K;
}

// Column (b, c) of A^T (x) A^T - I is A(b, :)^T (x) A(c, :)^T, minus 1 at row b n + c.
Csc discrete_kronecker(const MatrixXd& A) {
  const Index n = A.rows();
  const auto rows = sparse_rows(A);
  Csc K;
  K.n = static_cast<int>(n * n);
  K.p.push_back(0);
  for (Index b = 0; b < n; ++b)
    for (Index c = 0; c < n; ++c) {
      const auto& rb = rows[static_cast<size_t>(b)];
      const auto& rc = rows[static_cast<size_t>(c)];
      // Block bp gets A(b, bp) * (row c of A); block b also gets the -1.
      auto emit_block = [&](Index bp, double s) {
        bool diagonal_done = bp != b;
        for (const auto& [r, v] : rc) {
          if (!diagonal_done && r >= c) {
            if (r == c) {
              K.push(bp * n + r, s * v - 1.0);
              diagonal_done = true;
              continue;
            }
            K.push(b * n + c, -1.0);
            diagonal_done = true;
          }
          if (s != 0.0) K.push(bp * n + r, s * v);
        }
        if (!diagonal_done) K.push(b * n + c, -1.0);
      };
      bool block_b_done = false;
      for (const auto& [bp, s] : rb) {
        if (bp > b && !block_b_done) {
          emit_block(b, 0.0);
          block_b_done = true;
        }
        if (bp == b) block_b_done = true;
        emit_block(bp, s);
      }
      if (!block_b_done) emit_block(b, 0.0);
      K.close_column();
    }
  return K;
}

struct UmfpackFactors {
  void* symbolic = nullptr;
  void* numeric = nullptr;
  ~UmfpackFactors() {
    if (numeric) umfpack_di_free_numeric(&numeric);
    if (symbolic) umfpack_di_free_symbolic(&symbolic);
  }
};

MatrixXd solve_kronecker(const char* who, const MatrixXd& A, const MatrixXd& Q, bool discrete) {
  internal::check_lyapunov_arguments(who, A, Q);
  const Index n = A.rows();
  if (n == 0) return MatrixXd(0, 0);
  if (n > 46340)  // n^2 must be an int for umfpack_di_*
    throw std::invalid_argument(fmt::format("{}: n = {} is too large for the Kronecker form", who, n));
  const Csc K = discrete ? discrete_kronecker(A) : continuous_kronecker(A);

  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  umfpack_di_defaults(control);
  UmfpackFactors f;
  int status = umfpack_di_symbolic(K.n, K.n, K.p.data(), K.i.data(), K.x.data(), &f.symbolic, control, info);
  if (status != UMFPACK_OK)
    throw std::runtime_error(fmt::format("{}: umfpack_di_symbolic failed with status {}", who, status));
  status = umfpack_di_numeric(K.p.data(), K.i.data(), K.x.data(), f.symbolic, &f.numeric, control, info);
  if (status == UMFPACK_WARNING_singular_matrix)
    throw std::domain_error(fmt::format("{}: the Kronecker matrix ({}x{}) is singular (UMFPACK status {})",
                                        who, K.n, K.n, status));
  if (status != UMFPACK_OK)
    throw std::runtime_error(fmt::format("{}: umfpack_di_numeric failed with status {}", who, status));
  auto solve = [&](int sys, const double* b, double* x) {
    const int st = umfpack_di_solve(sys, K.p.data(), K.i.data(), K.x.data(), x, b, f.numeric, control, info);
    if (st != UMFPACK_OK)
      throw std::runtime_error(fmt::format("{}: umfpack_di_solve failed with status {}", who, st));
  };

  // Rounding turns an exactly singular K into one with a pivot ~ eps, which
  // UMFPACK's pivot ratio does not see: estimate 1 / (||K||_1 ||K^-1||_1) instead.
  const double rcond = 1.0 / (K.one_norm() * estimate_inverse_one_norm(K.n, solve));
  const double rcond_min = static_cast<double>(n) * std::numeric_limits<double>::epsilon();
  if (!(rcond >= rcond_min))
    throw std::domain_error(fmt::format(
        "{}: the Kronecker matrix ({}x{}) is numerically singular: estimated reciprocal "
        "condition number {:.3g} < n eps = {:.3g}",
        who, K.n, K.n, rcond, rcond_min));

  const MatrixXd rhs = -0.5 * (Q + Q.transpose());  // column-major: this is -vec(Q)
  MatrixXd X(n, n);
  solve(UMFPACK_A, rhs.data(), X.data());
  return 0.5 * (X + X.transpose());
}

}  // namespace

MatrixXd solve_continuous_lyapunov_kron(const MatrixXd& A, const MatrixXd& Q) {
  return solve_kronecker("solve_continuous_lyapunov_kron", A, Q, false);
}

MatrixXd solve_discrete_lyapunov_kron(const MatrixXd& A, const MatrixXd& Q) {
  return solve_kronecker("solve_discrete_lyapunov_kron", A, Q, true);
}

}  // namespace amcgen
