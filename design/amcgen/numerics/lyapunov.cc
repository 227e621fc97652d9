#include "amcgen/numerics/lyapunov.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;


enum class Kind { continuous, discrete };

const char* solver_name(Kind kind) {
  return kind == Kind::continuous ? "solve_continuous_lyapunov" : "solve_discrete_lyapunov";
}

// Starts of the diagonal blocks of an upper quasi-triangular T, with n appended.
// A block is 2x2 where the subdiagonal entry is nonzero (a complex pair).
std::vector<Index> diagonal_blocks(const MatrixXd& T) {
  const Index n = T.rows();
  std::vector<Index> start;
  start.reserve(static_cast<size_t>(n) + 1);
  for (Index i = 0; i < n;) {
    start.push_back(i);
    i += (i + 1 < n && T(i + 1, i) != 0.0) ? 2 : 1;
  }
  start.push_back(n);
  return start;
}

// Eigenvalues of the diagonal blocks of T, in order.
std::vector<std::complex<double>> block_eigenvalues(const MatrixXd& T,
                                                    const std::vector<Index>& start) {
  std::vector<std::complex<double>> lambda;
  lambda.reserve(static_cast<size_t>(T.rows()));
  for (size_t k = 0; k + 1 < start.size(); ++k) {
    const Index i = start[k];
    if (start[k + 1] - i == 1) {
      lambda.emplace_back(T(i, i), 0.0);
      continue;
    }
    const double a = T(i, i), b = T(i, i + 1), c = T(i + 1, i), d = T(i + 1, i + 1);
    const double p = 0.5 * (a + d);
    const double disc = 0.25 * (a - d) * (a - d) + b * c;
    if (disc < 0.0) {
      const double im = std::sqrt(-disc);
      lambda.emplace_back(p, im);
      lambda.emplace_back(p, -im);
    } else {  // a real pair left in a 2x2 block (Eigen splits these, but be safe)
      const double r = std::sqrt(disc);
      lambda.emplace_back(p + r, 0.0);
      lambda.emplace_back(p - r, 0.0);
    }
  }
  return lambda;
}

// The equation is uniquely solvable iff lambda_i + lambda_j != 0 (continuous) or
// lambda_i lambda_j != 1 (discrete) for all pairs (the eigenvalues of the Kronecker
// operator). The Schur form is backward stable, so eigenvalue sums/products within
// n eps ||A|| of the singular value cannot be told apart from it: reject those.
void check_spectrum(Kind kind, const std::vector<std::complex<double>>& lambda, double normA) {
  const double n = static_cast<double>(lambda.size());
  double worst = std::numeric_limits<double>::infinity();
  size_t wi = 0, wj = 0;
  double wgap = 0.0, wtol = 0.0;
  for (size_t i = 0; i < lambda.size(); ++i) {
    for (size_t j = i; j < lambda.size(); ++j) {
      double gap, tol;
      if (kind == Kind::continuous) {
        gap = std::abs(lambda[i] + lambda[j]);
        tol = n * kEps * normA;
      } else {
        gap = std::abs(1.0 - lambda[i] * lambda[j]);
        tol = n * kEps * normA * (std::abs(lambda[i]) + std::abs(lambda[j]));
      }
      // The pair nearest to (or deepest inside) its tolerance is the one reported.
      const double margin = gap - tol;
      if (margin < worst) {
        worst = margin;
        wi = i;
        wj = j;
        wgap = gap;
        wtol = tol;
      }
    }
  }
  if (worst > 0.0) return;
  auto str = [](std::complex<double> z) { return fmt::format("({:.17g}{:+.17g}i)", z.real(), z.imag()); };
  if (kind == Kind::continuous)
    throw std::domain_error(fmt::format(
        "{}: singular equation: eigenvalues lambda_{} = {} and lambda_{} = {} of A give "
        "|lambda_i + lambda_j| = {:.3g} <= tolerance n eps ||A||_F = {:.3g}",
        solver_name(kind), wi, str(lambda[wi]), wj, str(lambda[wj]), wgap, wtol));
  throw std::domain_error(fmt::format(
      "{}: singular equation: eigenvalues lambda_{} = {} and lambda_{} = {} of A give "
      "|1 - lambda_i lambda_j| = {:.3g} <= tolerance n eps ||A||_F (|lambda_i| + |lambda_j|) = {:.3g}",
      solver_name(kind), wi, str(lambda[wi]), wj, str(lambda[wj]), wgap, wtol));
}

