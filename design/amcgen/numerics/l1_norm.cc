#include "amcgen/numerics/l1_norm.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;
using cplx = std::complex<double>;

constexpr double kTailShareContinuous = 0.2;  // tail share of the allowed gap (step 3)
constexpr double kTailShareDiscrete = 0.5;    // the discrete sum has no other gap
constexpr double kFrozenShare = 0.05;         // share for unrefined small pieces
constexpr double kStepFactor = 0.5;           // H ~ kStepFactor / (time-scale rate)
constexpr int kFineLevels = 48;               // bisection depth below the base step
constexpr int kCoarseLevels = 20;             // growth above the base step
constexpr int kAdaptEvery = 8;                // steps between step-length choices
constexpr long kMaxMarchSteps = 1000000;
constexpr long kMaxBisections = 200000;  // ~50 MB of pieces at most

// ---------------------------------------------------------------------------
// Lyapunov / Stein equations for one rank-one right-hand side c^T c, on a
// precomputed complex Schur form A = U T U^*. Bartels-Stewart with a triangular
// T: O(n^3) per right-hand side, all rows sharing one Schur decomposition.

// (A + alpha I)^T W + W (A + alpha I) = -Q. With T' = T + alpha I and
// Y = U^* W U:  T'^* Y + Y T' = -Qt, Qt = U^* Q U, solved column by column:
//   Y_kl (conj(T'_kk) + T'_ll) = -Qt_kl - sum_{r<k} conj(T'_rk) Y_rl - sum_{s<l} Y_ks T'_sl.
MatrixXd shifted_lyapunov(const MatrixXcd& T, const MatrixXcd& U, double alpha, const MatrixXcd& Qt) {
  const Index n = T.rows();
  MatrixXcd Y(n, n);
  for (Index l = 0; l < n; ++l) {
    for (Index k = 0; k < n; ++k) {
      cplx rhs = -Qt(k, l);
      for (Index r = 0; r < k; ++r) rhs -= std::conj(T(r, k)) * Y(r, l);
      for (Index s = 0; s < l; ++s) rhs -= Y(k, s) * T(s, l);
      Y(k, l) = rhs / (std::conj(T(k, k)) + T(l, l) + 2.0 * alpha);
    }
  }
  MatrixXd W = (U * Y * U.adjoint()).real();
  return 0.5 * (W + W.transpose());
}

// The same for the rank-one Q = c^T c of one output row.
MatrixXd shifted_lyapunov(const MatrixXcd& T, const MatrixXcd& U, double alpha,
                          const Eigen::RowVectorXd& c) {
  const VectorXcd v = U.adjoint() * c.transpose().cast<cplx>();
  return shifted_lyapunov(T, U, alpha, MatrixXcd(v * v.adjoint()));
}

// (A/rho)^T W (A/rho) - W = -c^T c. With S = T / rho and Y = U^* W U:
// S^* Y S - Y = -v v^*. Column l, with z_r = sum_{s<l} Y_rs S_sl known:
//   Y_kl (conj(S_kk) S_ll - 1) = -Q_kl - sum_{r<=k} conj(S_rk) z_r - S_ll sum_{r<k} conj(S_rk) Y_rl.
MatrixXd scaled_stein(const MatrixXcd& T, const MatrixXcd& U, double rho,
                      const Eigen::RowVectorXd& c) {
  const Index n = T.rows();
  const MatrixXcd S = T / rho;
  const VectorXcd v = U.adjoint() * c.transpose().cast<cplx>();
  MatrixXcd Y(n, n);
  VectorXcd z(n);
  for (Index l = 0; l < n; ++l) {
    for (Index r = 0; r < n; ++r) {
      cplx acc = 0.0;
      for (Index s = 0; s < l; ++s) acc += Y(r, s) * S(s, l);
      z(r) = acc;
    }
    for (Index k = 0; k < n; ++k) {
      cplx rhs = -v(k) * std::conj(v(l));
      cplx yk = 0.0;
      for (Index r = 0; r <= k; ++r) rhs -= std::conj(S(r, k)) * z(r);
      for (Index r = 0; r < k; ++r) yk += std::conj(S(r, k)) * Y(r, l);
      rhs -= S(l, l) * yk;
      Y(k, l) = rhs / (std::conj(S(k, k)) * S(l, l) - 1.0);
    }
  }
  MatrixXd W = (U * Y * U.adjoint()).real();
  return 0.5 * (W + W.transpose());
}

// sum_j sqrt(max(0, x_j^T W x_j) * scale) over the columns of X; WX is workspace.
double tail_sum(const MatrixXd& W, const MatrixXd& X, double scale, MatrixXd& WX) {
  WX.noalias() = W * X;
  double s = 0.0;
  for (Index j = 0; j < X.cols(); ++j)
    s += std::sqrt(std::max(0.0, X.col(j).dot(WX.col(j))) * scale);
  return s;
}

// ---------------------------------------------------------------------------
// Bracket of int_0^H |g| for one entry and one step (header, step 2).

