#include "amcgen/numerics/hinf_norm.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using cd = std::complex<double>;


// |re| + |im|: a cheap magnitude for pivot comparisons (within sqrt2 of |z|).
double abs1(cd z) { return std::abs(z.real()) + std::abs(z.imag()); }

// Diagonal similarity x = T x_b with T = diag of powers of two, chosen so that
// row i of [A B] and column i of [A; C] have comparable 1-norms (the
// Parlett-Reinsch / LAPACK xGEBAL iteration applied to the state coordinates
// of [A B; C 0], as in MATLAB's ssbal). Powers of two make the scaling exact, so
// the transfer function is unchanged bit for bit up to the later rounding.
void balance_states(MatrixXd& A, MatrixXd& B, MatrixXd& C) {
  const Index n = A.rows();
  for (int sweep = 0; sweep < 40; ++sweep) {
    bool changed = false;
    for (Index i = 0; i < n; ++i) {
      double c = A.col(i).lpNorm<1>() - std::abs(A(i, i)) + C.col(i).lpNorm<1>();
      double r = A.row(i).lpNorm<1>() - std::abs(A(i, i)) + B.row(i).lpNorm<1>();
      if (c == 0.0 || r == 0.0) continue;
      const double s = c + r;
      double f = 1.0;
      for (int k = 0; k < 60 && c < 0.5 * r; ++k) c *= 2.0, r *= 0.5, f *= 2.0;
      for (int k = 0; k < 60 && c >= 2.0 * r; ++k) c *= 0.5, r *= 2.0, f *= 0.5;
      if (c + r >= 0.95 * s) continue;
      changed = true;
      A.col(i) *= f;
      A.row(i) /= f;
      C.col(i) *= f;
      B.row(i) /= f;
    }
    if (!changed) break;
  }
}

// sigma_max of a small dense matrix; 0 for an empty one.
double largest_singular_value(const Eigen::MatrixXcd& G, Eigen::JacobiSVD<Eigen::MatrixXcd>& svd) {
  if (G.size() == 0) return 0.0;
  svd.compute(G);
  return svd.singularValues()(0);
}