// Solves M x = b in place for m <= 4 by Gaussian elimination with complete
// pivoting; pivots below eps * max|M| are replaced by that value (as LAPACK's
// dlasy2 does), so a numerically singular block yields a large but finite result
// rather than inf/nan. The spectrum check has already rejected singular equations.
void solve_small(int m, double M[4][4], double b[4]) {
  int colperm[4] = {0, 1, 2, 3};
  double big = 0.0;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) big = std::max(big, std::abs(M[i][j]));
  const double smin = std::max(kEps * big, std::numeric_limits<double>::min());
  for (int k = 0; k < m; ++k) {
    int pi = k, pj = k;
    double p = -1.0;
    for (int i = k; i < m; ++i)
      for (int j = k; j < m; ++j)
        if (std::abs(M[i][j]) > p) {
          p = std::abs(M[i][j]);
          pi = i;
          pj = j;
        }
    if (pi != k) {
      for (int j = 0; j < m; ++j) std::swap(M[k][j], M[pi][j]);
      std::swap(b[k], b[pi]);
    }
    if (pj != k) {
      for (int i = 0; i < m; ++i) std::swap(M[i][k], M[i][pj]);
      std::swap(colperm[k], colperm[pj]);
    }
    if (std::abs(M[k][k]) < smin) M[k][k] = M[k][k] < 0.0 ? -smin : smin;
    for (int i = k + 1; i < m; ++i) {
      const double f = M[i][k] / M[k][k];
      for (int j = k + 1; j < m; ++j) M[i][j] -= f * M[k][j];
      b[i] -= f * b[k];
    }
  }
  double x[4];
  for (int k = m - 1; k >= 0; --k) {
    double s = b[k];
    for (int j = k + 1; j < m; ++j) s -= M[k][j] * x[j];
    x[k] = s / M[k][k];
  }
  for (int k = 0; k < m; ++k) b[colperm[k]] = x[k];
}

// Solves the (wk x w) diagonal-block equation
//   continuous:  T_kk^T Y + Y T_ll = R,     discrete:  T_kk^T Y T_ll - Y = R,
// with T_kk = T(k0.., k0..), T_ll = T(l0.., l0..); R is given and Y returned in y
// (column-major, y[b * wk + a] = Y(a, b)). Unknown Y(c, d) enters equation (a, b)
// with coefficient [d == b] T_kk(c, a) + [c == a] T_ll(d, b) (continuous) or
// T_kk(c, a) T_ll(d, b) - [c == a][d == b] (discrete): the Kronecker form of size <= 4.
void solve_block(Kind kind, const MatrixXd& T, Index k0, int wk, Index l0, int w, double y[4]) {
  if (wk == 1 && w == 1) {
    const double tk = T(k0, k0), tl = T(l0, l0);
    double d = kind == Kind::continuous ? tk + tl : tk * tl - 1.0;
    const double scale = kind == Kind::continuous ? std::max(std::abs(tk), std::abs(tl))
                                                  : std::max(std::abs(tk * tl), 1.0);
    const double smin = std::max(kEps * scale, std::numeric_limits<double>::min());
    if (std::abs(d) < smin) d = d < 0.0 ? -smin : smin;
    y[0] /= d;
    return;
  }
  double M[4][4];
  const int m = wk * w;
  for (int b = 0; b < w; ++b)
    for (int a = 0; a < wk; ++a)
      for (int d = 0; d < w; ++d)
        for (int c = 0; c < wk; ++c) {
          const double tk = T(k0 + c, k0 + a), tl = T(l0 + d, l0 + b);
          M[b * wk + a][d * wk + c] =
              kind == Kind::continuous
                  ? (d == b ? tk : 0.0) + (c == a ? tl : 0.0)
                  : tk * tl - (c == a && d == b ? 1.0 : 0.0);
        }
  solve_small(m, M, y);
}