struct Bound {
  double lo, hi;
};

// int_0^H |p| for the line p from a to b.
double abs_integral_linear(double a, double b, double H) {
  if (a * b >= 0.0) return 0.5 * H * (std::abs(a) + std::abs(b));
  return 0.5 * H * (a * a + b * b) / (std::abs(a) + std::abs(b));
}

Bound step_bound(double a, double b, double I, double H, double K2, double K3) {
  const double absI = std::abs(I);
  const bool same_sign = a * b > 0.0;
  if (same_sign && std::min(std::abs(a), std::abs(b)) > K2 * H * H / 8.0) return {absI, absI};

  // q(u) = a + (b - a) u + c u (1 - u), u = s/H; int_0^1 u(1-u) du = 1/6 fixes c.
  const double c = 6.0 * (I / H - 0.5 * (a + b));
  const double q2 = -c, q1 = b - a + c, q0 = a;
  double roots[2];
  int nr = 0;
  auto keep = [&](double u) {
    if (u > 0.0 && u < 1.0) roots[nr++] = u;
  };
  if (q2 == 0.0) {
    if (q1 != 0.0) keep(-q0 / q1);
  } else {
    const double disc = q1 * q1 - 4.0 * q2 * q0;
    if (disc >= 0.0) {
      const double t = -0.5 * (q1 + std::copysign(std::sqrt(disc), q1));
      if (t != 0.0) {  // t = 0 only for a double root at u = 0
        keep(t / q2);
        keep(q0 / t);
      }
    }
  }
  if (nr == 2 && roots[0] > roots[1]) std::swap(roots[0], roots[1]);

  if (same_sign && nr == 0) {
    double qmin = std::min(std::abs(a), std::abs(b));
    if (q2 != 0.0) {
      const double uv = -q1 / (2.0 * q2);
      if (uv > 0.0 && uv < 1.0) qmin = std::min(qmin, std::abs(q0 + uv * (q1 + uv * q2)));
    }
    if (qmin > 2.0 * K3 * H * H * H / 81.0) return {absI, absI};
  }

  auto F = [&](double u) { return u * (q0 + u * (0.5 * q1 + u * (q2 / 3.0))); };
  double quad = 0.0, prev_F = 0.0;
  for (int k = 0; k <= nr; ++k) {
    const double Fu = F(k < nr ? roots[k] : 1.0);
    quad += std::abs(Fu - prev_F);
    prev_F = Fu;
  }
  quad *= H;
  const double lin = abs_integral_linear(a, b, H);
  const double e2 = K2 * H * H * H / 12.0;
  const double e3 = K3 * H * H * H * H / 72.0;
  const double lo = std::max(absI, std::max(lin - e2, quad - e3));
  const double hi = std::max(lo, std::min(lin + e2, quad + e3));
  return {lo, hi};
}

// ---------------------------------------------------------------------------
// Ladder of exact steps H_l = H0 2^(l - base) (header, step 1).

struct Level {
  bool ready = false;
  double H = 0.0;
  double M = 1.0;  // >= sup_{0 <= s <= H} ||e^{As}||_2
  MatrixXd E, Psi, CPsi;
};

class Ladder {
 public:
  Ladder(const MatrixXd& A, const MatrixXd& C, double H0, double mu)
      : A_(A), C_(C), H0_(H0), mu_plus_(std::max(mu, 0.0)),
        levels_(static_cast<std::size_t>(kFineLevels + kCoarseLevels + 1)) {}

  static constexpr int base() { return kFineLevels; }
  static constexpr int top() { return kFineLevels + kCoarseLevels; }

  const Level& at(int l) {
    Level& L = levels_[static_cast<std::size_t>(l)];
    if (L.ready) return L;
    if (l <= base()) {
      taylor(l, L);
    } else {
      const Level& P = at(l - 1);
      L.H = 2.0 * P.H;
      L.E.noalias() = P.E * P.E;
      L.Psi = P.Psi;
      L.Psi.noalias() += P.E * P.Psi;
      // sup over [0, 2H] <= sup over [0, H] * max(1, ||e^{AH}||) (semigroup property).
      L.M = std::min(std::exp(mu_plus_ * L.H), P.M * std::max(1.0, P.E.norm()));
    }
    L.CPsi.noalias() = C_ * L.Psi;
    L.ready = true;
    return L;
  }

 private:
  void taylor(int l, Level& L) {
    const Index n = A_.rows();
    L.H = std::ldexp(H0_, l - base());
    const double theta = A_.norm() * L.H;  // <= 1/2 by the choice of H0
    // Smallest d with the remainder sum_{k>d} theta^k/(k+1)! below eps/4 (ratio <= 1/2).
    int d = 1;
    double term = theta / 2.0;
    while (term > 0.25 * kEps && d < 40) {
      ++d;
      term *= theta / (d + 1);
    }
    // Horner: S = I + (AH/2)(I + (AH/3)(... (I + AH/(d+1)))), Psi = H S, Phi = I + A Psi.
    MatrixXd S = MatrixXd::Identity(n, n), tmp(n, n);
    for (int k = d; k >= 1; --k) {
      tmp.noalias() = (L.H / (k + 1)) * A_ * S;
      S = tmp;
      S.diagonal().array() += 1.0;
    }
    L.Psi = L.H * S;
    L.E = MatrixXd::Identity(n, n);
    L.E.noalias() += A_ * L.Psi;
    L.M = std::exp(mu_plus_ * L.H);
  }

