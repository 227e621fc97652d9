#include "amcgen/numerics/disk_margin.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>
#include <utility>
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;
using cd = std::complex<double>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// log d_i - log d_1 is kept within +-kLogDBound: ratios up to e^60 already reduce a
// coupling entry below eps relative to any diagonal one, which is all the limit
// d -> inf of a reducible (triangular) M can buy.
constexpr double kLogDBound = 30.0;

// Ellipsoid polish of the D-scaling: triggered when the two largest squared singular values at
// BOBYQA's point are within this relative gap; initial radius (log d) and step cap.
constexpr double kKinkGap = 1e-2;
constexpr double kPolishRadius = 0.5;
constexpr int kPolishSteps = 2000;

// Grid peaks below this fraction of the largest grid value are not refined: with grid points at
// every closed-loop resonance a sampled peak is within a few per cent of its true height.
constexpr double kRefineFraction = 0.5;

// The closed loop in the form used at every frequency:
//   S(s) = E + Ch (s I - H)^-1 Bh,  H = Q^T Acl Q upper Hessenberg,
// from u = w - K y, y = C x + D u  =>  u = E (w - K C x), E = (I + K D)^-1,
//   x' = Acl x + B E w,  Acl = A - B E K C,  u = -E K C x + E w.
struct ClosedLoop {
  Index n = 0, m = 0;
  double Ts = 0.0;
  MatrixXd H;
  MatrixXcd Bh, Ch, E;
  VectorXcd closed_poles, open_poles;
  bool stable = true;
};

ClosedLoop make_closed_loop(const StateSpace& P, const MatrixXd& K, double sigma, const char* who) {
  check_state_space(P, who);
  if (K.rows() != P.inputs() || K.cols() != P.outputs()) {
    throw std::invalid_argument(fmt::format("{}: K is {}x{}, expected {}x{} (inputs x outputs of P)",
                                            who, K.rows(), K.cols(), P.inputs(), P.outputs()));
  }
  if (P.inputs() == 0) throw std::invalid_argument(fmt::format("{}: P has no inputs", who));
  if (!K.allFinite()) throw std::invalid_argument(fmt::format("{}: K has a non-finite entry", who));
  if (!std::isfinite(sigma)) throw std::invalid_argument(fmt::format("{}: sigma = {} is not finite", who, sigma));

  ClosedLoop cl;
  cl.n = P.states();
  cl.m = P.inputs();
  cl.Ts = P.Ts;
  const MatrixXd IKD = MatrixXd::Identity(cl.m, cl.m) + K * P.D;
  Eigen::PartialPivLU<MatrixXd> lu(IKD);
  const double rcond = lu.rcond();
  if (!(rcond > std::numeric_limits<double>::epsilon())) {
    throw std::domain_error(fmt::format("{}: I + K D is singular (rcond = {:.3g}): the loop is ill-posed", who, rcond));
  }
  const MatrixXd E = lu.inverse();
  cl.E = E.cast<cd>();
  if (cl.n == 0) return cl;

  const MatrixXd EKC = E * K * P.C;
  const MatrixXd Acl = P.A - P.B * EKC;
  cl.closed_poles = Eigen::EigenSolver<MatrixXd>(Acl, false).eigenvalues();
  cl.open_poles = Eigen::EigenSolver<MatrixXd>(P.A, false).eigenvalues();
  for (Index k = 0; k < cl.n; ++k) {
    const cd p = cl.closed_poles(k);
    if (P.discrete() ? !(std::abs(p) < 1.0) : !(p.real() < 0.0)) cl.stable = false;
  }
  Eigen::HessenbergDecomposition<MatrixXd> hess(Acl);
  cl.H = hess.matrixH();
  const MatrixXd Q = hess.matrixQ();
  cl.Bh = (Q.transpose() * P.B * E).cast<cd>();
  cl.Ch = (-EKC * Q).cast<cd>();
  return cl;
}