// Column panels of about this many columns turn the updates from finished
// columns into matrix-matrix products (level 3); within a panel the updates are
// matrix-vector products and the substitution itself is dot products.
constexpr Index kPanel = 48;

// Workspace of the triangular solver, sized once per solve_*_lyapunov call.
struct Work {
  MatrixXd RP, VP, WP, Wl;  // n x (kPanel + 1) panels, n x 2 for the current block column
  explicit Work(Index n)
      : RP(n, std::min(n, kPanel + 1)), VP(n, std::min(n, kPanel + 1)),
        WP(n, std::min(n, kPanel + 1)), Wl(n, 2) {}
};

// Solves, for symmetric Y, with T upper quasi-triangular (blocks `start`):
//   continuous:  T^T Y + Y T = C,      discrete:  T^T Y T - Y = C.
// C must be symmetric and complete; all of Y is written (exactly symmetric).
//
// Column block l (columns c0..c1) of the block equation (k, l), k >= l:
//  continuous:  T_kk^T Y_kl + Y_kl T_ll = C_kl - sum_{j<l} Y_kj T_jl - sum_{i<k} T_ik^T Y_il.
//    The j < l sum and the i < l part of the i sum involve finished blocks only
//    (Y_il = Y_li^T for i < l); the remaining l <= i < k part is forward substitution.
//  discrete:  with V_i = sum_{j<l} Y_ij T_jl and W_i = V_i + Y_il T_ll (= (Y T)_il),
//    T_kk^T Y_kl T_ll - Y_kl = C_kl - T_kk^T V_k - sum_{i<k} T_ik^T W_i
//    (Barraud 1977); again the i < l part involves finished blocks only.
// The finished-block terms are split at the start p0 of the current panel: the part
// from columns before p0 is one matrix product for the whole panel, the part from
// the panel's own earlier blocks a matrix-vector product per block column.
void solve_quasi_triangular(Kind kind, const MatrixXd& T, const std::vector<Index>& start,
                            const MatrixXd& C, MatrixXd& Y, Work& work) {
  const Index n = T.rows();
  const size_t nblocks = start.size() - 1;
  for (size_t pb = 0; pb < nblocks;) {
    // The panel: whole diagonal blocks pb..pe covering columns p0..p1.
    size_t pe = pb;
    while (pe < nblocks && start[pe + 1] - start[pb] <= kPanel) ++pe;
    if (pe == pb) pe = pb + 1;
    const Index p0 = start[pb], p1 = start[pe], pw = p1 - p0, mp = n - p0;
    auto RP = work.RP.topLeftCorner(mp, pw);  // rows p0..n
    RP = C.block(p0, p0, mp, pw);
    if (kind == Kind::continuous) {
      if (p0 > 0) {
        RP.noalias() -= Y.block(p0, 0, mp, p0) * T.block(0, p0, p0, pw);
        RP.noalias() -= T.block(0, p0, p0, mp).transpose() * Y.block(0, p0, p0, pw);
      }
    } else {
      auto VP = work.VP.topLeftCorner(mp, pw);  // V rows p0..n, from columns < p0
      if (p0 > 0) {
        VP.noalias() = Y.block(p0, 0, mp, p0) * T.block(0, p0, p0, pw);
        auto WP = work.WP.topLeftCorner(p0, pw);  // W rows 0..p0: (Y T)(0:p0, panel)
        WP.noalias() = Y.topLeftCorner(p0, p1) * T.block(0, p0, p1, pw);
        RP.noalias() -= T.block(0, p0, p0, mp).transpose() * WP;
      } else {
        VP.setZero();
      }
    }

    for (size_t lb = pb; lb < pe; ++lb) {
      const Index c0 = start[lb];
      const int w = static_cast<int>(start[lb + 1] - c0);
      const Index m = n - c0, off = c0 - p0;
      auto R = work.RP.block(off, off, m, w);  // rows c0..n of the right-hand side
      if (kind == Kind::continuous) {
        if (off > 0)
          for (int b = 0; b < w; ++b) {
            R.col(b).noalias() -= Y.block(c0, p0, m, off) * T.col(c0 + b).segment(p0, off);
            R.col(b).noalias() -= T.block(p0, c0, off, m).transpose() * Y.col(c0 + b).segment(p0, off);
          }
      } else {
        auto V = work.VP.block(off, off, m, w);  // V rows c0..n
        if (off > 0)
          for (int b = 0; b < w; ++b) {
            V.col(b).noalias() += Y.block(c0, p0, m, off) * T.col(c0 + b).segment(p0, off);
            auto Wb = work.Wl.col(b).segment(p0, off);  // W rows p0..c0, all blocks finished
            Wb.noalias() = Y.block(p0, 0, off, c0 + w) * T.col(c0 + b).head(c0 + w);
            R.col(b).noalias() -= T.block(p0, c0, off, m).transpose() * Wb;
          }
      }
      for (size_t kb = lb; kb < nblocks; ++kb) {
        const Index k0 = start[kb];
        const int wk = static_cast<int>(start[kb + 1] - k0);
        const Index len = k0 - c0;  // the l <= i < k part of the substitution
        double y[4];
        for (int b = 0; b < w; ++b)
          for (int a = 0; a < wk; ++a) {
            double r = R(len + a, b);
            if (kind == Kind::continuous) {
              if (len > 0) r -= T.col(k0 + a).segment(c0, len).dot(Y.col(c0 + b).segment(c0, len));
            } else {
              for (int c = 0; c < wk; ++c) r -= T(k0 + c, k0 + a) * work.VP(k0 - p0 + c, off + b);
              if (len > 0)
                r -= T.col(k0 + a).segment(c0, len).dot(work.Wl.col(b).segment(c0, len));
            }
            y[b * wk + a] = r;
          }
        solve_block(kind, T, k0, wk, c0, w, y);
        if (kb == lb && w == 2) y[1] = y[2] = 0.5 * (y[1] + y[2]);  // Y_ll is symmetric
        for (int b = 0; b < w; ++b)
          for (int a = 0; a < wk; ++a) {
            Y(k0 + a, c0 + b) = y[b * wk + a];
            Y(c0 + b, k0 + a) = y[b * wk + a];
          }
        if (kind == Kind::discrete)
          for (int b = 0; b < w; ++b)
            for (int a = 0; a < wk; ++a) {
              double s = work.VP(k0 - p0 + a, off + b);
              for (int d = 0; d < w; ++d) s += y[d * wk + a] * T(c0 + d, c0 + b);
              work.Wl(k0 + a, b) = s;
            }
      }
    }
    pb = pe;
  }
}