  const MatrixXd& A_;
  const MatrixXd& C_;
  double H0_, mu_plus_;
  std::vector<Level> levels_;
};

// An uncertain step of one entry, kept for bisection.
struct Piece {
  int row, level;
  long state;  // offset of x (n doubles) in the state pool
  double a, b, I, K2, K3, lo, hi;
  bool live;
};

struct Workspace {
  std::vector<Piece> pieces;
  std::vector<double> pool;
  std::vector<std::vector<int>> heap;
};

double row_max(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, x);
  return m;
}

L1Bracket finish(const std::vector<double>& lo, const std::vector<double>& hi, double u,
                 double rel_gap, double horizon, long steps, bool limits_ok) {
  L1Bracket r;
  r.row_lower.resize(lo.size());
  r.row_upper.resize(hi.size());
  for (std::size_t i = 0; i < lo.size(); ++i) {
    r.row_lower[i] = lo[i] * (1.0 - u);
    r.row_upper[i] = hi[i] * (1.0 + u);
  }
  r.lower = row_max(r.row_lower);
  r.upper = row_max(r.row_upper);
  r.horizon = horizon;
  r.steps = steps;
  r.converged = limits_ok && r.upper - r.lower <= rel_gap * r.lower;
  // A norm that is exactly zero (B = 0 or C = 0 and D = 0) is certified exactly.
  if (r.upper == 0.0) r.converged = limits_ok;
  return r;
}

// ---------------------------------------------------------------------------

L1Bracket l1_discrete(const StateSpace& G, double rel_gap, const MatrixXcd& T,
                      const MatrixXcd& U, double radius) {
  const Index n = G.states(), m = G.inputs(), p = G.outputs();
  const auto pu = static_cast<std::size_t>(p);
  std::vector<double> sum(pu, 0.0), tail(pu, 0.0);
  for (Index i = 0; i < p; ++i) sum[static_cast<std::size_t>(i)] = G.D.row(i).cwiseAbs().sum();

  const double rho = std::max(std::sqrt(radius), 0.5);
  const double scale = 1.0 / (1.0 - rho * rho);
  std::vector<MatrixXd> W(pu);
  for (Index i = 0; i < p; ++i) W[static_cast<std::size_t>(i)] = scaled_stein(T, U, rho, G.C.row(i));
  // Asymptotic decay per sample of the tail bound, for scheduling the checks.
  const double rate = radius > 0.0 ? -std::log(radius) : 50.0;

  MatrixXd X = G.B, Xn(n, m), H(p, m), WX(n, m);
  long k = 0, next_check = 0;
  bool ok = true;
  for (;;) {
    if (k >= next_check) {
      for (Index i = 0; i < p; ++i)
        tail[static_cast<std::size_t>(i)] = tail_sum(W[static_cast<std::size_t>(i)], X, scale, WX);
      const double target = kTailShareDiscrete * rel_gap * row_max(sum);
      const double worst = row_max(tail);
      if (worst <= target) break;
      if (k >= kMaxMarchSteps) {
        ok = false;
        break;
      }
      const double ratio = target > 0.0 ? worst / target : 1e30;
      next_check = k + std::max<long>(8, static_cast<long>(0.5 * std::log(ratio) / rate));
    }
    H.noalias() = G.C * X;
    for (Index i = 0; i < p; ++i) sum[static_cast<std::size_t>(i)] += H.row(i).cwiseAbs().sum();
    Xn.noalias() = G.A * X;
    X.swap(Xn);
    ++k;
  }
  std::vector<double> hi(pu);
  for (std::size_t i = 0; i < pu; ++i) hi[i] = sum[i] + tail[i];
  // Each term: a length-n dot product after k products with A.
  const double u = 4.0 * static_cast<double>(n) * kEps * static_cast<double>(k + n + 2);
  return finish(sum, hi, u, rel_gap, static_cast<double>(k), k, ok);
}

// ---------------------------------------------------------------------------
// Continuous method (header, steps 0-6), one step per function.

// mu(M) = lambda_max((M + M^T) / 2), the logarithmic 2-norm: ||e^{Ms}||_2 <= e^{mu s}.
double log_norm(const MatrixXd& M) {
  // Evaluated first: the solver's compute<MatrixXd> is the one instance of eigen_instances.h, an expression
  // argument would instantiate (and optimise) the whole solver again in this file.
  return Eigen::SelfAdjointEigenSolver<MatrixXd>(MatrixXd(0.5 * (M + M.transpose())), Eigen::EigenvaluesOnly)
      .eigenvalues()
      .maxCoeff();
}