// Eigenvalues of an upper Hessenberg matrix H (overwritten) by the Francis
// implicit double-shift QR iteration, eigenvalues only: each step touches just
// the active unreduced window [l, iu], which takes well under half the work of
// a full real Schur form (Eigen's RealSchur always updates the whole matrix).
// Deflation when |h(k, k-1)| <= eps (|h(k-1, k-1)| + |h(k, k)|); exceptional
// shifts every 10 iterations. Returns false if 30 n sweeps do not converge.
// Reference: Golub and Van Loan, Matrix Computations (4th ed.), Alg. 7.5.1-7.5.2;
// the exceptional shift is that of LAPACK's dlahqr.
bool hessenberg_eigenvalues(MatrixXd& H, Eigen::VectorXcd& ev) {
  const Index n = H.rows();
  ev.resize(n);
  Index iu = n - 1;
  int its = 0;
  long sweeps = 0;
  const long max_sweeps = 30 * std::max<Index>(n, 10);
  const double hnorm = std::max(H.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  // Applies I - tau v v^T (v = [1, v1, v2], or [1, v1] when three == false)
  // to rows k.. of columns [c0, c1] and to columns k.. of rows [r0, r1].
  auto reflect = [&](Index k, bool three, double tau, double v1, double v2, Index c0, Index c1,
                     Index r0, Index r1) {
    for (Index j = c0; j <= c1; ++j) {
      double* h = &H(k, j);
      const double s = tau * (h[0] + v1 * h[1] + (three ? v2 * h[2] : 0.0));
      h[0] -= s;
      h[1] -= s * v1;
      if (three) h[2] -= s * v2;
    }
    double* c0p = &H(0, k);
    double* c1p = &H(0, k + 1);
    double* c2p = three ? &H(0, k + 2) : nullptr;
    for (Index i = r0; i <= r1; ++i) {
      const double s = tau * (c0p[i] + v1 * c1p[i] + (three ? v2 * c2p[i] : 0.0));
      c0p[i] -= s;
      c1p[i] -= s * v1;
      if (three) c2p[i] -= s * v2;
    }
  };
  // Householder (LAPACK dlarfg convention) mapping [x, y, z] to [beta, 0, 0].
  auto house = [](double x, double y, double z, double& tau, double& v1, double& v2) {
    const double tail = std::hypot(y, z);
    if (tail == 0.0) {
      tau = 0.0, v1 = v2 = 0.0;
      return x;
    }
    const double beta = -std::copysign(std::hypot(x, tail), x);
    tau = (beta - x) / beta;
    v1 = y / (x - beta);
    v2 = z / (x - beta);
    return beta;
  };
  while (iu >= 0) {
    Index l = iu;
    for (; l > 0; --l) {
      double s = std::abs(H(l - 1, l - 1)) + std::abs(H(l, l));
      if (s == 0.0) s = hnorm;
      if (std::abs(H(l, l - 1)) <= kEps * s) {
        H(l, l - 1) = 0.0;
        break;
      }
    }
    if (l == iu) {
      ev(iu) = H(iu, iu);
      --iu, its = 0;
      continue;
    }
    if (l == iu - 1) {
      // 2 x 2 block [a b; c d]: eigenvalues d + p +- sqrt(p^2 + bc), p = (a - d)/2,
      // with the larger real root first and the other from the product.
      const double a = H(iu - 1, iu - 1), b = H(iu - 1, iu), c = H(iu, iu - 1), d = H(iu, iu);
      const double p = 0.5 * (a - d), bc = b * c, disc = p * p + bc;
      if (disc >= 0.0) {
        const double zr = p + std::copysign(std::sqrt(disc), p);
        const double l1 = d + zr;
        const double l2 = zr != 0.0 ? d - bc / zr : d;
        ev(iu - 1) = l1, ev(iu) = l2;
      } else {
        const double im = std::sqrt(-disc);
        ev(iu - 1) = cd(d + p, im), ev(iu) = cd(d + p, -im);
      }
      iu -= 2, its = 0;
      continue;
    }
    if (++sweeps > max_sweeps) return false;
    ++its;
    double tr, det;
    if (its % 10 == 0) {
      const double s = std::abs(H(iu, iu - 1)) + std::abs(H(iu - 1, iu - 2));
      const double h11 = 0.75 * s + H(iu, iu);
      tr = 2.0 * h11, det = h11 * h11 + 0.4375 * s * s;
    } else {
      tr = H(iu - 1, iu - 1) + H(iu, iu);
      det = H(iu - 1, iu - 1) * H(iu, iu) - H(iu - 1, iu) * H(iu, iu - 1);
    }
    // First column of (H - s1 I)(H - s2 I) = H^2 - tr H + det I at the window top.
    double x = H(l, l) * H(l, l) + H(l, l + 1) * H(l + 1, l) - tr * H(l, l) + det;
    double y = H(l + 1, l) * (H(l, l) + H(l + 1, l + 1) - tr);
    double z = H(l + 1, l) * H(l + 2, l + 1);
    for (Index k = l; k <= iu - 1; ++k) {
      const bool three = k < iu - 1;
      double tau, v1, v2;
      const double beta = house(x, y, three ? z : 0.0, tau, v1, v2);
      if (tau != 0.0) {
        if (k > l) {
          H(k, k - 1) = beta;
          H(k + 1, k - 1) = 0.0;
          if (three) H(k + 2, k - 1) = 0.0;
        }
        reflect(k, three, tau, v1, v2, k > l ? k : l, iu, l, std::min(k + 3, iu));
      }
      if (k + 1 <= iu - 1) {
        x = H(k + 1, k);
        y = H(k + 2, k);
        if (k + 3 <= iu) z = H(k + 3, k);
      }
    }
  }
  return true;
}

// Eigenvalues of a general square matrix: Hessenberg reduction, then the
// eigenvalue-only QR above (Eigen's EigenSolver as the fallback).
Eigen::VectorXcd eigenvalues_of(const MatrixXd& A, const char* who) {
  Eigen::VectorXcd ev(A.rows());
  if (A.rows() == 0) return ev;
  MatrixXd T = Eigen::HessenbergDecomposition<MatrixXd>(A).matrixH();
  if (hessenberg_eigenvalues(T, ev)) return ev;
  Eigen::EigenSolver<MatrixXd> es(A, false);
  if (es.info() != Eigen::Success)
    throw std::runtime_error(fmt::format("{}: eigenvalues of A did not converge", who));
  return es.eigenvalues();
}

std::string pole_text(cd p) { return fmt::format("{}{:+}j", p.real(), p.imag()); }

// The level-set iteration on a continuous-time system (A, B, C, D) whose poles
// (eigenvalues of A, passed in) are off the imaginary axis.
struct LevelSetResult {
  double lower, omega, upper;
  int iterations;
};

// The lower bound sup_w sigma_max(G(jw)) >= lower, attained at omega_best, raised by evaluating
// G at trial frequencies and by local searches between them.
class LowerBound {
 public:
  // A new frequency replaces the best only if it gains more than the
  // evaluation noise (64 eps: rounding of an O(n) elimination on moderately
  // conditioned systems), so that peaks at DC or infinity are reported there
  // and not at a point found a rounding error above them. Capped at rel_tol/2
  // so that every value above the test level gamma = lower (1 + rel_tol) counts.
  LowerBound(const StateSpace& sys, double rel_tol) : eval_(sys), noise_(std::min(64.0 * kEps, 0.5 * rel_tol)) {}

  double lower = -1.0, omega_best = 0.0;
  // (w, sigma) sorted by w, sigma < 0 for bracket ends not evaluated (Hamiltonian crossings,
  // where sigma = gamma).
  std::vector<std::pair<double, double>> trials;

  double consider(double w) {
    const double s = eval_.sigma_max(w);
    if (s > lower * (1.0 + noise_)) lower = s, omega_best = w;
    return s;
  }

  void trial(double w) { trials.emplace_back(w, consider(w)); }

  // Refines the best trial within its neighbours if it exceeds threshold; returns the best
  // evaluated sigma before refinement.
  double refine_best(double threshold) {
    std::sort(trials.begin(), trials.end());
    std::size_t ib = trials.size();
    for (std::size_t i = 0; i < trials.size(); ++i)
      if (trials[i].second >= 0.0 && (ib == trials.size() || trials[i].second > trials[ib].second))
        ib = i;
    if (ib == trials.size()) return -1.0;
    const double w = trials[ib].first, best = trials[ib].second;
    const bool first = ib == 0, last = ib + 1 == trials.size();
    const double a = first ? w : trials[ib - 1].first;
    const double b = last ? 2.0 * w + 1.0 : trials[ib + 1].first;
    const double fa = first ? best : trials[ib - 1].second;
    const double fb = last ? -1.0 : trials[ib + 1].second;
    if (best > threshold && b > a) golden(a, b, fa, fb);
    return best;
  }

 private:
  // Golden-section search for a local maximum of sigma_max on [a, b], down to
  // 1e-7 of the bracket: near a smooth maximum the lost height is quadratic in
  // the distance, so the bound gained is accurate far below rel_tol. Every
  // evaluation only raises the lower bound; the Hamiltonian test certifies.
  // (Local optimisation between level-set steps: Benner and Mitchell 2018.)
  // fa, fb: sigma at the ends if known (< 0 if not). When the search collapses
  // onto a known end whose value is within the noise of the best found, the
  // maximum is at that end (typically DC), which stays the reported frequency.
  void golden(double a, double b, double fa, double fb) {
    const double a0 = a, b0 = b, g = 0.5 * (std::sqrt(5.0) - 1.0), stop = 1e-7 * (b - a);
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = eval_.sigma_max(c), fd = eval_.sigma_max(d);
    double wg = fc >= fd ? c : d, fg = std::max(fc, fd);
    for (int it = 0; it < 60 && b - a > stop && b - a > 4.0 * kEps * b; ++it) {
      if (fc >= fd) {
        b = d, d = c, fd = fc, c = b - g * (b - a), fc = eval_.sigma_max(c);
        if (fc > fg) fg = fc, wg = c;
      } else {
        a = c, c = d, fc = fd, d = a + g * (b - a), fd = eval_.sigma_max(d);
        if (fd > fg) fg = fd, wg = d;
      }
    }
    const double slack = noise_ * fg;
    if ((a == a0 && fa >= fg - slack) || (b == b0 && fb >= fg - slack)) return;
    if (fg > lower * (1.0 + noise_)) lower = fg, omega_best = wg;
  }

  FrequencyEvaluator eval_;
  const double noise_;
};

// Initial lower bound: DC, infinity, the least damped poles (Bruinsma-
// Steinbuch section 3: resonance peaks sit near them) and a coarse log grid
// spanning the pole magnitudes, then a local refinement of the best. All of
// this costs O(n^2) per point, against O(n^3) per Hamiltonian test, and a
// lower bound near the norm usually leaves a single certifying test.
void initial_lower_bound(LowerBound& lb, const Eigen::VectorXcd& pole, double sigma_D) {
  const Index n = pole.size();
  lb.trial(0.0);
  if (sigma_D > lb.lower) lb.lower = sigma_D, lb.omega_best = kInf;  // ties go to DC
  if (n == 0) return;
  std::vector<std::pair<double, Index>> damping;  // (|Re| / |lambda|, index)
  double max_abs = 0.0, min_abs = kInf;
  for (Index i = 0; i < n; ++i) {
    max_abs = std::max(max_abs, std::abs(pole(i)));
    min_abs = std::min(min_abs, std::abs(pole(i)));
    if (pole(i).imag() != 0.0) damping.emplace_back(std::abs(pole(i).real()) / std::abs(pole(i)), i);
  }
  std::sort(damping.begin(), damping.end());
  if (damping.empty()) lb.trial(max_abs);  // only real poles: w_p = max |lambda|
  for (std::size_t k = 0; k < damping.size() && k < 16; ++k) {
    const cd lam = pole(damping[k].second);
    lb.trial(std::abs(lam.imag()));
    if (k == 0) lb.trial(std::abs(lam));
  }
  const int grid = 24;
  const double lo = 0.1 * min_abs, ratio = std::pow(100.0 * max_abs / min_abs, 1.0 / (grid - 1));
  for (int i = 0; i < grid; ++i) lb.trial(lo * std::pow(ratio, i));
  lb.refine_best(-1.0);
}

// The Hamiltonian matrix H(gamma) of the header and the frequencies where it has (nearly)
// imaginary eigenvalues: sigma_max(G(jw)) = gamma exactly at the imaginary ones.
class Hamiltonian {
 public:
  // R^-1 and S^-1 through the SVD D = U Sigma V^T so that gamma^2 - sigma_i^2 is
  // formed as (gamma - sigma_i)(gamma + sigma_i), accurate even when gamma is
  // within a few ulps of sigma_max(D) (the sup-at-infinity case).
  explicit Hamiltonian(const StateSpace& sys)
      : sys_(sys), n_(sys.states()), m_(sys.inputs()), p_(sys.outputs()),
        dsvd_(sys.D, Eigen::ComputeFullU | Eigen::ComputeFullV), k_(std::min(p_, m_)),
        sig_(k_ > 0 ? VectorXd(dsvd_.singularValues()) : VectorXd(0)),
        Bv_(m_ > 0 ? MatrixXd(sys.B * dsvd_.matrixV()) : MatrixXd(n_, 0)),
        Cu_(p_ > 0 ? MatrixXd(dsvd_.matrixU().transpose() * sys.C) : MatrixXd(0, n_)), Hm_(2 * n_, 2 * n_),
        rinv_(m_), sinv_(p_), hess_(2 * n_), lambda_(2 * n_) {}

  // cross: |Im lambda| of the eigenvalues of H(gamma) on the imaginary axis (within round-off),
  // probe: those near it relative to their size; both sorted, without duplicates.
  void crossings(double gamma, std::vector<double>& cross, std::vector<double>& probe) {
    const double normH = build(gamma);
    eigenvalues(gamma);
    // Crossings: |Re lambda| <= 1e-8 ||H||_1. QR puts a simple imaginary
    // eigenvalue within about kappa * eps ||H|| of the axis; the bound is wide
    // (an extra point only subdivides an interval), because a missed crossing
    // could merge an interval where sigma_max > gamma with one where it is not.
    // Probes: Im lambda of eigenvalues near the axis relative to their size,
    // which catches a crossing pair pushed off the axis by rounding (the pair
    // straddles a peak, so sigma_max at Im lambda exceeds gamma).
    cross.clear();
    probe.clear();
    const double tau = 1e-8 * normH;
    for (Index i = 0; i < 2 * n_; ++i) {
      const cd lam = lambda_(i);
      if (std::abs(lam.real()) <= tau)
        cross.push_back(std::abs(lam.imag()));
      else if (std::abs(lam.real()) <= 1e-3 * std::abs(lam))
        probe.push_back(std::abs(lam.imag()));
    }
    std::sort(cross.begin(), cross.end());
    cross.erase(std::unique(cross.begin(), cross.end()), cross.end());
    std::sort(probe.begin(), probe.end());
    probe.erase(std::unique(probe.begin(), probe.end()), probe.end());
  }

 private:
  // Fills Hm_ with H(gamma), balanced; returns its 1-norm.
  double build(double gamma) {
    const Index n = n_, k = k_;
    for (Index i = 0; i < m_; ++i) {
      const double si = i < k ? sig_(i) : 0.0;
      rinv_(i) = 1.0 / ((gamma - si) * (gamma + si));
    }
    for (Index i = 0; i < p_; ++i) {
      const double si = i < k ? sig_(i) : 0.0;
      sinv_(i) = 1.0 / ((gamma - si) * (gamma + si));
    }
    // H(gamma) (header) with the symmetric blocks written as
    //   gamma B R^-1 B^T = gamma Bv diag(rinv) Bv^T,  gamma C^T S^-1 C = gamma Cu^T diag(sinv) Cu,
    //   B R^-1 D^T C = Bv diag(rinv sigma) Cu   (first k columns / rows).
    auto F = Hm_.topLeftCorner(n, n);
    F = sys_.A;
    if (k > 0)
      F.noalias() += Bv_.leftCols(k) * (rinv_.head(k).cwiseProduct(sig_).asDiagonal() * Cu_.topRows(k));
    MatrixXd G12 = gamma * Bv_ * rinv_.asDiagonal() * Bv_.transpose();
    MatrixXd G21 = -gamma * Cu_.transpose() * sinv_.asDiagonal() * Cu_;
    // The similarity diag(I, alpha I) (alpha = sqrt(||G12|| / ||G21||)) keeps the
    // eigenvalues and balances the off-diagonal blocks, which can differ by
    // orders of magnitude when gamma is close to sigma_max(D).
    const double n12 = G12.lpNorm<1>(), n21 = G21.lpNorm<1>();
    const double alpha = (n12 > 0.0 && n21 > 0.0) ? std::sqrt(n12 / n21) : 1.0;
    Hm_.topRightCorner(n, n) = G12 / alpha;
    Hm_.bottomLeftCorner(n, n) = alpha * G21;
    Hm_.bottomRightCorner(n, n) = -F.transpose();
    double normH = 0.0;
    for (Index j = 0; j < 2 * n; ++j) normH = std::max(normH, Hm_.col(j).lpNorm<1>());
    return normH;
  }

  // lambda_ = eig(Hm_): Hessenberg reduction, then the eigenvalue-only QR (Eigen's full real
  // Schur form as the fallback). Overwrites Hm_.
  void eigenvalues(double gamma) {
    hess_.compute(Hm_);
    Hm_ = hess_.matrixH();
    if (hessenberg_eigenvalues(Hm_, lambda_)) return;
    // Not seen in practice; Eigen's full real Schur form is the fallback.
    es_.compute(hess_.matrixH(), false);
    if (es_.info() != Eigen::Success)
      throw std::runtime_error(fmt::format(
          "linf_norm: Hamiltonian eigenvalues did not converge (n = {}, gamma = {})", n_, gamma));
    lambda_ = es_.eigenvalues();
  }

  const StateSpace& sys_;
  const Index n_, m_, p_;
  const Eigen::JacobiSVD<MatrixXd> dsvd_;
  const Index k_;
  const VectorXd sig_;
  const MatrixXd Bv_, Cu_;
  MatrixXd Hm_;
  VectorXd rinv_, sinv_;
  Eigen::HessenbergDecomposition<MatrixXd> hess_;
  Eigen::EigenSolver<MatrixXd> es_;
  Eigen::VectorXcd lambda_;
};

LevelSetResult level_set_iteration(const StateSpace& sys, const Eigen::VectorXcd& pole, double rel_tol) {
  const Index n = sys.states(), m = sys.inputs(), p = sys.outputs();
  LowerBound lb(sys, rel_tol);
  Eigen::JacobiSVD<Eigen::MatrixXcd> dsvd_c(p, m);
  const double sigma_D = largest_singular_value(sys.D.cast<cd>(), dsvd_c);
  initial_lower_bound(lb, pole, sigma_D);
  if (n == 0) return {lb.lower, lb.omega_best, lb.lower, 0};

  Hamiltonian ham(sys);
  std::vector<double> cross, probe;
  int iterations = 0;
  const double scale0 = std::max({sys.A.lpNorm<Eigen::Infinity>(), sys.B.lpNorm<Eigen::Infinity>(),
                                  sys.C.lpNorm<Eigen::Infinity>(), sigma_D});
  while (true) {
    // Level strictly above the lower bound: progress of at least rel_tol per
    // step, and a certificate ||G|| <= gamma when H(gamma) has no crossings.
    double gamma = lb.lower * (1.0 + rel_tol);
    if (lb.lower == 0.0) {
      // G vanished at every trial frequency; test a level far below any
      // meaningful gain (G = 0 exactly when B or C is zero).
      if (sys.B.isZero(0.0) || sys.C.isZero(0.0)) return {0.0, 0.0, 0.0, iterations};
      gamma = kEps * std::max(scale0, std::numeric_limits<double>::min());
    }
    if (iterations >= 60) return {lb.lower, lb.omega_best, kInf, iterations};
    ++iterations;
    ham.crossings(gamma, cross, probe);
    // Trials between the crossings and at the probes; the best refined.
    lb.trials.clear();
    for (std::size_t i = 0; i < cross.size(); ++i) {
      lb.trials.emplace_back(cross[i], -1.0);
      if (i + 1 < cross.size()) lb.trial(0.5 * (cross[i] + cross[i + 1]));
    }
    for (double w : probe) lb.trial(w);
    const double best = lb.refine_best(gamma);
    if (!(best > gamma)) return {lb.lower, lb.omega_best, std::max(gamma, lb.lower), iterations};
  }
}

// Cayley transform z = (1 + s) / (1 - s) of a discrete system (derivation in the
// header), given the pole check guaranteeing that I + A is invertible.
StateSpace cayley_to_continuous(const StateSpace& d) {
  const Index n = d.states();
  const MatrixXd W = (MatrixXd::Identity(n, n) + d.A).partialPivLu().inverse();  // (I + A)^-1
  StateSpace c;
  c.A = MatrixXd::Identity(n, n) - 2.0 * W;  // (I + A)^-1 (A - I)
  c.B = std::sqrt(2.0) * (W * d.B);
  c.C = std::sqrt(2.0) * (d.C * W);
  c.D = d.D - d.C * (W * d.B);
  c.Ts = 0.0;
  return c;
}

HinfNorm norm_impl(const StateSpace& G, double rel_tol, bool require_stable, const char* who) {
  check_state_space(G, who);
  if (!(rel_tol >= 1e-14 && rel_tol < 1.0))
    throw std::invalid_argument(fmt::format("{}: rel_tol = {} is not in [1e-14, 1)", who, rel_tol));
  StateSpace sys = G;
  const Index n = sys.states();
  balance_states(sys.A, sys.B, sys.C);

  const Eigen::VectorXcd pole = eigenvalues_of(sys.A, who);
  // Poles within 100 eps ||A||_1 of the axis (circle) cannot be told apart from
  // ones on it: that is the backward error of the computed eigenvalues.
  const double normA = n > 0 ? sys.A.cwiseAbs().colwise().sum().maxCoeff() : 0.0;
  const double axis_tol = 100.0 * kEps * std::max(1.0, normA);
  for (Index i = 0; i < n; ++i) {
    const cd lam = pole(i);
    const double margin = G.discrete() ? 1.0 - std::abs(lam) : -lam.real();
    if (require_stable && margin <= 0.0)
      throw std::domain_error(fmt::format("{}: G is unstable: pole {} has {} = {}", who,
                                          pole_text(lam), G.discrete() ? "|lambda|" : "Re",
                                          G.discrete() ? std::abs(lam) : lam.real()));
    if (std::abs(margin) <= axis_tol)
      throw std::domain_error(fmt::format("{}: pole {} lies on the {} (within {})", who,
                                          pole_text(lam),
                                          G.discrete() ? "unit circle" : "imaginary axis", axis_tol));
  }

  LevelSetResult r;
  if (G.discrete()) {
    StateSpace c = cayley_to_continuous(sys);
    Eigen::VectorXcd pc(n);
    for (Index i = 0; i < n; ++i) pc(i) = (pole(i) - 1.0) / (pole(i) + 1.0);
    r = level_set_iteration(c, pc, rel_tol);
    // theta = 2 atan(w_c) maps [0, inf] onto [0, pi].
    r.omega = 2.0 * std::atan(r.omega) / G.Ts;
  } else {
    r = level_set_iteration(sys, pole, rel_tol);
  }
  return {r.lower, r.omega, r.lower, r.upper, r.iterations};
}

}  // namespace