// Exact 1-norm of the n^2 x n^2 Kronecker matrix of the operator on T.
// Column (b, c) of I (x) T^T + T^T (x) I holds row c of T in block b and row b of T
// across the blocks, overlapping in T_cc + T_bb; column (b, c) of T^T (x) T^T - I is
// (row b of T) (x) (row c of T) minus 1 at the diagonal.
double operator_one_norm(Kind kind, const MatrixXd& T) {
  const Index n = T.rows();
  Eigen::VectorXd rowsum = T.cwiseAbs().rowwise().sum();
  double norm = 0.0;
  for (Index b = 0; b < n; ++b)
    for (Index c = 0; c < n; ++c) {
      const double tb = T(b, b), tc = T(c, c);
      const double col = kind == Kind::continuous
                             ? rowsum(b) - std::abs(tb) + rowsum(c) - std::abs(tc) + std::abs(tb + tc)
                             : rowsum(b) * rowsum(c) - std::abs(tb * tc) + std::abs(tb * tc - 1.0);
      norm = std::max(norm, col);
    }
  return norm;
}

double entry_sum_abs(const MatrixXd& M) { return M.cwiseAbs().sum(); }

// Hager's method with Higham's refinements (LAPACK dlacn2's iteration) for
// ||B||_1 on the space of symmetric n x n matrices with the entrywise 1-norm.
// B = L^-1 and its Frobenius adjoint B* = (L*)^-1 both map symmetric matrices to
// symmetric matrices, and the extreme points of the unit ball are E_ii and
// (E_ij + E_ji) / 2, whose pairing with a symmetric Z is Z_ij: so the vector
// algorithm carries over entry for entry, with half-cost symmetric solves.
template <typename Apply, typename ApplyAdjoint>
double estimate_inverse_norm(Index n, Apply apply, ApplyAdjoint apply_adjoint) {
  const double N = static_cast<double>(n) * static_cast<double>(n);
  MatrixXd x = MatrixXd::Constant(n, n, 1.0 / N), y(n, n), z(n, n), xi(n, n), s(n, n);
  apply(x, y);
  double est = entry_sum_abs(y);
  if (n == 1) return est;
  auto sign_of = [](const MatrixXd& M, MatrixXd& out) {
    out = M.unaryExpr([](double v) { return v >= 0.0 ? 1.0 : -1.0; });
  };
  sign_of(y, xi);
  apply_adjoint(xi, z);
  auto argmax = [&](Index& bi, Index& bj) {
    bi = 0;
    bj = 0;
    double best = -1.0;
    for (Index j = 0; j < n; ++j)
      for (Index i = j; i < n; ++i)
        if (std::abs(z(i, j)) > best) {
          best = std::abs(z(i, j));
          bi = i;
          bj = j;
        }
  };
  Index ji, jj;
  argmax(ji, jj);
  constexpr int kMaxIterations = 5;
  for (int iter = 2;; ++iter) {
    x.setZero();
    if (ji == jj) {
      x(ji, ji) = 1.0;
    } else {
      x(ji, jj) = 0.5;
      x(jj, ji) = 0.5;
    }
    apply(x, y);
    const double est_new = entry_sum_abs(y);
    sign_of(y, s);
    const bool repeated = (s.array() == xi.array()).all();
    const bool increased = est_new > est;
    est = std::max(est, est_new);
    if (repeated || !increased) break;
    xi.swap(s);
    apply_adjoint(xi, z);
    const double zlast = std::abs(z(ji, jj));
    argmax(ji, jj);
    if (zlast == std::abs(z(ji, jj)) || iter >= kMaxIterations) break;
  }
  // Higham's alternative vector, alternating signs with growing magnitude, guards
  // against the matrices that defeat the iteration; ||b||_1 normalises it.
  const Index count = n * (n + 1) / 2;
  Index t = 0;
  for (Index j = 0; j < n; ++j)
    for (Index i = j; i < n; ++i, ++t) {
      const double v = (t % 2 == 0 ? 1.0 : -1.0) * (1.0 + static_cast<double>(t) / static_cast<double>(count - 1));
      x(i, j) = v;
      x(j, i) = v;
    }
  apply(x, y);
  return std::max(est, entry_sum_abs(y) / entry_sum_abs(x));
}