// Diagonal balancing (Parlett-Reinsch, as LAPACK dgebal without permutations): scales x_i by
// powers of 2 until off-diagonal row and column norms are balanced. Returns Ab = D^-1 A D, D = diag(d).
MatrixXd balance_diagonal(const MatrixXd& A, VectorXd& d) {
  const Index n = A.rows();
  d = VectorXd::Ones(n);
  MatrixXd Ab = A;
  bool changed = true;
  for (int sweep = 0; changed && sweep < 64; ++sweep) {
    changed = false;
    for (Index i = 0; i < n; ++i) {
      double c = 0.0, r = 0.0;
      for (Index k = 0; k < n; ++k)
        if (k != i) {
          c += Ab(k, i) * Ab(k, i);
          r += Ab(i, k) * Ab(i, k);
        }
      c = std::sqrt(c);
      r = std::sqrt(r);
      if (c == 0.0 || r == 0.0) continue;
      double f = 1.0;
      const double sum = c + r;
      while (c < r / 2.0) {
        c *= 2.0;
        r /= 2.0;
        f *= 2.0;
      }
      while (c >= r * 2.0) {
        c /= 2.0;
        r *= 2.0;
        f /= 2.0;
      }
      if (c + r < 0.95 * sum) {
        Ab.col(i) *= f;
        Ab.row(i) /= f;
        d(i) *= f;
        changed = true;
      }
    }
  }
  return Ab;
}

// The coordinates z = R x the march runs in (header, step 0).
struct Coordinates {
  StateSpace G;         // (R A R^-1, R B, C R^-1, D)
  double mu = 0.0;      // mu(R A R^-1)
  double cond_S = 1.0;  // cond(R) of the Lyapunov factor; 1 for R = I and R = D^-1
  MatrixXd R_inv;       // x = R_inv z, empty for R = I
};

// Coordinates (header, step 0). g = C e^{At} B is invariant under z = R x; the
// derivative bounds carry a factor sup ||e^{As}|| <= e^{max(mu,0) s}, so we look
// for an R giving a small logarithmic norm mu(R A R^-1) without a large cond(R).
// Candidates: R = I; R = D^-1 (diagonal balancing, exact in powers of 2); and
// R = P^{1/2} D^-1 with (D^-1 A D)^T P + P (D^-1 A D) = -I, for which mu <= 0.
// Each is scored by the factor it puts on K2, K3 at the longest step the march
// is expected to take, H_big = kStepFactor / min |lambda|: cond(R) e^{max(mu,0) H_big}.
Coordinates choose_coordinates(const StateSpace& G0sys, const MatrixXcd& T, const MatrixXcd& U) {
  const Index n = G0sys.states();
  double lam_min = std::numeric_limits<double>::infinity();
  for (Index k = 0; k < n; ++k) lam_min = std::min(lam_min, std::abs(T(k, k)));
  const double H_big = kStepFactor / lam_min;
  auto score = [&](double mu_c, double cond_c) {
    return std::log(cond_c) + std::max(mu_c, 0.0) * H_big;
  };
  Coordinates co;
  co.G = G0sys;
  co.mu = log_norm(co.G.A);
  if (!(co.mu > 0.0)) return co;
  VectorXd d;
  const MatrixXd Ab = balance_diagonal(G0sys.A, d);
  const double mu_b = log_norm(Ab);
  double best = score(co.mu, 1.0);
  if (score(mu_b, 1.0) < best) {
    best = score(mu_b, 1.0);
    co.G.A = Ab;
    co.G.B = d.cwiseInverse().asDiagonal() * G0sys.B;
    co.G.C = G0sys.C * d.asDiagonal();
    co.R_inv = d.asDiagonal();
    co.mu = mu_b;
  }
  // P' = D^-1 P D^-1 solves A^T P' + P' A = -D^-2 on the Schur form of A itself.
  const MatrixXcd Ut = U.adjoint();
  const MatrixXcd Qt = Ut * d.array().square().inverse().matrix().asDiagonal() * U;
  const MatrixXd P = d.asDiagonal() * shifted_lyapunov(T, U, 0.0, Qt) * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(P);
  const VectorXd lam = eig.eigenvalues();
  if (lam.minCoeff() > 0.0) {
    const MatrixXd& V = eig.eigenvectors();
    const MatrixXd S = V * lam.cwiseSqrt().asDiagonal() * V.transpose();
    const MatrixXd Si = V * lam.cwiseSqrt().cwiseInverse().asDiagonal() * V.transpose();
    const MatrixXd At = S * Ab * Si;
    const double mu_t = log_norm(At), cond_t = std::sqrt(lam.maxCoeff() / lam.minCoeff());
    if (score(mu_t, cond_t) < best) {
      co.G.A = At;
      co.G.B = S * (d.cwiseInverse().asDiagonal() * G0sys.B);
      co.G.C = G0sys.C * d.asDiagonal() * Si;
      co.R_inv = d.asDiagonal() * Si;
      co.mu = mu_t;
      co.cond_S = cond_t;
    }
  }
  return co;
}