FrequencyEvaluator::FrequencyEvaluator(const StateSpace& G) {
  check_state_space(G, "FrequencyEvaluator");
  const Index n = G.states(), m = G.inputs(), p = G.outputs();
  Ts_ = G.Ts;
  D_ = G.D;
  if (n > 0) {
    Eigen::HessenbergDecomposition<MatrixXd> hd(G.A);
    T_ = hd.matrixH();
    const MatrixXd Q = hd.matrixQ();
    Bq_ = Q.transpose() * G.B;
    Cq_ = G.C * Q;
  } else {
    T_.resize(0, 0);
    Bq_.resize(0, m);
    Cq_.resize(p, 0);
  }
  M_.resize(n, n);
  X_.resize(n, m);
  G_.resize(p, m);
  const Index k = std::min(p, m);
  gram_.resize(k, k);
  gram_eig_ = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>(k);
}

const Eigen::MatrixXcd& FrequencyEvaluator::evaluate(cd s) {
  const Index n = T_.rows();
  G_ = D_.cast<cd>();
  if (n == 0) return G_;
  // M = s I - T keeps the Hessenberg shape; only entries j >= i - 1 are read.
  for (Index i = 0; i < n; ++i) {
    const Index j0 = i > 0 ? i - 1 : 0;
    M_.row(i).segment(j0, n - j0) = -T_.row(i).segment(j0, n - j0).cast<cd>();
    M_(i, i) += s;
  }
  X_ = Bq_.cast<cd>();
  // Gaussian elimination with partial pivoting between rows k and k + 1 (the
  // only nonzero candidates in column k): backward stable like full pivoting
  // on general matrices, at O(n^2) cost.
  for (Index k = 0; k + 1 < n; ++k) {
    const Index len = n - k;
    if (abs1(M_(k + 1, k)) > abs1(M_(k, k))) {
      M_.row(k).segment(k, len).swap(M_.row(k + 1).segment(k, len));
      X_.row(k).swap(X_.row(k + 1));
    }
    const cd sub = M_(k + 1, k);
    if (sub == cd(0.0)) continue;
    const cd l = sub / M_(k, k);
    M_.row(k + 1).segment(k + 1, len - 1) -= l * M_.row(k).segment(k + 1, len - 1);
    X_.row(k + 1) -= l * X_.row(k);
  }
  for (Index i = n - 1; i >= 0; --i) {
    const cd piv = M_(i, i);
    if (piv == cd(0.0))
      throw std::domain_error(fmt::format("FrequencyEvaluator: s = {} is a pole", pole_text(s)));
    if (i + 1 < n)
      X_.row(i).noalias() -= M_.row(i).segment(i + 1, n - i - 1) * X_.bottomRows(n - i - 1);
    X_.row(i) /= piv;
  }
  if (!X_.allFinite())
    throw std::domain_error(fmt::format("FrequencyEvaluator: s = {} is a pole", pole_text(s)));
  G_.noalias() += Cq_ * X_;
  return G_;
}