// ||R||_F for a symmetric R of which only the lower triangle is valid.
double lower_symmetric_norm(const MatrixXd& R) {
  const Index n = R.rows();
  double s = 0.0;
  for (Index j = 0; j < n; ++j) {
    s += R(j, j) * R(j, j);
    if (j + 1 < n) s += 2.0 * R.col(j).tail(n - j - 1).squaredNorm();
  }
  return std::sqrt(s);
}

// The residuals of the contract, for an exactly symmetric X: then X A = (A^T X)^T
// saves one product, and R is symmetric, so its lower triangle suffices.
double symmetric_residual(Kind kind, const MatrixXd& A, const MatrixXd& Q, const MatrixXd& X) {
  const Index n = A.rows();
  const double nA = A.norm(), nX = X.norm(), nQ = Q.norm();
  MatrixXd M(n, n), R(n, n);
  double denominator;
  if (kind == Kind::continuous) {
    M.noalias() = A.transpose() * X;
    R = M + M.transpose() + Q;
    denominator = 2.0 * nA * nX + nQ;
  } else {
    M.noalias() = X * A;
    R.noalias() = A.transpose() * M;
    R += Q - X;
    denominator = nA * nA * nX + nX + nQ;
  }
  const double numerator = lower_symmetric_norm(R);
  return denominator > 0.0 ? numerator / denominator : 0.0;
}