// Row norms ||C_i||, ||C_i A||, ||C_i A^2||, ||C_i A^3|| for the derivative bounds K2, K3 (header, step 2).
struct RowNorms {
  VectorXd C, CA, CA2, CA3;
};

RowNorms derivative_row_norms(const MatrixXd& A, const MatrixXd& C) {
  const Index p = C.rows();
  const MatrixXd CA = C * A, CA2 = CA * A, CA3 = CA2 * A;
  RowNorms r{VectorXd(p), VectorXd(p), VectorXd(p), VectorXd(p)};
  for (Index i = 0; i < p; ++i) {
    r.C(i) = C.row(i).norm();
    r.CA(i) = CA.row(i).norm();
    r.CA2(i) = CA2.row(i).norm();
    r.CA3(i) = CA3.row(i).norm();
  }
  return r;
}

// Tail certificates (header, step 3): per output row i, (A + alpha I)^T W_i + W_i (A + alpha I)
// = -C_i^T C_i, solved in the original coordinates (whose Schur form we have), then
// x^T W x = z^T (R^-T W R^-1) z for z = R x.
std::vector<MatrixXd> tail_certificates(const StateSpace& G0sys, const MatrixXcd& T, const MatrixXcd& U,
                                        double alpha, const MatrixXd& R_inv) {
  const Index p = G0sys.outputs();
  std::vector<MatrixXd> W(static_cast<std::size_t>(p));
  for (Index i = 0; i < p; ++i) {
    MatrixXd& Wi = W[static_cast<std::size_t>(i)];
    Wi = shifted_lyapunov(T, U, alpha, Eigen::RowVectorXd(G0sys.C.row(i)));
    if (R_inv.size() > 0) Wi = R_inv.transpose() * Wi * R_inv;
  }
  return W;
}

// Per-thread buffers keep their capacity between calls: in an optimisation loop
// the pieces and states then cost no fresh allocations (nor page faults).
Workspace& thread_workspace() {
  thread_local Workspace ws;
  return ws;
}

// Orders piece indices by gap, for the per-row max-heaps of the refinement (header, step 5).
struct GapLess {
  const std::vector<Piece>* pieces;
  bool operator()(int x, int y) const {
    const Piece& P = (*pieces)[static_cast<std::size_t>(x)];
    const Piece& Q = (*pieces)[static_cast<std::size_t>(y)];
    return P.hi - P.lo < Q.hi - Q.lo;
  }
};

// The continuous bracket: march (steps 1-4), refine (step 5), sum (step 6 and the allowance).
class ContinuousL1 {
 public:
  ContinuousL1(const StateSpace& G0sys, double rel_gap, const MatrixXcd& T, const MatrixXcd& U, double decay)
      : n_(G0sys.states()), m_(G0sys.inputs()), p_(G0sys.outputs()), pu_(static_cast<std::size_t>(p_)),
        rel_gap_(rel_gap), decay_(decay), co_(choose_coordinates(G0sys, T, U)), A_(co_.G.A), C_(co_.G.C),
        A2_(A_ * A_), norms_(derivative_row_norms(A_, C_)), tail_scale_(1.0 / (2.0 * (0.5 * decay))),
        W_(tail_certificates(G0sys, T, U, 0.5 * decay, co_.R_inv)), H0_(0.5 / A_.norm()),
        ladder_(A_, C_, H0_, co_.mu), fixed_(pu_), exact_lo_(pu_, 0.0), exact_hi_(pu_, 0.0), frozen_(pu_, 0.0),
        lo_(pu_, 0.0), hi_(pu_, 0.0), tail_(pu_, 0.0), ws_(thread_workspace()), pieces_(ws_.pieces),
        pool_(ws_.pool), X_(co_.G.B), Xn_(n_, m_), G0_(p_, m_), G1_(p_, m_), Ig_(p_, m_), Y_(n_, m_), WX_(n_, m_),
        xnorm_(m_), ynorm_(m_), yv_(n_), have_y_(static_cast<std::size_t>(m_)) {
    for (Index i = 0; i < p_; ++i) fixed_[static_cast<std::size_t>(i)] = co_.G.D.row(i).cwiseAbs().sum();
    lower_run_ = row_max(fixed_);
    pieces_.clear();
    pool_.clear();
    G0_.noalias() = C_ * X_;
  }

  L1Bracket run() {
    march();
    refine();
    return result();
  }