const Eigen::MatrixXcd& FrequencyEvaluator::response(double omega) {
  if (std::isnan(omega))
    throw std::invalid_argument("FrequencyEvaluator: frequency is NaN");
  if (Ts_ > 0.0) {
    if (!std::isfinite(omega))
      throw std::invalid_argument(
          fmt::format("FrequencyEvaluator: frequency {} is not finite (discrete system)", omega));
    return evaluate(std::exp(cd(0.0, omega * Ts_)));
  }
  if (std::isinf(omega)) {
    G_ = D_.cast<cd>();
    return G_;
  }
  return evaluate(cd(0.0, omega));
}

double FrequencyEvaluator::sigma_max(double omega) {
  const Eigen::MatrixXcd& G = response(omega);
  if (G.size() == 0) return 0.0;
  if (G.rows() == 1 || G.cols() == 1) return G.norm();
  if (G.cols() <= G.rows())
    gram_.noalias() = G.adjoint() * G;
  else
    gram_.noalias() = G * G.adjoint();
  gram_eig_.compute(gram_, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(gram_eig_.eigenvalues()(gram_.rows() - 1), 0.0));
}

double sigma_max_at(const StateSpace& G, double omega) {
  return FrequencyEvaluator(G).sigma_max(omega);
}

HinfNorm linf_norm(const StateSpace& G, double rel_tol) {
  return norm_impl(G, rel_tol, false, "linf_norm");
}

HinfNorm hinf_norm(const StateSpace& G, double rel_tol) {
  return norm_impl(G, rel_tol, true, "hinf_norm");
}

}  // namespace amcgen