// Evaluates M(w) = S(e(w)) + shift I with preallocated workspace: the shifted
// Hessenberg system (s I - H) X = Bh is solved by Gaussian elimination with
// partial pivoting between adjacent rows, O(n^2 m) flops (Laub, "Efficient
// multivariable frequency response computations", IEEE TAC 26(2), 1981).
class ShiftedSensitivity {
 public:
  ShiftedSensitivity(const ClosedLoop& cl, double shift)
      : cl_(cl), shift_(shift), W_(cl.n, cl.n), X_(cl.n, cl.m), M_(cl.m, cl.m) {}

  const MatrixXcd& at(double omega) {
    const Index n = cl_.n;
    if (n == 0 || std::isinf(omega)) {
      M_ = cl_.E;  // S(inf) = E (continuous only; callers reject inf in discrete time)
    } else {
      const cd s = cl_.Ts > 0.0 ? std::polar(1.0, omega * cl_.Ts) : cd(0.0, omega);
      W_ = -cl_.H.cast<cd>();
      W_.diagonal().array() += s;
      X_ = cl_.Bh;
      for (Index k = 0; k + 1 < n; ++k) {
        if (std::norm(W_(k + 1, k)) > std::norm(W_(k, k))) {
          W_.row(k).tail(n - k).swap(W_.row(k + 1).tail(n - k));
          X_.row(k).swap(X_.row(k + 1));
        }
        if (W_(k, k) == 0.0) pole_error(omega);
        const cd l = W_(k + 1, k) / W_(k, k);
        if (l != 0.0) {
          W_.row(k + 1).tail(n - k - 1) -= l * W_.row(k).tail(n - k - 1);
          X_.row(k + 1) -= l * X_.row(k);
        }
      }
      if (W_(n - 1, n - 1) == 0.0) pole_error(omega);
      W_.triangularView<Eigen::Upper>().solveInPlace(X_);
      M_.noalias() = cl_.Ch * X_;
      M_ += cl_.E;
    }
    M_.diagonal().array() += shift_;
    return M_;
  }

 private:
  [[noreturn]] static void pole_error(double omega) {
    throw std::domain_error(fmt::format("disk_margin: w = {} rad/s is a closed-loop pole", omega));
  }
  const ClosedLoop& cl_;
  double shift_;
  MatrixXcd W_, X_, M_;
};

// Golden-section search for the maximum of a unimodal f on [a, b]; returns (x, f(x)).
template <class F>
std::pair<double, double> golden_max(F&& f, double a, double b, double tol) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - r * (b - a), x2 = a + r * (b - a);
  double f1 = f(x1), f2 = f(x2);
  while (b - a > tol) {
    if (f1 >= f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - r * (b - a);
      f1 = f(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + r * (b - a);
      f2 = f(x2);
    }
  }
  return f1 >= f2 ? std::make_pair(x1, f1) : std::make_pair(x2, f2);
}

// min over x (x_0 = 0) of sigma_max(diag(e^x) M diag(e^-x)), with reusable workspace.
class MuSolver {
 public:
  explicit MuSolver(Index m)
      : m_(m), N_(m, m), G_(m, m), eig_(m), eigv_(m), xs_(m), best_x_(m), d_(m),
        pc_(static_cast<std::size_t>(m)), pg_(static_cast<std::size_t>(m)), pEg_(static_cast<std::size_t>(m)),
        pE_(static_cast<std::size_t>(m * m)) {
    if (m_ >= 3) {
      opt_ = nlopt::opt(nlopt::LN_BOBYQA, static_cast<unsigned>(m_ - 1));
      opt_.set_lower_bounds(-kLogDBound);
      opt_.set_upper_bounds(kLogDBound);
      opt_.set_min_objective(&MuSolver::nlopt_objective, this);
      // xtol: a kink of sigma_max (repeated singular value at the optimum) turns an error
      // in log d of 1e-9 into a relative error of about 1e-9 in the bound.
      opt_.set_xtol_abs(1e-10);
      opt_.set_ftol_rel(1e-14);
      opt_.set_maxeval(static_cast<int>(400 * m_));
    }
  }

  /// sigma_max(D M D^-1) at the scaling x (size m): an upper bound on solve(M).
  double scaled_norm_at(const MatrixXcd& M, const VectorXd& x) {
    if (m_ == 1) return std::abs(M(0, 0));
    M_ = &M;
    return scaled_norm(x);
  }

