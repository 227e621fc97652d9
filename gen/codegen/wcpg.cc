#include "codegen/wcpg.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace amcgen::codegen {
namespace {

// Dense row-major matrices, for the long sums.
struct Dense {
  std::size_t rows = 0, cols = 0;
  std::vector<double> a;
  Dense(std::size_t r, std::size_t c) : rows(r), cols(c), a(r * c, 0.0) {}
  double& operator()(std::size_t i, std::size_t j) { return a[i * cols + j]; }
  double operator()(std::size_t i, std::size_t j) const { return a[i * cols + j]; }
};

Dense dense(const Mat& X, std::size_t cols) {
  Dense D(X.size(), cols);
  for (std::size_t i = 0; i < X.size(); ++i)
    for (std::size_t j = 0; j < cols; ++j) D(i, j) = X[i][j];
  return D;
}

Dense mul(const Dense& X, const Dense& Y) {
  Dense Z(X.rows, Y.cols);
  for (std::size_t i = 0; i < X.rows; ++i)
    for (std::size_t l = 0; l < X.cols; ++l) {
      const double x = X(i, l);
      if (x == 0.0) continue;
      const double* y = &Y.a[l * Y.cols];
      double* z = &Z.a[i * Z.cols];
      for (std::size_t j = 0; j < Y.cols; ++j) z[j] += x * y[j];
    }
  return Z;
}

// |X| v
std::vector<double> abs_apply(const Dense& X, const std::vector<double>& v) {
  std::vector<double> r(X.rows, 0.0);
  for (std::size_t i = 0; i < X.rows; ++i)
    for (std::size_t j = 0; j < X.cols; ++j) r[i] += std::fabs(X(i, j)) * v[j];
  return r;
}

double inf_norm(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, x);
  return m;
}

}  // namespace

PeakBound peak_bound(const Mat& A_, const Mat& B_, const std::vector<double>& u_max,
                     const std::vector<double>& x0_max) {
  const std::size_t n = A_.size(), m = u_max.size();
  for (const auto& r : A_)
    if (r.size() != n) throw std::invalid_argument("peak_bound: A is not square");
  if (B_.size() != n || x0_max.size() != n) throw std::invalid_argument("peak_bound: B or x0_max has the wrong size");
  for (const auto& r : B_)
    if (r.size() != m) throw std::invalid_argument("peak_bound: B's columns differ from u_max");
  const Dense A = dense(A_, n);
  // The columns of B and of I that the initial state drives, side by side: M_k = A^k [B | E].
  std::vector<std::size_t> driven;
  for (std::size_t j = 0; j < n; ++j)
    if (x0_max[j] > 0.0) driven.push_back(j);
  Dense Mk(n, m + driven.size());
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < m; ++j) Mk(i, j) = B_[i][j];
    for (std::size_t j = 0; j < driven.size(); ++j) Mk(i, m + j) = i == driven[j] ? 1.0 : 0.0;
  }
  // 1. k < N0, summed term by term: S = sum |A^k B| u_max, X0 = max |A^k| x0_max.
  std::vector<double> S(n, 0.0), X0(n, 0.0);
  for (int k = 0; k < kDirectTerms; ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      double s = 0.0, x = 0.0;
      for (std::size_t j = 0; j < m; ++j) s += std::fabs(Mk(i, j)) * u_max[j];
      for (std::size_t j = 0; j < driven.size(); ++j) x += std::fabs(Mk(i, m + j)) * x0_max[driven[j]];
      S[i] += s;
      X0[i] = std::max(X0[i], x);
    }
    Mk = mul(A, Mk);
  }
  // 2. k = q N0 + r, q >= 1: |A^k B| <= |P^q| |A^r B| with P = A^N0, so the rest of the sum is at most
  // sum_{q>=1} |P^q| S, and the rest of the peak at most max_{q>=1} |P^q| X0. Summed until
  // eps = ||P^Q||_inf <= 1e-6; beyond, |P^(Q+j)| <= |P^Q| |P^j| bounds the remainder:
  //   y = sum_{q>=1} |P^q| S <= Y + |P^Q| (S + y)  =>  y_i <= Y_i + eps_i (||S|| + ||y||),
  //   ||y|| <= (||Y|| + eps ||S||) / (1 - eps).
  Dense P(n, n);
  for (std::size_t i = 0; i < n; ++i) P(i, i) = 1.0;
  Dense Ap = A;  // A^(2^b)
  for (int e = kDirectTerms; e > 0; e >>= 1) {
    if (e & 1) P = mul(P, Ap);
    Ap = mul(Ap, Ap);
  }
  std::vector<double> Y(n, 0.0), Z(n, 0.0), eps;
  const std::vector<double> ones(n, 1.0);
  Dense Pq = P;
  PeakBound out;
  for (int q = 1;; ++q) {
    eps = abs_apply(Pq, ones);
    if (inf_norm(eps) <= kTail) {
      out.terms = static_cast<long>(q) * kDirectTerms;
      out.tail = inf_norm(eps);
      break;
    }
    if (q == kMaxBlocks)
      throw std::invalid_argument("peak_bound: ||A^k|| does not fall below 1e-6 (A not stable enough)");
    const std::vector<double> s = abs_apply(Pq, S), x = abs_apply(Pq, X0);
    for (std::size_t i = 0; i < n; ++i) {
      Y[i] += s[i];
      Z[i] = std::max(Z[i], x[i]);
    }
    Pq = mul(Pq, P);
  }
  const double e = out.tail, s_inf = inf_norm(S), y_inf = (inf_norm(Y) + e * s_inf) / (1.0 - e);
  const double x_inf = std::max(inf_norm(X0), inf_norm(Z));
  out.state.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = S[i] + Y[i] + eps[i] * (s_inf + y_inf);
    const double x0 = std::max({X0[i], Z[i], eps[i] * x_inf});
    out.state[i] = (w + x0) * (1.0 + 1e-9);
  }
  return out;
}

}  // namespace amcgen::codegen