void check_same_size(const char* who, const MatrixXd& A, const MatrixXd& Q, const MatrixXd& X) {
  if (A.rows() != A.cols())
    throw std::invalid_argument(fmt::format("{}: A is {}x{}, not square", who, A.rows(), A.cols()));
  if (Q.rows() != A.rows() || Q.cols() != A.rows())
    throw std::invalid_argument(
        fmt::format("{}: Q is {}x{}, A is {}x{}", who, Q.rows(), Q.cols(), A.rows(), A.cols()));
  if (X.rows() != A.rows() || X.cols() != A.rows())
    throw std::invalid_argument(
        fmt::format("{}: X is {}x{}, A is {}x{}", who, X.rows(), X.cols(), A.rows(), A.cols()));
}

LyapunovResult solve(Kind kind, const MatrixXd& A, const MatrixXd& Q) {
  const char* who = solver_name(kind);
  internal::check_lyapunov_arguments(who, A, Q);
  const Index n = A.rows();
  LyapunovResult result;
  if (n == 0) {
    result.X.resize(0, 0);
    result.residual = 0.0;
    result.sep_estimate = std::numeric_limits<double>::infinity();
    result.condition = 1.0;
    return result;
  }

  Eigen::RealSchur<MatrixXd> schur(A, /*computeU=*/true);
  if (schur.info() != Eigen::Success)
    throw std::runtime_error(fmt::format("{}: the real Schur iteration did not converge (n = {})", who, n));
  // The quasi-triangular structure is what the substitution assumes: clear any
  // rounding left below it.
  MatrixXd T = schur.matrixT();
  for (Index j = 0; j < n; ++j)
    for (Index i = j + 2; i < n; ++i) T(i, j) = 0.0;
  const MatrixXd& U = schur.matrixU();
  const std::vector<Index> start = diagonal_blocks(T);
  check_spectrum(kind, block_eigenvalues(T, start), A.norm());

  // C = -U^T Q U, with Q symmetrised.
  MatrixXd Qs = 0.5 * (Q + Q.transpose());
  MatrixXd tmp(n, n), C(n, n);
  tmp.noalias() = Qs * U;
  C.noalias() = U.transpose() * tmp;
  // Rounding leaves C asymmetric by ~ eps; the solver needs it exactly symmetric.
  C.triangularView<Eigen::StrictlyUpper>() = C.transpose();
  C = -C;

  Work work(n);
  MatrixXd Y(n, n);
  solve_quasi_triangular(kind, T, start, C, Y, work);

  // X = U Y U^T, the lower triangle mirrored: exactly symmetric. (Eigen's
  // triangular-product assignment measured no faster than the full product.)
  tmp.noalias() = U * Y;
  result.X.resize(n, n);
  result.X.noalias() = tmp * U.transpose();
  result.X.triangularView<Eigen::StrictlyUpper>() = result.X.transpose();
  result.residual = symmetric_residual(kind, A, Qs, result.X);

  // Condition estimate in the Schur basis. The adjoint operator
  // (T Y + Y T^T, resp. T Y T^T - Y) is the same kind of equation for
  // S = J T^T J (J the reversal): S^T (J Y J) + (J Y J) S = J R J.
  const MatrixXd S = T.transpose().reverse();
  const std::vector<Index> start_s = diagonal_blocks(S);
  MatrixXd flipped(n, n);
  auto apply = [&](const MatrixXd& rhs, MatrixXd& out) {
    solve_quasi_triangular(kind, T, start, rhs, out, work);
  };
  auto apply_adjoint = [&](const MatrixXd& rhs, MatrixXd& out) {
    tmp = rhs.reverse();
    solve_quasi_triangular(kind, S, start_s, tmp, flipped, work);
    out = flipped.reverse();
  };
  double inverse_norm = estimate_inverse_norm(n, apply, apply_adjoint);
  // Y itself is a free lower bound: L(Y) = C, so ||L^-1||_1 >= ||Y||_1 / ||C||_1.
  const double nC = entry_sum_abs(C);
  if (nC > 0.0) inverse_norm = std::max(inverse_norm, entry_sum_abs(Y) / nC);
  result.sep_estimate = 1.0 / inverse_norm;
  result.condition = operator_one_norm(kind, T) * inverse_norm;
  return result;
}

}  // namespace