  double solve(const MatrixXcd& M, VectorXd& x, bool warm) {
    M_ = &M;
    if (m_ == 1) {
      x.setZero(1);
      return std::abs(M(0, 0));
    }
    // Candidate starts: D = I (so the bound never exceeds sigma_max(M)), Osborne's
    // balancing, and the caller's warm start; every evaluation updates best_x_.
    best_f_ = kInf;
    xs_.setZero();
    scaled_norm(xs_);
    osborne(M, xs_);
    scaled_norm(xs_);
    double step = 0.5;
    if (warm && x.size() == m_ && scaled_norm(x) <= best_f_) {
      step = 0.1;  // neighbouring frequencies have nearby optimal scalings
    }
    xs_ = best_x_;
    if (m_ == 2) {
      solve_1d(step);
    } else {
      std::vector<double> x0(xs_.data() + 1, xs_.data() + m_);
      opt_.set_initial_step(step);
      double fopt = 0.0;
      try {
        opt_.optimize(x0, fopt);
      } catch (const nlopt::roundoff_limited&) {
        // the best point seen is kept by the objective; roundoff at a kink is expected
      }
      // BOBYQA's quadratic model stalls (~1e-6 relative above the minimum) where the optimum
      // has a repeated largest singular value, which real M (w = 0) often has.
      xs_ = best_x_;
      scaled_norm(xs_);
      const double l1 = eig_.eigenvalues()(m_ - 1), l2 = eig_.eigenvalues()(m_ - 2);
      if (l1 - l2 < kKinkGap * l1) ellipsoid_polish();
    }
    x = best_x_;
    return best_f_;
  }

 private:
  // sigma_max(D M D^-1) through the largest eigenvalue of N^H N: its absolute error is
  // eps sigma_max^2, i.e. a relative error of eps in sigma_max, which is all we need.
  double scaled_norm(const VectorXd& x) {
    const MatrixXcd& M = *M_;
    for (Index i = 0; i < m_; ++i) d_(i) = std::exp(x(i));
    for (Index j = 0; j < m_; ++j)
      for (Index i = 0; i < m_; ++i) N_(i, j) = M(i, j) * (d_(i) / d_(j));
    G_.noalias() = N_.adjoint() * N_;
    eig_.compute(G_, Eigen::EigenvaluesOnly);
    const double f = std::sqrt(std::max(eig_.eigenvalues()(m_ - 1), 0.0));
    if (f < best_f_) {
      best_f_ = f;
      best_x_ = x;
    }
    return f;
  }

  // Shor's ellipsoid method on the convex, nonsmooth f(x) = sigma_max(D M D^-1) from best_x_,
  // initial ball of radius kPolishRadius in log d. A subgradient is the gradient of the active
  // piece Re(u^H N v): g_i = sigma (|u_i|^2 - |v_i|^2) with (u, v) a top singular pair. It
  // stops when sqrt(g^T E g), which bounds f(c) - f* while the minimiser is in the ellipsoid,
  // falls below 1e-12 f: about 250 steps for n = m - 1 = 3 free scalings.
  void ellipsoid_polish() {
    const Index n = m_ - 1;
    Eigen::Map<VectorXd> c(pc_.data(), n);
    Eigen::Map<MatrixXd> E(pE_.data(), n, n);
    Eigen::Map<VectorXd> g(pg_.data(), n), Eg(pEg_.data(), n);
    c = best_x_.tail(n);
    E.setIdentity();
    E *= kPolishRadius * kPolishRadius;
    const double dn = static_cast<double>(n);
    for (int it = 0; it < kPolishSteps; ++it) {
      xs_(0) = 0.0;
      xs_.tail(n) = c;
      const double f = scaled_norm(xs_);
      if (!std::isfinite(f)) break;
      eigv_.compute(G_);
      const auto v = eigv_.eigenvectors().col(m_ - 1);
      for (Index i = 1; i < m_; ++i) {
        const cd Nv = N_.row(i) * v;
        g(i - 1) = std::norm(Nv) / f - f * std::norm(v(i));  // sigma (|u_i|^2 - |v_i|^2), u = N v / sigma
      }
      Eg.noalias() = E * g;
      const double gEg = g.dot(Eg);
      if (!(gEg > 1e-24 * f * f)) break;
      Eg /= std::sqrt(gEg);
      c -= Eg / (dn + 1.0);
      E.noalias() -= (2.0 / (dn + 1.0)) * Eg * Eg.transpose();
      E *= dn * dn / (dn * dn - 1.0);
      if ((c.array().abs() > kLogDBound).any()) break;
    }
  }