 private:
  // Steps 1-4: exact steps until the tail test passes, every entry's step bracketed.
  void march() {
    while (!march_done()) {
      std::fill(have_y_.begin(), have_y_.end(), 0);
      for (Index j = 0; j < m_; ++j) xnorm_(j) = X_.col(j).norm();
      if (k_ % kAdaptEvery == 0) choose_level();
      const Level& L = ladder_.at(level_);
      Ig_.noalias() = L.CPsi * X_;
      Xn_.noalias() = L.E * X_;
      G1_.noalias() = C_ * Xn_;
      for (Index j = 0; j < m_; ++j)
        for (Index i = 0; i < p_; ++i) bound_entry(i, j, L);
      for (std::size_t i = 0; i < pu_; ++i)
        lower_run_ = std::max(lower_run_, fixed_[i] + exact_lo_[i] + lo_[i]);
      X_.swap(Xn_);
      G0_.swap(G1_);
      t_ += L.H;
      equivalent_steps_ += std::ldexp(1.0, level_ - Ladder::base());
      ++k_;
    }
  }

  // The tail test of step 3 at the scheduled times: true when sum_j of the tails of every row is
  // <= kTailShareContinuous rel_gap lower (or the march limit is hit; then ok_ = false). Schedules
  // the next check from the observed decay of the tail bound.
  bool march_done() {
    if (!(t_ >= next_check_)) return false;
    for (Index i = 0; i < p_; ++i)
      tail_[static_cast<std::size_t>(i)] = tail_sum(W_[static_cast<std::size_t>(i)], X_, tail_scale_, WX_);
    const double target = kTailShareContinuous * rel_gap_ * lower_run_;
    const double worst = row_max(tail_);
    if (worst <= target) return true;
    if (k_ >= kMaxMarchSteps) {
      ok_ = false;
      return true;
    }
    // The tail bound decays like e^{-decay t} eventually, faster at first.
    double rate = decay_;
    if (last_tail_ > 0.0 && worst > 0.0 && t_ > last_tail_t_)
      rate = std::max(rate, std::log(last_tail_ / worst) / (t_ - last_tail_t_));
    last_tail_ = worst;
    last_tail_t_ = t_;
    const double ratio = target > 0.0 ? worst / target : 1e30;
    next_check_ = t_ + std::max(8.0 * ladder_.at(level_).H, 0.5 * std::log(ratio) / rate);
    return false;
  }

  // Step length (header, step 4): the ladder level closest below kStepFactor / w, with the
  // current time scale w^2 = ||A^2 X||_F / ||X||_F.
  void choose_level() {
    Y_.noalias() = A2_ * X_;
    for (Index j = 0; j < m_; ++j) {
      ynorm_(j) = Y_.col(j).norm();
      have_y_[static_cast<std::size_t>(j)] = 1;
    }
    // Aggregated over the columns, so that a column that has decayed away (a
    // fast mode alone) no longer holds the step down.
    const double xf = X_.norm();
    const double w2 = xf > 0.0 ? Y_.norm() / xf : 0.0;
    int up = kCoarseLevels;
    if (w2 > 0.0) {
      const double want = kStepFactor / std::sqrt(w2);
      up = static_cast<int>(std::floor(std::log2(std::max(want / H0_, 1.0))));
    }
    level_ = Ladder::base() + std::min(up, kCoarseLevels);
  }

  // Step 2 for entry (i, j) over the step L: its bracket, with K2, K3 from the cheaper of the two
  // products tried first; exact or small brackets are summed, the others kept as pieces (step 5).
  void bound_entry(Index i, Index j, const Level& L) {
    const double a = G0_(i, j), b = G1_(i, j), I = Ig_(i, j);
    double K2 = L.M * norms_.CA2(i) * xnorm_(j), K3 = L.M * norms_.CA3(i) * xnorm_(j);
    Bound bd = step_bound(a, b, I, L.H, K2, K3);
    if (bd.hi > bd.lo) {
      auto ju = static_cast<std::size_t>(j);
      if (!have_y_[ju]) {
        yv_.noalias() = A2_ * X_.col(j);
        ynorm_(j) = yv_.norm();
        have_y_[ju] = 1;
      }
      K2 = std::min(K2, L.M * norms_.C(i) * ynorm_(j));
      K3 = std::min(K3, L.M * norms_.CA(i) * ynorm_(j));
      bd = step_bound(a, b, I, L.H, K2, K3);
    }
    const auto iu = static_cast<std::size_t>(i);
    const double gap = bd.hi - bd.lo;
    if (gap <= 0.0 || frozen_[iu] + gap <= kFrozenShare * rel_gap_ * lower_run_) {
      // Exact, or too small to be worth refining: the lower bound only grows, so
      // the frozen gaps stay within kFrozenShare * rel_gap * lower at the end.
      exact_lo_[iu] += bd.lo;
      exact_hi_[iu] += bd.hi;
      frozen_[iu] += gap;
    } else {
      lo_[iu] += bd.lo;
      hi_[iu] += bd.hi;
      const long off = static_cast<long>(pool_.size());
      pool_.insert(pool_.end(), X_.col(j).data(), X_.col(j).data() + n_);
      pieces_.push_back({static_cast<int>(i), level_, off, a, b, I, K2, K3, bd.lo, bd.hi, true});
    }
  }

  // Rounding allowance u (header, certification). First-order estimate: the Taylor step is
  // accurate to ~2 n eps, each doubling doubles that, each march step adds it once; the change
  // of coordinates costs ~n eps cond(R) once.
  double allowance() const {
    return 4.0 * static_cast<double>(n_) * kEps * (equivalent_steps_ + static_cast<double>(n_) * co_.cond_S);
  }