namespace internal {
void check_lyapunov_arguments(const char* who, const MatrixXd& A, const MatrixXd& Q) {
  const Index n = A.rows();
  if (A.cols() != n)
    throw std::invalid_argument(fmt::format("{}: A is {}x{}, not square", who, A.rows(), A.cols()));
  if (Q.rows() != n || Q.cols() != n)
    throw std::invalid_argument(fmt::format("{}: Q is {}x{}, A is {}x{}", who, Q.rows(), Q.cols(), n, n));
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) {
      if (!std::isfinite(A(i, j)))
        throw std::invalid_argument(fmt::format("{}: A({}, {}) = {} is not finite", who, i, j, A(i, j)));
      if (!std::isfinite(Q(i, j)))
        throw std::invalid_argument(fmt::format("{}: Q({}, {}) = {} is not finite", who, i, j, Q(i, j)));
    }
  // Rounding in forming Q (e.g. B B^T) leaves asymmetry of a few eps ||Q|| per
  // entry; 100 n eps ||Q||_F in the Frobenius norm admits that and nothing a
  // caller could mean as a nonsymmetric Q.
  const double asym = (Q - Q.transpose()).norm();
  const double tol = 100.0 * static_cast<double>(n) * kEps * Q.norm();
  if (asym > tol) {
    Index wi = 0, wj = 0;
    (Q - Q.transpose()).cwiseAbs().maxCoeff(&wi, &wj);
    throw std::invalid_argument(fmt::format(
        "{}: Q is not symmetric: Q({}, {}) = {:.17g} but Q({}, {}) = {:.17g}; "
        "||Q - Q^T||_F = {:.3g} exceeds 100 n eps ||Q||_F = {:.3g}",
        who, wi, wj, Q(wi, wj), wj, wi, Q(wj, wi), asym, tol));
  }
}
}  // namespace internal

LyapunovResult solve_continuous_lyapunov(const MatrixXd& A, const MatrixXd& Q) {
  return solve(Kind::continuous, A, Q);
}

LyapunovResult solve_discrete_lyapunov(const MatrixXd& A, const MatrixXd& Q) {
  return solve(Kind::discrete, A, Q);
}

double continuous_lyapunov_residual(const MatrixXd& A, const MatrixXd& Q, const MatrixXd& X) {
  check_same_size("continuous_lyapunov_residual", A, Q, X);
  const double denominator = 2.0 * A.norm() * X.norm() + Q.norm();
  if (!(denominator > 0.0)) return 0.0;
  MatrixXd R = Q;
  R.noalias() += A.transpose() * X;
  R.noalias() += X * A;
  return R.norm() / denominator;
}

double discrete_lyapunov_residual(const MatrixXd& A, const MatrixXd& Q, const MatrixXd& X) {
  check_same_size("discrete_lyapunov_residual", A, Q, X);
  const double nA = A.norm(), nX = X.norm();
  const double denominator = nA * nA * nX + nX + Q.norm();
  if (!(denominator > 0.0)) return 0.0;
  MatrixXd M(A.rows(), A.rows());
  M.noalias() = X * A;
  MatrixXd R = Q - X;
  R.noalias() += A.transpose() * M;
  return R.norm() / denominator;
}

}  // namespace amcgen