  static double nlopt_objective(unsigned n, const double* x, double* grad, void* data) {
    (void)grad;  // derivative-free
    auto* self = static_cast<MuSolver*>(data);
    self->xs_(0) = 0.0;
    for (unsigned i = 0; i < n; ++i) self->xs_(i + 1) = x[i];
    return self->scaled_norm(self->xs_);
  }

  // Convex in x_1: bracket the minimum by doubling steps from the start, then golden section.
  void solve_1d(double step) {
    const double x0 = xs_(1);
    auto f = [this](double t) {
      xs_(0) = 0.0;
      xs_(1) = std::clamp(t, -kLogDBound, kLogDBound);
      return scaled_norm(xs_);
    };
    const double f0 = f(x0);
    double lo = x0 - step, hi = x0 + step;
    double flo = f(lo), fhi = f(hi);
    double h = step;
    while (flo < f0 && lo > -kLogDBound) {
      h *= 2.0;
      lo = x0 - h;
      flo = f(lo);
    }
    h = step;
    while (fhi < f0 && hi < kLogDBound) {
      h *= 2.0;
      hi = x0 + h;
      fhi = f(hi);
    }
    lo = std::max(lo, -kLogDBound);
    hi = std::min(hi, kLogDBound);
    golden_max([&f](double t) { return -f(t); }, lo, hi, 1e-10);
  }

  // Osborne (1960) balancing: cyclic minimisation of ||D M D^-1||_F over each d_k in closed
  // form, d_k^4 = (sum_i |m_ik|^2 d_i^2) / (sum_j |m_kj|^2 / d_j^2). A few sweeps give a
  // starting point close to the sigma_max-optimal scaling.
  void osborne(const MatrixXcd& M, VectorXd& x) const {
    x.setZero(m_);
    for (int sweep = 0; sweep < 8; ++sweep) {
      for (Index k = 0; k < m_; ++k) {
        double row = 0.0, col = 0.0;
        for (Index j = 0; j < m_; ++j) {
          if (j == k) continue;
          row += std::norm(M(k, j)) * std::exp(-2.0 * x(j));
          col += std::norm(M(j, k)) * std::exp(2.0 * x(j));
        }
        if (row > 0.0 && col > 0.0) {
          x(k) = 0.25 * std::log(col / row);
        } else if (row > 0.0) {
          x(k) = -kLogDBound;  // column k is decoupled: shrink row k's couplings away
        } else if (col > 0.0) {
          x(k) = kLogDBound;
        }
      }
      x.array() -= x(0);
      x = x.cwiseMax(-kLogDBound).cwiseMin(kLogDBound);
    }
  }

  Index m_;
  const MatrixXcd* M_ = nullptr;
  MatrixXcd N_, G_;
  Eigen::SelfAdjointEigenSolver<MatrixXcd> eig_, eigv_;
  VectorXd xs_, best_x_, d_;
  std::vector<double> pc_, pg_, pEg_, pE_;  // ellipsoid workspace (centre, subgradient, E g, E)
  double best_f_ = kInf;
  nlopt::opt opt_;
};