  // Greedy bisection (header, step 5): per-row max-heaps of pieces by gap; the largest gap of the
  // row of largest upper bound is halved until the gap target holds.
  void refine() {
    const GapLess gap_less{&pieces_};
    std::vector<std::vector<int>>& heap = ws_.heap;
    if (heap.size() < pu_) heap.resize(pu_);
    for (auto& h : heap) h.clear();
    for (std::size_t q = 0; q < pieces_.size(); ++q)
      heap[static_cast<std::size_t>(pieces_[q].row)].push_back(static_cast<int>(q));
    for (auto& h : heap) std::make_heap(h.begin(), h.end(), gap_less);
    for (;;) {
      const double u = allowance();
      double Lstar = 0.0, Ustar = -1.0;
      std::size_t istar = 0;
      for (std::size_t i = 0; i < pu_; ++i) {
        Lstar = std::max(Lstar, fixed_[i] + exact_lo_[i] + lo_[i]);
        const double Ui = fixed_[i] + exact_hi_[i] + hi_[i] + tail_[i];
        if (Ui > Ustar) {
          Ustar = Ui;
          istar = i;
        }
      }
      // A gap below the rounding allowance cannot be certified: stop at 4 u.
      const double rel_eff = std::max(rel_gap_, 4.0 * u);
      if (pu_ == 0 || Ustar * (1.0 + u) <= Lstar * (1.0 - u) * (1.0 + rel_eff)) break;
      auto& h = heap[istar];
      if (h.empty() || bisections_ >= kMaxBisections) {
        ok_ = false;
        break;
      }
      std::pop_heap(h.begin(), h.end(), gap_less);
      const int q = h.back();
      h.pop_back();
      bisect(q, istar, h, gap_less);
    }
  }

  // Halves piece q of row istar with the next finer ladder level (one n x n matrix-vector
  // product); the halves go back on the row's heap h unless exact.
  void bisect(int q, std::size_t istar, std::vector<int>& h, const GapLess& gap_less) {
    const Piece P = pieces_[static_cast<std::size_t>(q)];
    if (P.level == 0) return;  // finest step: keep its bracket as it is
    const Level& Lc = ladder_.at(P.level - 1);
    const Eigen::Map<const VectorXd> x(pool_.data() + P.state, n_);
    xm_.resize(n_);
    xm_.noalias() = Lc.E * x;
    const auto i = static_cast<Index>(P.row);
    const double gm = C_.row(i).dot(xm_);
    const double I1 = Lc.CPsi.row(i).dot(x), I2 = Lc.CPsi.row(i).dot(xm_);
    const double Kx = x.norm(), Kxm = xm_.norm();
    const double K2a = std::min(P.K2, Lc.M * norms_.CA2(i) * Kx), K3a = std::min(P.K3, Lc.M * norms_.CA3(i) * Kx);
    const double K2b = std::min(P.K2, Lc.M * norms_.CA2(i) * Kxm), K3b = std::min(P.K3, Lc.M * norms_.CA3(i) * Kxm);
    Bound b1 = step_bound(P.a, gm, I1, Lc.H, K2a, K3a);
    Bound b2 = step_bound(gm, P.b, I2, Lc.H, K2b, K3b);
    // The parent's bracket also bounds each half: int_1 = int_P - int_2 lies in
    // [P.lo - b2.hi, P.hi - b2.lo]. Intersect (both are rigorous).
    const Bound c1{std::max(b1.lo, P.lo - b2.hi), std::min(b1.hi, P.hi - b2.lo)};
    const Bound c2{std::max(b2.lo, P.lo - b1.hi), std::min(b2.hi, P.hi - b1.lo)};
    b1 = {c1.lo, std::max(c1.lo, c1.hi)};
    b2 = {c2.lo, std::max(c2.lo, c2.hi)};
    ++bisections_;
    pieces_[static_cast<std::size_t>(q)].live = false;
    lo_[istar] += b1.lo + b2.lo - P.lo;
    hi_[istar] += b1.hi + b2.hi - P.hi;
    // The left half reuses the parent's state; the right half stores xm.
    pieces_.push_back({P.row, P.level - 1, P.state, P.a, gm, I1, K2a, K3a, b1.lo, b1.hi, true});
    if (b1.hi > b1.lo) {
      h.push_back(static_cast<int>(pieces_.size() - 1));
      std::push_heap(h.begin(), h.end(), gap_less);
    }
    if (b2.hi > b2.lo) {
      const long off = static_cast<long>(pool_.size());
      pool_.insert(pool_.end(), xm_.data(), xm_.data() + n_);
      pieces_.push_back({P.row, P.level - 1, off, gm, P.b, I2, K2b, K3b, b2.lo, b2.hi, true});
      h.push_back(static_cast<int>(pieces_.size() - 1));
      std::push_heap(h.begin(), h.end(), gap_less);
    } else {
      pieces_.push_back({P.row, P.level - 1, -1, gm, P.b, I2, K2b, K3b, b2.lo, b2.hi, true});
    }
  }