// Frequencies worth a grid: the magnitude of every pole (open and closed loop) and, for the
// closed-loop ones, the damped frequency and the resonance peak w_n sqrt(1 - 2 zeta^2).
// Continuous-time equivalents s = log(z)/Ts for a discrete loop.
std::vector<double> frequency_grid(const ClosedLoop& cl) {
  const bool discrete = cl.Ts > 0.0;
  const double nyquist = discrete ? kPi / cl.Ts : kInf;
  auto to_s = [&](cd p) { return discrete ? std::log(p) / cl.Ts : p; };
  std::vector<double> mags, extra;
  for (Index k = 0; k < cl.n; ++k) {
    for (const cd p : {cl.closed_poles(k), cl.open_poles(k)}) {
      if (discrete && p == 0.0) continue;
      mags.push_back(std::abs(to_s(p)));
    }
    if (discrete && cl.closed_poles(k) == 0.0) continue;
    const cd s = to_s(cl.closed_poles(k));
    const double wn = std::abs(s), wd = std::abs(s.imag());
    if (wd > 0.0) extra.push_back(wd);
    if (wn > 0.0) {
      const double zeta = -s.real() / wn;
      if (zeta < std::sqrt(0.5)) extra.push_back(wn * std::sqrt(1.0 - 2.0 * zeta * zeta));
    }
  }
  const double big = mags.empty() ? 0.0 : *std::max_element(mags.begin(), mags.end());
  double small = kInf;
  for (double w : mags)
    if (w > 1e-10 * big) small = std::min(small, w);
  double lo = 1e-2, hi = 1e2;
  if (big > 0.0) {
    lo = small / 100.0;
    hi = big * 100.0;
  }
  if (discrete) {
    hi = nyquist;
    lo = std::min(lo, hi * 1e-4);
  }
  const double decades = std::log10(hi / lo);
  const int count = std::max(2, static_cast<int>(std::ceil(40.0 * decades)) + 1);
  std::vector<double> grid;
  grid.reserve(static_cast<std::size_t>(count) + extra.size());
  for (int k = 0; k < count; ++k) grid.push_back(lo * std::pow(10.0, decades * k / (count - 1)));
  if (discrete) grid.back() = nyquist;
  for (double w : extra)
    if (w > 0.0 && w < hi) grid.push_back(w);
  std::sort(grid.begin(), grid.end());
  grid.erase(std::unique(grid.begin(), grid.end(),
                         [](double a, double b) { return b - a <= 1e-12 * b; }),
             grid.end());
  return grid;
}

// sup over the grid (grid[0] = 0), the value v_inf at w = inf (continuous; -inf to ignore) and
// golden-section refinements of local grid peaks within kRefineFraction of the largest. The
// bracket of a peak is its two neighbours, searched in log w, or linearly from w = 0. The
// endpoints are refined one-sided too: w = 0 (and w = pi/Ts when nyquist_end) is a kink of the
// even function mu(w) where a bump can sit between the endpoint and its neighbour.
// value(w) evaluates the quantity at w.
template <class F>
std::pair<double, double> supremum(const std::vector<double>& grid, const std::vector<double>& v, double v_inf,
                                   bool nyquist_end, F&& value) {
  const std::size_t N = v.size();
  double best = v_inf, w_best = kInf;
  double grid_max = 0.0;
  for (std::size_t k = 0; k < N; ++k) {
    grid_max = std::max(grid_max, v[k]);
    if (v[k] >= best) {
      best = v[k];
      w_best = grid[k];
    }
  }
  auto refine = [&](std::size_t lo, std::size_t hi) {
    // tol 1e-9 in log w (relative 1e-9 from w = 0): at a smooth peak the value error is O(tol^2).
    std::pair<double, double> r;
    if (grid[lo] > 0.0) {
      r = golden_max([&](double t) { return value(std::exp(t)); }, std::log(grid[lo]), std::log(grid[hi]), 1e-9);
      r.first = std::exp(r.first);
    } else {
      r = golden_max(value, 0.0, grid[hi], 1e-9 * grid[hi]);
    }
    // Rounding lets a search next to a monotone endpoint beat it by an ulp; only a rise above
    // rounding moves the critical frequency.
    if (r.second > best * (1.0 + 8.0 * std::numeric_limits<double>::epsilon())) {
      best = r.second;
      w_best = r.first;
    }
  };
  const double floor = kRefineFraction * grid_max;
  if (N >= 2 && v[0] >= v[1] && v[0] >= floor) refine(0, 1);
  for (std::size_t k = 1; k + 1 < N; ++k) {
    if (v[k] >= v[k - 1] && v[k] >= v[k + 1] && v[k] >= floor) refine(k - 1, k + 1);
  }
  if (nyquist_end && N >= 2 && v[N - 1] >= v[N - 2] && v[N - 1] >= floor) refine(N - 2, N - 1);
  return {best, w_best};
}

DiskMargin margin_from_sup(double sup_mu, double omega, double sigma) {
  DiskMargin d = disk_from_alpha(sup_mu > 0.0 ? 1.0 / sup_mu : kInf, sigma);
  d.omega = omega;
  return d;
}

}  // namespace

DiskMargin disk_from_alpha(double alpha, double sigma) {
  if (!(alpha >= 0.0)) throw std::invalid_argument(fmt::format("disk_from_alpha: alpha = {} < 0", alpha));
  if (!std::isfinite(sigma)) throw std::invalid_argument(fmt::format("disk_from_alpha: sigma = {} is not finite", sigma));
  double gmin = 0.0, gmax = kInf;  // gmin <= 0 means the disk reaches gain 0 (or beyond)
  double phase = 180.0;
  if (std::isinf(alpha)) {
    // f(+-inf) = (sigma - 1)/(sigma + 1); which side of the pole of f holds f(0) = 1 decides.
    if (sigma < -1.0) gmax = (sigma - 1.0) / (sigma + 1.0);
    if (sigma > 1.0) gmin = (sigma - 1.0) / (sigma + 1.0);
  } else {
    // alpha carries at least a rounding error; within kSnap of the pole of f (or of f = 0)
    // the disk is taken to reach it, so alpha = 2 - 4e-16 reads [0, inf), not +-319 dB.
    const double kSnap = 16.0 * std::numeric_limits<double>::epsilon();
    const double a_plus = alpha * (1.0 + sigma), a_minus = alpha * (1.0 - sigma);
    if (a_plus < 2.0 * (1.0 - kSnap)) gmax = (2.0 + a_minus) / (2.0 - a_plus);
    if (a_plus > -2.0 * (1.0 - kSnap)) gmin = (2.0 - a_minus) / (2.0 + a_plus);
    if (2.0 - a_minus <= 2.0 * kSnap) gmin = 0.0;
    if (alpha * std::abs(sigma) < 2.0) {
      const double a2 = alpha * alpha;
      const double c = (4.0 - a2 * (1.0 + sigma * sigma)) / (4.0 + a2 * (1.0 - sigma * sigma));
      phase = std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / kPi;
    }
  }
  DiskMargin d;
  d.alpha = alpha;
  d.gain_db = std::isinf(gmax) ? kInf : 20.0 * std::log10(gmax);
  d.gain_db_low = gmin > 0.0 ? 20.0 * std::log10(gmin) : -kInf;
  d.phase_deg = phase;
  d.omega = kNaN;
  return d;
}

double mu_diagonal_upper_bound(const MatrixXcd& M, VectorXd* log_d) {
  if (M.rows() != M.cols() || M.rows() == 0) {
    throw std::invalid_argument(fmt::format("mu_diagonal_upper_bound: M is {}x{}, expected square, nonempty",
                                            M.rows(), M.cols()));
  }
  MuSolver solver(M.rows());
  VectorXd x;
  const bool warm = log_d != nullptr && log_d->size() == M.rows() && log_d->allFinite();
  if (warm) x = *log_d;
  const double mu = solver.solve(M, x, warm);
  if (log_d != nullptr) *log_d = x;
  return mu;
}