  // Row sums (steps 5, 6): |D|, the certified steps, the tails and the live pieces, summed afresh
  // (the running sums drift by rounding), widened by the allowance.
  L1Bracket result() const {
    std::vector<double> rlo(fixed_), rhi(fixed_);
    for (std::size_t i = 0; i < pu_; ++i) {
      rlo[i] += exact_lo_[i];
      rhi[i] += exact_hi_[i] + tail_[i];
    }
    for (const Piece& P : pieces_) {
      if (!P.live) continue;
      rlo[static_cast<std::size_t>(P.row)] += P.lo;
      rhi[static_cast<std::size_t>(P.row)] += P.hi;
    }
    return finish(rlo, rhi, allowance(), rel_gap_, t_, k_ + bisections_, ok_);
  }

  const Index n_, m_, p_;
  const std::size_t pu_;
  const double rel_gap_, decay_;
  const Coordinates co_;
  const MatrixXd& A_;  // co_.G.A
  const MatrixXd& C_;  // co_.G.C
  const MatrixXd A2_;
  const RowNorms norms_;
  const double tail_scale_;           // 1 / (2 alpha), alpha = decay / 2
  const std::vector<MatrixXd> W_;     // tail certificates per row
  const double H0_;                   // base step 1 / (2 ||A||_F)
  Ladder ladder_;
  // Row sums: |D| (fixed); certified steps and frozen pieces (exact_lo/hi);
  // stored pieces (lo/hi); frozen: the gap of the frozen pieces.
  std::vector<double> fixed_, exact_lo_, exact_hi_, frozen_, lo_, hi_, tail_;
  double lower_run_ = 0.0;  // max_i of the row lower bounds so far
  Workspace& ws_;
  std::vector<Piece>& pieces_;
  std::vector<double>& pool_;
  MatrixXd X_, Xn_, G0_, G1_, Ig_, Y_, WX_;
  VectorXd xnorm_, ynorm_, yv_, xm_;
  std::vector<char> have_y_;
  double t_ = 0.0, next_check_ = 0.0, equivalent_steps_ = 0.0;
  double last_tail_ = -1.0, last_tail_t_ = 0.0;
  long k_ = 0, bisections_ = 0;
  int level_ = Ladder::base();
  bool ok_ = true;
};

L1Bracket l1_continuous(const StateSpace& G, double rel_gap, const MatrixXcd& T, const MatrixXcd& U,
                        double decay) {
  return ContinuousL1(G, rel_gap, T, U, decay).run();
}

}  // namespace

L1Bracket l1_norm(const StateSpace& G, double rel_gap) {
  check_state_space(G, "l1_norm");
  if (!(std::isfinite(rel_gap) && rel_gap > 0.0))
    throw std::invalid_argument(fmt::format("l1_norm: rel_gap = {} is not a finite number > 0", rel_gap));
  const Index n = G.states(), p = G.outputs();
  if (n == 0 || G.inputs() == 0 || p == 0) {
    std::vector<double> rows(static_cast<std::size_t>(p));
    for (Index i = 0; i < p; ++i) rows[static_cast<std::size_t>(i)] = G.D.row(i).cwiseAbs().sum();
    return finish(rows, rows, 0.0, rel_gap, 0.0, 0, true);
  }

  // One complex Schur form serves the stability check (its diagonal) and all tail equations.
  const Eigen::ComplexSchur<MatrixXd> schur(G.A);
  if (schur.info() != Eigen::Success)
    throw std::domain_error("l1_norm: the Schur decomposition of A did not converge");
  const MatrixXcd& T = schur.matrixT();
  const MatrixXcd& U = schur.matrixU();
  Index worst = 0;
  if (G.discrete()) {
    for (Index k = 1; k < n; ++k)
      if (std::abs(T(k, k)) > std::abs(T(worst, worst))) worst = k;
    const cplx z = T(worst, worst);
    if (!(std::abs(z) < 1.0))
      throw std::domain_error(fmt::format(
          "l1_norm: the discrete system is not asymptotically stable: pole z = {}{:+}j has |z| = {} >= 1",
          z.real() + 0.0, z.imag() + 0.0, std::abs(z)));
    return l1_discrete(G, rel_gap, T, U, std::abs(z));
  }
  for (Index k = 1; k < n; ++k)
    if (T(k, k).real() > T(worst, worst).real()) worst = k;
  const cplx s = T(worst, worst);
  if (!(s.real() < 0.0))
    throw std::domain_error(fmt::format(
        "l1_norm: the system is not asymptotically stable: pole s = {}{:+}j has real part {} >= 0",
        s.real() + 0.0, s.imag() + 0.0, s.real() + 0.0));  // + 0.0 prints -0 as 0
  return l1_continuous(G, rel_gap, T, U, -s.real());
}

}  // namespace amcgen