DiskMarginReport disk_margins(const StateSpace& P, const MatrixXd& K, double sigma) {
  const ClosedLoop cl = make_closed_loop(P, K, sigma, "disk_margins");
  const Index m = cl.m;
  const std::size_t mu = static_cast<std::size_t>(m);
  DiskMarginReport report;
  report.sigma = sigma;
  if (!cl.stable) {
    DiskMargin zero = disk_from_alpha(0.0, sigma);
    report.loop_at_a_time.assign(mu, zero);
    report.multiloop = zero;
    return report;
  }

  ShiftedSensitivity eval(cl, 0.5 * (sigma - 1.0));
  MuSolver solver(m);
  const bool discrete = cl.Ts > 0.0;
  std::vector<double> grid = {0.0};
  if (cl.n > 0) {
    const std::vector<double> g = frequency_grid(cl);
    grid.insert(grid.end(), g.begin(), g.end());
  }
  const std::size_t N = grid.size();

  // Grid pass: every loop's |M_ii| and the multiloop bound from one evaluation of M(jw).
  std::vector<std::vector<double>> loop_v(mu, std::vector<double>(N));
  std::vector<double> multi_v(N);
  VectorXd x;
  bool warm = false;
  double multi_best = 0.0;
  for (std::size_t k = 0; k < N; ++k) {
    const MatrixXcd& M = eval.at(grid[k]);
    for (std::size_t i = 0; i < mu; ++i) loop_v[i][k] = std::abs(M(static_cast<Index>(i), static_cast<Index>(i)));
    // sigma_max under the previous point's scaling bounds the optimum from above; a point whose
    // bound is below kRefineFraction of the best so far can be neither the sup nor a refined
    // peak, nor hide one (its stored value stays below every refinable neighbour), so the
    // optimisation is skipped there.
    if (warm) {
      const double cheap = solver.scaled_norm_at(M, x);
      if (cheap < kRefineFraction * multi_best) {
        multi_v[k] = cheap;
        continue;
      }
    }
    multi_v[k] = solver.solve(M, x, warm);
    multi_best = std::max(multi_best, multi_v[k]);
    warm = true;
  }
  // w = inf (continuous only: S(inf) = E); for discrete time the Nyquist frequency is the
  // last grid point.
  double loop_inf = -kInf, multi_inf = -kInf;
  MatrixXcd Minf;
  if (!discrete) {
    Minf = eval.at(kInf);
    VectorXd x_inf;
    multi_inf = solver.solve(Minf, x_inf, false);
  }
  for (std::size_t i = 0; i < mu; ++i) {
    const Index ii = static_cast<Index>(i);
    if (!discrete) loop_inf = std::abs(Minf(ii, ii));
    const auto [sup, w] = supremum(grid, loop_v[i], loop_inf, discrete,
                                   [&](double omega) { return std::abs(eval.at(omega)(ii, ii)); });
    report.loop_at_a_time.push_back(margin_from_sup(sup, w, sigma));
  }
  // Refinement warm-starts from the last solution: golden-section steps stay close.
  const auto [sup, w] = supremum(grid, multi_v, multi_inf, discrete,
                                 [&](double omega) { return solver.solve(eval.at(omega), x, true); });
  report.multiloop = margin_from_sup(sup, w, sigma);
  return report;
}

DiskMarginCurve disk_margin_curve(const StateSpace& P, const MatrixXd& K, const std::vector<double>& omega,
                                  double sigma) {
  const ClosedLoop cl = make_closed_loop(P, K, sigma, "disk_margin_curve");
  for (double w : omega) {
    if (!(w >= 0.0) || (cl.Ts > 0.0 && std::isinf(w))) {
      throw std::invalid_argument(fmt::format("disk_margin_curve: w = {} (need 0 <= w{})", w,
                                              cl.Ts > 0.0 ? " < inf" : ""));
    }
  }
  const std::size_t mu = static_cast<std::size_t>(cl.m);
  DiskMarginCurve curve;
  curve.omega = omega;
  curve.multiloop_alpha.assign(omega.size(), 0.0);
  curve.loop_alpha.assign(mu, std::vector<double>(omega.size(), 0.0));
  if (!cl.stable) return curve;
  ShiftedSensitivity eval(cl, 0.5 * (sigma - 1.0));
  MuSolver solver(cl.m);
  VectorXd x;
  for (std::size_t k = 0; k < omega.size(); ++k) {
    const MatrixXcd& M = eval.at(omega[k]);
    for (std::size_t i = 0; i < mu; ++i) {
      curve.loop_alpha[i][k] = 1.0 / std::abs(M(static_cast<Index>(i), static_cast<Index>(i)));
    }
    curve.multiloop_alpha[k] = 1.0 / solver.solve(M, x, k > 0);
  }
  return curve;
}

}  // namespace amcgen
