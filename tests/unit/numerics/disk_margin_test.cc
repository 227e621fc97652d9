#include "amcgen/numerics/disk_margin.h"

#include <gtest/gtest.h>
#include <nlopt.hpp>

#include <chrono>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "amcgen/numerics/state_space.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using cd = std::complex<double>;


MatrixXd scalar(double k) { return MatrixXd::Constant(1, 1, k); }

// Maximum of a unimodal f on [a, b] by golden section (test-side, independent of the unit).
double golden_argmax(const std::function<double(double)>& f, double a, double b, double tol) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - r * (b - a), x2 = a + r * (b - a), f1 = f(x1), f2 = f(x2);
  while (b - a > tol) {
    if (f1 >= f2) {
      b = x2, x2 = x1, f2 = f1, x1 = b - r * (b - a), f1 = f(x1);
    } else {
      a = x1, x1 = x2, f1 = f2, x2 = a + r * (b - a), f2 = f(x2);
    }
  }
  return f1 >= f2 ? x1 : x2;
}

// sup_w f(w) over [lo, hi] by a dense log scan (points per decade) and golden refinement of
// the best sample; returns {w*, f(w*)}.
std::pair<double, double> dense_sup(const std::function<double(double)>& f, double lo, double hi,
                                    int per_decade = 4000) {
  const double decades = std::log10(hi / lo);
  const int count = static_cast<int>(per_decade * decades);
  int best = 0;
  double fbest = -kInf;
  std::vector<double> u(static_cast<std::size_t>(count) + 1);
  for (int k = 0; k <= count; ++k) {
    u[static_cast<std::size_t>(k)] = std::log(lo) + std::log(hi / lo) * k / count;
    const double v = f(std::exp(u[static_cast<std::size_t>(k)]));
    if (v > fbest) fbest = v, best = k;
  }
  const int k0 = std::max(best - 1, 0), k1 = std::min(best + 1, count);
  const double ustar = golden_argmax([&](double t) { return f(std::exp(t)); }, u[static_cast<std::size_t>(k0)],
                                     u[static_cast<std::size_t>(k1)], 1e-11);
  return {std::exp(ustar), f(std::exp(ustar))};
}

// f_sigma^-1(z): the delta with f(delta) = z, f(delta) = (2 + (1-s) delta)/(2 - (1+s) delta).
cd disk_preimage(cd z, double sigma) { return 2.0 * (z - 1.0) / ((1.0 - sigma) + (1.0 + sigma) * z); }

double sigma_max(const MatrixXcd& M) { return Eigen::JacobiSVD<MatrixXcd>(M).singularValues()(0); }
double rho(const MatrixXcd& M) { return Eigen::ComplexEigenSolver<MatrixXcd>(M, false).eigenvalues().cwiseAbs().maxCoeff(); }

// max over unitary diagonal Q of rho(Q M): equals mu for complex diagonal Delta (Doyle 1982).
// Dense scan of the phases, then local refinement; a lower bound on mu whatever it finds.
double mu_lower_bound(const MatrixXcd& M) {
  const Eigen::Index m = M.rows();
  auto value = [&](const double* th) {
    MatrixXcd QM = M;
    for (Eigen::Index i = 1; i < m; ++i) QM.row(i) *= std::polar(1.0, th[i - 1]);
    return rho(QM);
  };
  if (m == 1) return std::abs(M(0, 0));
  if (m == 2) {
    double best_t = 0.0, best = -1.0;
    for (int k = 0; k < 720; ++k) {
      const double t = 2 * kPi * k / 720;
      const double v = value(&t);
      if (v > best) best = v, best_t = t;
    }
    const double t = golden_argmax([&](double th) { return value(&th); }, best_t - 2 * kPi / 720,
                                   best_t + 2 * kPi / 720, 1e-12);
    return std::max(best, value(&t));
  }
  const int grid = 48;
  std::vector<double> th(static_cast<std::size_t>(m - 1), 0.0), best_th = th;
  double best = -1.0;
  std::function<void(Eigen::Index)> scan = [&](Eigen::Index level) {
    if (level == m - 1) {
      const double v = value(th.data());
      if (v > best) best = v, best_th = th;
      return;
    }
    for (int k = 0; k < grid; ++k) {
      th[static_cast<std::size_t>(level)] = 2 * kPi * k / grid;
      scan(level + 1);
    }
  };
  scan(0);
  nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(m - 1));
  opt.set_max_objective(
      [](unsigned, const double* x, double*, void* data) {
        return (*static_cast<decltype(value)*>(data))(x);
      },
      &value);
  opt.set_xtol_abs(1e-12);
  opt.set_initial_step(2 * kPi / grid / 2);
  double f = best;
  std::vector<double> x = best_th;
  try {
    opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
  }
  return std::max(best, f);
}

// min over log d (d_1 = 1) of sigma_max(D M D^-1) by Shor's ellipsoid method from a wide ball
// (radius 20 around D = I): a test-side oracle for the convex, nonsmooth scaling problem.
// f(c) - f* <= sqrt(g^T E g) while the minimiser is inside, so it stops at 1e-13 f.
double ellipsoid_min_scaling(const MatrixXcd& M) {
  const Eigen::Index m = M.rows(), n = m - 1;
  VectorXd c = VectorXd::Zero(n);
  MatrixXd E = 400.0 * MatrixXd::Identity(n, n);
  double best = kInf;
  for (int it = 0; it < 20000; ++it) {
    VectorXd d(m);
    d(0) = 1.0;
    d.tail(n) = c.array().exp();
    const MatrixXcd N = d.asDiagonal() * M * d.cwiseInverse().asDiagonal();
    Eigen::JacobiSVD<MatrixXcd> svd(N, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const double f = svd.singularValues()(0);
    best = std::min(best, f);
    VectorXd g(n);
    for (Eigen::Index i = 1; i < m; ++i) g(i - 1) = f * (std::norm(svd.matrixU()(i, 0)) - std::norm(svd.matrixV()(i, 0)));
    const VectorXd Eg = E * g;
    const double gEg = g.dot(Eg);
    if (!(std::sqrt(gEg) > 1e-13 * f)) break;
    const VectorXd e = Eg / std::sqrt(gEg);
    const double dn = static_cast<double>(n);
    c -= e / (dn + 1);
    E = dn * dn / (dn * dn - 1) * (E - 2 / (dn + 1) * e * e.transpose());
  }
  return best;
}

// ---------------------------------------------------------------------------------------
// Disk conversions.

TEST(DiskFromAlpha, BalancedAndSkewedClosedForms) {
  for (double a : {0.0, 0.1, 0.46, 1.0, 1.7}) {
    // sigma = 0: g in [(2-a)/(2+a), (2+a)/(2-a)], phase 2 atan(a/2). Rounding: a few eps.
    const DiskMargin b = disk_from_alpha(a, 0.0);
    EXPECT_NEAR(b.gain_db, 20 * std::log10((2 + a) / (2 - a)), 1e-13);
    EXPECT_NEAR(b.gain_db_low, 20 * std::log10((2 - a) / (2 + a)), 1e-13);
    EXPECT_NEAR(b.phase_deg, 2 * std::atan(a / 2) * 180 / kPi, 1e-11);
    EXPECT_TRUE(std::isnan(b.omega));
    // sigma = 1 (|S| disk): [1/(1+a), 1/(1-a)] and the lower-bound classic of 1/(1+a).
    const DiskMargin s = disk_from_alpha(a, 1.0);
    EXPECT_NEAR(s.gain_db_low, -20 * std::log10(1 + a), 1e-13);
    if (a < 1.0) EXPECT_NEAR(s.gain_db, -20 * std::log10(1 - a), 1e-12);
    else EXPECT_EQ(s.gain_db, kInf);
    // sigma = -1 (|T| disk): [1 - a, 1 + a].
    const DiskMargin t = disk_from_alpha(a, -1.0);
    EXPECT_NEAR(t.gain_db, 20 * std::log10(1 + a), 1e-13);
    if (a < 1.0) EXPECT_NEAR(t.gain_db_low, 20 * std::log10(1 - a), 1e-12);
    else EXPECT_EQ(t.gain_db_low, -kInf);
  }
  // sigma = 1, alpha = 1 is the LQR guarantee: [1/2, inf), 60 degrees.
  const DiskMargin lqr = disk_from_alpha(1.0, 1.0);
  EXPECT_NEAR(lqr.gain_db_low, -20 * std::log10(2.0), 1e-13);
  EXPECT_NEAR(lqr.phase_deg, 60.0, 1e-12);
  // alpha = 0: no margin at all.
  const DiskMargin z = disk_from_alpha(0.0, 0.3);
  EXPECT_EQ(z.gain_db, 0.0);
  EXPECT_EQ(z.gain_db_low, 0.0);
  EXPECT_EQ(z.phase_deg, 0.0);
  // Seiler et al. (2020): cos(phase) = (1 + g_min g_max)/(g_min + g_max) for a bounded disk.
  for (double sigma : {-0.7, -0.2, 0.0, 0.4, 1.3}) {
    for (double a : {0.05, 0.3, 0.8}) {
      const DiskMargin d = disk_from_alpha(a, sigma);
      ASSERT_TRUE(std::isfinite(d.gain_db) && std::isfinite(d.gain_db_low));
      const double gmax = std::pow(10.0, d.gain_db / 20), gmin = std::pow(10.0, d.gain_db_low / 20);
      EXPECT_NEAR(std::cos(d.phase_deg * kPi / 180), (1 + gmin * gmax) / (gmin + gmax), 1e-12)
          << "sigma " << sigma << " alpha " << a;
    }
  }
}

// The formulas against a direct search: bisection on membership |f^-1(z)| < alpha along the
// real axis from 1 and along the unit circle from 1 (both paths leave the disk only once).
TEST(DiskFromAlpha, MatchesDirectSearchOfTheDisk) {
  auto inside = [](cd z, double a, double sigma) { return std::abs(disk_preimage(z, sigma)) < a; };
  auto bisect = [](const std::function<bool(double)>& in, double lo, double hi) {
    // in(lo) holds, in(hi) does not; 200 halvings reach the limit of double precision.
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      (in(mid) ? lo : hi) = mid;
    }
    return lo;
  };
  for (double sigma : {-3.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 4.0}) {
    for (double a : {0.01, 0.2, 0.6, 1.0, 1.5, 3.0}) {
      const DiskMargin d = disk_from_alpha(a, sigma);
      // The real gains in the disk can be two rays (when the pole of f lies inside the disk);
      // the margin is the connected piece around g = 1, so step out from ln g = 0 in 0.01
      // until the first g outside, then bisect. Beyond 1e12 we call the margin unbounded.
      auto exit_point = [&](double dir) {
        double lg = 0.0;
        while (std::abs(lg) < std::log(1e12) && inside(std::exp(lg + 0.01 * dir), a, sigma)) lg += 0.01 * dir;
        if (std::abs(lg) >= std::log(1e12)) return dir * kInf;
        return bisect([&](double t) { return inside(std::exp(t), a, sigma); }, lg, lg + 0.01 * dir);
      };
      // dB = 20/ln(10) ln g; bisection resolves ln g to ~1e-15, but the membership test
      // |f^-1(g)| < alpha is itself conditioned like 1/|f'|, hence 1e-9 dB.
      const double up = exit_point(1.0), down = exit_point(-1.0);
      if (std::isinf(up)) EXPECT_EQ(d.gain_db, kInf) << "sigma " << sigma << " alpha " << a;
      else EXPECT_NEAR(d.gain_db, 20 / std::log(10.0) * up, 1e-9) << "sigma " << sigma << " alpha " << a;
      if (std::isinf(down)) EXPECT_EQ(d.gain_db_low, -kInf) << "sigma " << sigma << " alpha " << a;
      else EXPECT_NEAR(d.gain_db_low, 20 / std::log(10.0) * down, 1e-9) << "sigma " << sigma << " alpha " << a;
      auto in_phase = [&](double phi) { return inside(std::polar(1.0, phi), a, sigma); };
      if (in_phase(kPi)) {
        EXPECT_EQ(d.phase_deg, 180.0);
      } else {
        // |f^-1(e^{j phi})|^2 - alpha^2 can be quadratic in phi (at phi = 0, or at pi when
        // alpha |sigma| = 2 exactly), so the membership test fixes phi only to ~sqrt(64 eps)
        // = 1.2e-7 rad = 7e-6 deg.
        EXPECT_NEAR(d.phase_deg, bisect(in_phase, 0.0, kPi) * 180 / kPi, 1e-5)
            << "sigma " << sigma << " alpha " << a;
      }
    }
  }
}

TEST(DiskFromAlpha, RejectsBadArguments) {
  EXPECT_THROW(disk_from_alpha(-0.1, 0.0), std::invalid_argument);
  EXPECT_THROW(disk_from_alpha(std::nan(""), 0.0), std::invalid_argument);
  EXPECT_THROW(disk_from_alpha(0.5, kInf), std::invalid_argument);
  // Rounding-level distance from the pole of f reads as reaching it; a real distance does not.
  EXPECT_EQ(disk_from_alpha(2.0 * (1 - 4 * kEps), 0.0).gain_db, kInf);
  EXPECT_EQ(disk_from_alpha(2.0 * (1 - 4 * kEps), 0.0).gain_db_low, -kInf);
  EXPECT_NEAR(disk_from_alpha(2.0 * (1 - 1e-9), 0.0).gain_db, 20 * std::log10(4.0 / (2e-9)), 1e-5);
  const DiskMargin d = disk_from_alpha(kInf, 0.0);
  EXPECT_EQ(d.gain_db, kInf);
  EXPECT_EQ(d.gain_db_low, -kInf);
  EXPECT_EQ(d.phase_deg, 180.0);
}

// ---------------------------------------------------------------------------------------
// SISO loops.

// MATLAB diskmargin documentation ("Disk Margins Based on Sensitivity and Complementary
// Sensitivity"): L = 25/(s^3 + 10 s^2 + 10 s + 10) has balanced GainMargin [0.6273 1.5942] and,
// with sigma = -1, GainMargin [0.5136 1.4864]; the phase margin is ~25.8 deg.
cd matlab_loop(double w) {
  const cd s(0.0, w);
  return 25.0 / (((s + 10.0) * s + 10.0) * s + 10.0);
}

TEST(DiskMargins, MatlabDocumentationExample) {
  const StateSpace P = transfer_function({25.0}, {1.0, 10.0, 10.0, 10.0});
  const DiskMarginReport r = disk_margins(P, scalar(1.0));
  ASSERT_EQ(r.loop_at_a_time.size(), 1u);
  // Oracle: the polynomial form |S - 1/2| = |1 - L| / (2 |1 + L|), densely scanned.
  const auto [w_star, peak] =
      dense_sup([](double w) { return std::abs((1.0 - matlab_loop(w)) / (1.0 + matlab_loop(w))) / 2.0; }, 1e-3, 1e3);
  const double alpha = 1.0 / peak;
  const DiskMargin& d = r.loop_at_a_time[0];
  // Both maximise a smooth peak whose value is known to relative O(eps) once the argument is
  // within sqrt(eps); 1e-10 leaves room for the curvature times the golden tolerances.
  EXPECT_NEAR(d.alpha, alpha, 1e-10 * alpha);
  // The argmax of a smooth peak is determined only to ~sqrt(eps) relative.
  EXPECT_NEAR(d.omega, w_star, 1e-6 * w_star);
  // The documentation's 4 significant digits (half a unit in the last place).
  EXPECT_NEAR(std::pow(10.0, d.gain_db_low / 20), 0.6273, 5e-5);
  EXPECT_NEAR(std::pow(10.0, d.gain_db / 20), 1.5942, 5e-5);
  EXPECT_NEAR(d.phase_deg, 25.8, 0.05);
  const DiskMargin t = disk_margins(P, scalar(1.0), -1.0).loop_at_a_time[0];
  EXPECT_NEAR(std::pow(10.0, t.gain_db_low / 20), 0.5136, 5e-5);
  EXPECT_NEAR(std::pow(10.0, t.gain_db / 20), 1.4864, 5e-5);
  // SISO: the multiloop margin is the loop margin.
  EXPECT_NEAR(r.multiloop.alpha, d.alpha, 1e-12 * d.alpha);
  EXPECT_EQ(r.sigma, 0.0);
}

// L = k/(s + a): |S + (sigma-1)/2|^2 = ((sigma+1)^2 w^2 + c^2) / (4 (w^2 + (a+k)^2)),
// c = (sigma+1) a + (sigma-1) k, is monotone in w^2, so the sup sits at w = 0 or w = inf:
// alpha = 2 / max(|sigma + 1|, |c| / (a + k)).
TEST(DiskMargins, FirstOrderLoopClosedForm) {
  struct Case { double k, a; };
  for (const Case c : {Case{3.0, 2.0}, Case{-1.0, 3.0}, Case{10.0, 0.5}}) {
    const StateSpace P = transfer_function({c.k}, {1.0, c.a});
    for (double sigma : {-1.0, -0.5, 0.0, 1.0, 2.0}) {
      const double at_inf = std::abs(sigma + 1.0) / 2.0;
      const double at_zero = std::abs((sigma + 1.0) * c.a + (sigma - 1.0) * c.k) / (2.0 * (c.a + c.k));
      const double alpha = 1.0 / std::max(at_inf, at_zero);
      const DiskMarginReport r = disk_margins(P, scalar(1.0), sigma);
      // The sup is evaluated exactly at an endpoint: only rounding in S(0) (condition ~1).
      EXPECT_NEAR(r.loop_at_a_time[0].alpha, alpha, 16 * kEps * alpha) << "k " << c.k << " sigma " << sigma;
      EXPECT_EQ(r.loop_at_a_time[0].omega, at_zero >= at_inf ? 0.0 : kInf) << "k " << c.k << " sigma " << sigma;
      EXPECT_EQ(r.sigma, sigma);
    }
  }
  // Balanced, k = 3, a = 2: alpha = 2 at w = inf: gain [0, inf), 90 degrees.
  const DiskMargin d = disk_margins(transfer_function({3.0}, {1.0, 2.0}), scalar(1.0)).loop_at_a_time[0];
  EXPECT_EQ(d.alpha, 2.0);
  EXPECT_EQ(d.gain_db, kInf);
  EXPECT_EQ(d.gain_db_low, -kInf);
  EXPECT_NEAR(d.phase_deg, 90.0, 1e-12);
}

// L = wn^2 / (s (s + 2 zeta wn)): T = wn^2/(s^2 + 2 zeta wn s + wn^2) peaks at
// 1/(2 zeta sqrt(1 - zeta^2)) at w = wn sqrt(1 - 2 zeta^2); with sigma = -1, M = -T.
// zeta = 1e-3 makes the peak 0.014 rad/s wide: a 40-per-decade grid alone would miss it.
TEST(DiskMargins, LightlyDampedClosedLoopPoleIsFound) {
  const double zeta = 1e-3, wn = 7.0;
  const StateSpace P = transfer_function({wn * wn}, {1.0, 2 * zeta * wn, 0.0});
  const DiskMarginReport r = disk_margins(P, scalar(1.0), -1.0);
  const double alpha = 2 * zeta * std::sqrt(1 - zeta * zeta);
  // Peak conditioning ~1/zeta amplifies rounding to ~1e-13; golden tolerance 1e-9 in log w on a
  // peak of relative curvature ~1/zeta^2 costs ~1e-12.
  EXPECT_NEAR(r.loop_at_a_time[0].alpha, alpha, 1e-9 * alpha);
  EXPECT_NEAR(r.loop_at_a_time[0].omega, wn * std::sqrt(1 - 2 * zeta * zeta), 1e-7 * wn);
}

// Balanced and skewed disks on one loop, checked three ways: (1) alpha against the min over
// w of |f^-1(-1/L(jw))| (the perturbation that puts a closed-loop pole at jw), evaluated from
// the polynomial, not the state space; (2) every real gain and unit-modulus phase inside the
// implied intervals leaves the loop stable (eigenvalues of A - f B C); (3) the perturbation
// f_c = -1/L(j w_c) at the critical frequency has |f^-1(f_c)| = alpha and makes a pole at j w_c.
TEST(DiskMargins, SkewedDisksAreConsistentWithDirectSearch) {
  const StateSpace P = transfer_function({25.0}, {1.0, 10.0, 10.0, 10.0});
  auto max_real_pole = [&](cd f) {
    const MatrixXcd Acl = P.A.cast<cd>() - f * (P.B * P.C).cast<cd>();
    return Eigen::ComplexEigenSolver<MatrixXcd>(Acl, false).eigenvalues().real().maxCoeff();
  };
  for (double sigma : {-1.0, -0.5, 0.0, 0.5, 1.0, 2.0}) {
    const DiskMargin d = disk_margins(P, scalar(1.0), sigma).loop_at_a_time[0];
    const auto [w_star, inv_alpha] = dense_sup(
        [&](double w) { return 1.0 / std::abs(disk_preimage(-1.0 / matlab_loop(w), sigma)); }, 1e-3, 1e3);
    EXPECT_NEAR(d.alpha, 1.0 / inv_alpha, 1e-10 / inv_alpha) << "sigma " << sigma;
    ASSERT_TRUE(std::isfinite(d.omega) && d.omega > 0.0) << "sigma " << sigma;
    EXPECT_NEAR(d.omega, w_star, 1e-6 * w_star) << "sigma " << sigma;

    // (2) Gains from g_min to g_max (capped at 1e3) and phases in [-pm, pm], just inside.
    const double gmax = std::min(std::pow(10.0, d.gain_db / 20), 1e3);
    const double gmin = std::pow(10.0, d.gain_db_low / 20);
    for (int k = 0; k <= 50; ++k) {
      const double g = std::exp(std::log(gmin * (1 + 1e-6)) + (std::log(gmax * (1 - 1e-6)) - std::log(gmin * (1 + 1e-6))) * k / 50);
      EXPECT_LT(max_real_pole(g), 0.0) << "sigma " << sigma << " g " << g;
      const double phi = (d.phase_deg * kPi / 180) * (1 - 1e-6) * (2.0 * k / 50 - 1.0);
      EXPECT_LT(max_real_pole(std::polar(1.0, phi)), 0.0) << "sigma " << sigma << " phi " << phi;
    }
    // (3) The critical perturbation is on the disk boundary and destabilises at j w_c.
    const cd fc = -1.0 / matlab_loop(d.omega);
    EXPECT_NEAR(std::abs(disk_preimage(fc, sigma)), d.alpha, 1e-12 * d.alpha) << "sigma " << sigma;
    const MatrixXcd Acl = P.A.cast<cd>() - fc * (P.B * P.C).cast<cd>();
    const Eigen::VectorXcd lam = Eigen::ComplexEigenSolver<MatrixXcd>(Acl, false).eigenvalues();
    // Eigenvalue error ~ eps ||A|| times the condition of a simple eigenvalue (moderate here).
    EXPECT_LT((lam.array() - cd(0.0, d.omega)).abs().minCoeff(), 1e-10 * (1 + Acl.norm())) << "sigma " << sigma;
  }
}

TEST(DiskMargins, DiscreteFirstOrderLoop) {
  // L(z) = k/(z - a), Ts = 0.1: T = k/(z - b), b = a - k, and |e^{jwTs} - b| is smallest at
  // z = sign(b), so with sigma = -1 alpha = (1 - |b|)/|k| at w = 0 (b > 0) or pi/Ts (b < 0).
  const double Ts = 0.1, a = 0.5;
  for (double k : {0.3, 0.9}) {
    const StateSpace P = transfer_function({k}, {1.0, -a}, Ts);
    const double b = a - k;
    const DiskMargin d = disk_margins(P, scalar(1.0), -1.0).loop_at_a_time[0];
    EXPECT_NEAR(d.alpha, (1 - std::abs(b)) / std::abs(k), 32 * kEps) << "k " << k;
    EXPECT_NEAR(d.omega, b > 0 ? 0.0 : kPi / Ts, 1e-12 / Ts) << "k " << k;
  }
}

TEST(DiskMargins, UnstableClosedLoopHasZeroMargin) {
  // 1/(s - 1) with gain 0.5: closed-loop pole at +0.5.
  const StateSpace P = transfer_function({1.0}, {1.0, -1.0});
  for (double sigma : {0.0, 1.0}) {
    const DiskMarginReport r = disk_margins(P, scalar(0.5), sigma);
    EXPECT_EQ(r.loop_at_a_time[0].alpha, 0.0);
    EXPECT_TRUE(std::isnan(r.loop_at_a_time[0].omega));
    EXPECT_EQ(r.loop_at_a_time[0].gain_db, 0.0);
    EXPECT_EQ(r.loop_at_a_time[0].phase_deg, 0.0);
    EXPECT_EQ(r.multiloop.alpha, 0.0);
    EXPECT_TRUE(std::isnan(r.multiloop.omega));
  }
  const DiskMarginCurve c = disk_margin_curve(P, scalar(0.5), {0.0, 1.0, kInf});
  for (double v : c.multiloop_alpha) EXPECT_EQ(v, 0.0);
  for (double v : c.loop_alpha[0]) EXPECT_EQ(v, 0.0);
  // Gain 2 stabilises it (pole at -1): the margin is positive again.
  EXPECT_GT(disk_margins(P, scalar(2.0)).loop_at_a_time[0].alpha, 0.0);
}

TEST(DiskMargins, RejectsBadArguments) {
  const StateSpace P = transfer_function({1.0}, {1.0, 1.0});
  EXPECT_THROW(disk_margins(P, MatrixXd::Ones(2, 1)), std::invalid_argument);
  EXPECT_THROW(disk_margins(P, scalar(std::nan(""))), std::invalid_argument);
  EXPECT_THROW(disk_margins(P, scalar(1.0), kInf), std::invalid_argument);
  // I + K D = 1 + 1 * (-1) = 0: ill-posed.
  const StateSpace Pd = transfer_function({-1.0, 0.0}, {1.0, 1.0});
  EXPECT_THROW(disk_margins(Pd, scalar(1.0)), std::domain_error);
  EXPECT_THROW(disk_margin_curve(P, scalar(1.0), {1.0, -1.0}), std::invalid_argument);
  EXPECT_THROW(disk_margin_curve(transfer_function({0.5}, {1.0, -0.5}, 0.1), scalar(1.0), {kInf}),
               std::invalid_argument);
  EXPECT_THROW(mu_diagonal_upper_bound(MatrixXcd::Ones(2, 3)), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------
// MIMO loops.

TEST(DiskMargins, DecoupledLoopsMultiloopIsTheWorstLoop) {
  // diag(g1, g2, g3) with diagonal K: S is diagonal, mu(S - I/2) = max_i |S_ii - 1/2|.
  const std::vector<StateSpace> g = {transfer_function({25.0}, {1.0, 10.0, 10.0, 10.0}),
                                     transfer_function({4.0}, {1.0, 1.2, 0.0}), transfer_function({3.0}, {1.0, 2.0})};
  const StateSpace P = diagonal(g);
  const MatrixXd K = Eigen::Vector3d(1.0, 1.5, 0.7).asDiagonal();
  for (double sigma : {0.0, 1.0, -1.0}) {
    const DiskMarginReport r = disk_margins(P, K, sigma);
    ASSERT_EQ(r.loop_at_a_time.size(), 3u);
    double worst = kInf;
    for (int i = 0; i < 3; ++i) {
      // Each loop alone (the others have no coupling to it) gives the same SISO margin; the
      // grids differ, so only the refined peaks agree: ~1e-12 relative, 1e-10 allowed.
      const DiskMargin alone = disk_margins(g[static_cast<std::size_t>(i)], K.block(i, i, 1, 1), sigma).loop_at_a_time[0];
      EXPECT_NEAR(r.loop_at_a_time[static_cast<std::size_t>(i)].alpha, alone.alpha, 1e-10 * alone.alpha)
          << "loop " << i << " sigma " << sigma;
      worst = std::min(worst, alone.alpha);
    }
    EXPECT_NEAR(r.multiloop.alpha, worst, 1e-10 * worst) << "sigma " << sigma;
  }
}

TEST(DiskMargins, TriangularCouplingMultiloopIsTheWorstLoop) {
  // P = [[g1, g12], [0, g2]], K = I: S and M are upper triangular, det(I - M Delta) =
  // prod(1 - M_ii delta_i), so mu = max |M_ii|. The D-scaling bound reaches it only as
  // d1/d2 -> 0 (bounded by e^-30 here), a hard case for the optimiser.
  const StateSpace g1 = transfer_function({25.0}, {1.0, 10.0, 10.0, 10.0});
  const StateSpace g12 = transfer_function({5.0}, {1.0, 3.0});
  const StateSpace g2 = transfer_function({3.0}, {1.0, 2.0});
  const StateSpace zero = transfer_function({0.0}, {1.0});
  const StateSpace P = stack_outputs(stack_inputs(g1, g12), stack_inputs(zero, g2));
  const DiskMarginReport r = disk_margins(P, MatrixXd::Identity(2, 2));
  const double worst = std::min(r.loop_at_a_time[0].alpha, r.loop_at_a_time[1].alpha);
  // The residual coupling |m12| e^-30 is ~1e-13; the 1-D search resolves log d to 1e-10.
  EXPECT_NEAR(r.multiloop.alpha, worst, 1e-9 * worst);
  EXPECT_NEAR(r.loop_at_a_time[0].alpha, disk_margins(g1, scalar(1.0)).loop_at_a_time[0].alpha, 1e-10);
}

// Doyle's spinning satellite (Doyle 1986; Zhou, Doyle & Glover, "Robust and Optimal
// Control", Sec. 9.6): P = 1/(s^2 + a^2) [[s - a^2, a (s + 1)], [-a (s + 1), s - a^2]], K = I,
// realised as A = [[0, a], [-a, 0]], B = I, C = [[1, a], [-a, 1]].
// T = 1/(s + 1) [[1, a], [-a, 1]]; S_11 = s/(s + 1), so |S_11 - 1/2| = 1/2 at every w and each
// loop alone has alpha = 2 (gain [0, inf), 90 deg). M = I/2 - T is normal, so mu = rho(M) =
// max |1/2 - (1 +- j a)/(1 + j w)|, whose square (1/4 + (a + w/2)^2)/(1 + w^2) peaks where
// w^2 + 2 a w - 1 = 0: w* = sqrt(a^2 + 1) - a.
TEST(DiskMargins, SpinningSatelliteLoopAtATimeHidesSmallMultiloopMargin) {
  const double a = 10.0;
  StateSpace P;
  P.A = (MatrixXd(2, 2) << 0, a, -a, 0).finished();
  P.B = MatrixXd::Identity(2, 2);
  P.C = (MatrixXd(2, 2) << 1, a, -a, 1).finished();
  P.D = MatrixXd::Zero(2, 2);
  const DiskMarginReport r = disk_margins(P, MatrixXd::Identity(2, 2));
  for (const DiskMargin& d : r.loop_at_a_time) {
    // |S_11 - 1/2| = 1/2 identically: rounding only.
    EXPECT_NEAR(d.alpha, 2.0, 8 * kEps);
    // alpha = 2 up to rounding reaches the pole of f: gain [0, inf), as MATLAB prints it.
    EXPECT_EQ(d.gain_db, kInf);
    EXPECT_EQ(d.gain_db_low, -kInf);
    EXPECT_NEAR(d.phase_deg, 90.0, 1e-9);
  }
  const double w_star = std::sqrt(a * a + 1) - a;
  const double mu2 = (0.25 + (a + w_star / 2) * (a + w_star / 2)) / (1 + w_star * w_star);
  const double alpha = 1.0 / std::sqrt(mu2);
  // m = 2: the bound is mu; golden tolerances make the value exact to ~1e-12.
  EXPECT_NEAR(r.multiloop.alpha, alpha, 1e-9 * alpha);
  EXPECT_NEAR(r.multiloop.omega, w_star, 1e-6 * w_star);
  EXPECT_LT(r.multiloop.alpha, 0.1);  // ~ +-0.87 dB, ~5.7 degrees: 20 times smaller than loop-at-a-time
  EXPECT_LT(r.multiloop.gain_db, 0.9);
  EXPECT_LT(r.multiloop.phase_deg, 6.0);

  // The margin is real: the common perturbation F = f(delta) I, delta = 1/lambda with lambda the
  // eigenvalue of M(j w*) of largest modulus, has |delta| = alpha and puts a pole at j w*.
  const MatrixXcd M = 0.5 * MatrixXcd::Identity(2, 2) -
                      P.C.cast<cd>() / cd(1.0, r.multiloop.omega);  // I/2 - T(j w*)
  const Eigen::VectorXcd lam = Eigen::ComplexEigenSolver<MatrixXcd>(M, false).eigenvalues();
  const cd worst = std::abs(lam(0)) > std::abs(lam(1)) ? lam(0) : lam(1);
  const cd delta = 1.0 / worst;
  EXPECT_NEAR(std::abs(delta), r.multiloop.alpha, 1e-9 * alpha);
  const cd f = (1.0 + delta / 2.0) / (1.0 - delta / 2.0);
  const MatrixXcd Apert = P.A.cast<cd>() - f * P.C.cast<cd>();  // A - B F K C
  const Eigen::VectorXcd poles_pert = Eigen::ComplexEigenSolver<MatrixXcd>(Apert, false).eigenvalues();
  EXPECT_LT((poles_pert.array() - cd(0.0, r.multiloop.omega)).abs().minCoeff(), 1e-9 * a);
}

// MATLAB diskmargin documentation, "Disk Margins of MIMO Feedback Loop": P = ss([0 10; -10 0],
// I, c, 0), C = [1 -2; 0 1], margins of the plant-output loop Lo = P C. S_o = (I + P C)^-1 is
// the transpose of the input sensitivity of (P^T, C^T), and mu(M^T) = mu(M) for diagonal Delta,
// so disk_margins(P^T, C^T) gives the output margins.
TEST(DiskMargins, MatlabMimoDocumentationExamples) {
  // The documentation prints DiskMargin = LowerBound (1/mu upper bound) and UpperBound (from a
  // destabilising perturbation) with the margin's GainMargin and PhaseMargin:
  //   c = [1 10; -10 1]: [0.3754, 0.3762] at w = 0, GainMargin [0.6839 1.4621], 21.2607 deg;
  //   c = [1 8; -10 1]:  [0.4890, 0.4899] at w = 0.2250, GainMargin [0.6071 1.6472], 27.4762 deg.
  struct Case { double c12, lower, upper, gmin, gmax, phase; };
  for (const Case c : {Case{10.0, 0.3754, 0.3762, 0.6839, 1.4621, 21.2607},
                       Case{8.0, 0.4890, 0.4899, 0.6071, 1.6472, 27.4762}}) {
    const MatrixXd a = (MatrixXd(2, 2) << 0, 10, -10, 0).finished();
    const MatrixXd cm = (MatrixXd(2, 2) << 1, c.c12, -10, 1).finished();
    const MatrixXd C = (MatrixXd(2, 2) << 1, -2, 0, 1).finished();
    const StateSpace Pt = make_state_space(a.transpose(), cm.transpose(), MatrixXd::Identity(2, 2), MatrixXd::Zero(2, 2));
    const DiskMarginReport r = disk_margins(Pt, C.transpose());
    for (const DiskMargin& d : r.loop_at_a_time) EXPECT_NEAR(d.alpha, 2.0, 1e-12) << "c12 " << c.c12;
    // With two blocks our bound is mu itself, so the margin must fall in MATLAB's bracket
    // (widened by half a unit in the printed digit).
    EXPECT_GE(r.multiloop.alpha, c.lower - 5e-5) << "c12 " << c.c12;
    EXPECT_LE(r.multiloop.alpha, c.upper + 5e-5) << "c12 " << c.c12;
    // ... and it is tight: at the critical frequency the phase-search lower bound on mu agrees.
    const MatrixXcd Pw = freqresp(Pt, r.multiloop.omega);
    MatrixXcd M = (MatrixXcd::Identity(2, 2) + C.transpose().cast<cd>() * Pw).inverse();
    M.diagonal().array() -= 0.5;
    EXPECT_NEAR(1.0 / mu_lower_bound(M), r.multiloop.alpha, 1e-7 * r.multiloop.alpha) << "c12 " << c.c12;
    // The documented gain and phase margins follow from DiskMargin by disk_from_alpha; the
    // printed alpha is rounded by 5e-5, which moves g_min, g_max and the phase by
    // |d/dalpha| * 5e-5 (4/(2+a)^2, 4/(2-a)^2, 180/pi/(1 + a^2/4) deg), plus their own rounding.
    const DiskMargin doc = disk_from_alpha(c.lower, 0.0);
    const double a0 = c.lower;
    EXPECT_NEAR(std::pow(10.0, doc.gain_db_low / 20), c.gmin, 5e-5 * (1 + 4 / ((2 + a0) * (2 + a0))));
    EXPECT_NEAR(std::pow(10.0, doc.gain_db / 20), c.gmax, 5e-5 * (1 + 4 / ((2 - a0) * (2 - a0))));
    EXPECT_NEAR(doc.phase_deg, c.phase, 5e-5 * (1 + 180 / kPi / (1 + a0 * a0 / 4)));
  }
}

// LQR state feedback u = -K x (P = (A, B, I, 0)) with diagonal R satisfies Kalman's identity
// (I + L)^H R (I + L) = R + G^H Q G >= R, L = K (jw I - A)^-1 B, G = (jw I - A)^-1 B, so
// sigma_max(R^1/2 S R^-1/2) <= 1: the D-scaling D = R^1/2 proves mu(S) <= 1 and |S_ii| <= 1.
// The skewed disk sigma = 1 (M = S) therefore has alpha >= 1 (gain [1/2, inf), 60 deg), loop
// at a time and multiloop. (The balanced disk only gets |S - 1/2| <= 3/2, alpha >= 2/3.)
MatrixXd kron_lyapunov(const MatrixXd& A, const MatrixXd& Q) {
  // Solves A^T X + X A + Q = 0 through (I kron A^T + A^T kron I) vec X = -vec Q.
  const Eigen::Index n = A.rows();
  MatrixXd Kr = MatrixXd::Zero(n * n, n * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    Kr.block(i * n, i * n, n, n) += A.transpose();
    for (Eigen::Index j = 0; j < n; ++j) Kr.block(i * n, j * n, n, n) += A(j, i) * MatrixXd::Identity(n, n);
  }
  const VectorXd x = Kr.fullPivLu().solve(-Eigen::Map<const VectorXd>(Q.data(), n * n));
  const MatrixXd X = Eigen::Map<const MatrixXd>(x.data(), n, n);
  return 0.5 * (X + X.transpose());
}

TEST(DiskMargins, LqrLoopsHaveSkewedDiskMarginAtLeastOne) {
  std::mt19937 rng(20200501);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> log_r(std::log(0.1), std::log(10.0));
  const int n = 5, m = 3;
  for (int trial = 0; trial < 3; ++trial) {
    MatrixXd A(n, n), B(n, m);
    for (int i = 0; i < n * n; ++i) A.data()[i] = normal(rng);
    for (int i = 0; i < n * m; ++i) B.data()[i] = normal(rng);
    VectorXd r(m);
    for (int i = 0; i < m; ++i) r(i) = std::exp(log_r(rng));
    const MatrixXd Rinv = r.cwiseInverse().asDiagonal();
    const MatrixXd Q = MatrixXd::Identity(n, n);
    // Bass's stabilising start: (A + beta I) W + W (A + beta I)^T = 2 B B^T, K0 = B^T W^-1.
    const double beta = std::max(0.0, spectral_abscissa(A)) + 1.0;
    const MatrixXd Ab = A + beta * MatrixXd::Identity(n, n);
    const MatrixXd W = kron_lyapunov(-Ab.transpose(), 2.0 * B * B.transpose());
    MatrixXd K = B.transpose() * W.inverse();
    ASSERT_LT(spectral_abscissa(A - B * K), 0.0);
    // Kleinman's Newton iteration on the Riccati equation.
    MatrixXd X;
    for (int it = 0; it < 60; ++it) {
      const MatrixXd Ak = A - B * K;
      X = kron_lyapunov(Ak, Q + K.transpose() * r.asDiagonal() * K);
      const MatrixXd Knew = Rinv * B.transpose() * X;
      const double step = (Knew - K).norm();
      K = Knew;
      if (step < 1e-13 * K.norm()) break;
    }
    const MatrixXd res = A.transpose() * X + X * A - X * B * Rinv * B.transpose() * X + Q;
    ASSERT_LT(res.norm(), 1e-9 * (1 + X.norm() * (A.norm() + X.norm() * (B * Rinv * B.transpose()).norm())));

    const StateSpace P = make_state_space(A, B, MatrixXd::Identity(n, n), MatrixXd::Zero(n, m));
    const DiskMarginReport rep = disk_margins(P, K, 1.0);
    // At w = inf S = I exactly, so sup >= 1 and alpha <= 1; the bound is alpha >= 1. The
    // optimiser overshoots a kink by ~1e-9 relative (xtol 1e-10 in log d), the Riccati
    // residual perturbs the identity by ~1e-12.
    for (const DiskMargin& d : rep.loop_at_a_time) {
      EXPECT_GE(d.alpha, 1.0 - 1e-8) << "trial " << trial;
      EXPECT_LE(d.alpha, 1.0 + 1e-12) << "trial " << trial;
      EXPECT_LE(d.gain_db_low, -20 * std::log10(2.0) + 1e-6);
      EXPECT_GE(d.phase_deg, 60.0 - 1e-5);
    }
    EXPECT_GE(rep.multiloop.alpha, 1.0 - 1e-8) << "trial " << trial;
    EXPECT_LE(rep.multiloop.alpha, 1.0 + 1e-12) << "trial " << trial;
  }
}

// ---------------------------------------------------------------------------------------
// The mu bound.

TEST(MuUpperBound, BracketedBySpectralRadiusAndNormAndOptimal) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int m : {2, 3, 4}) {
    for (int trial = 0; trial < (m == 3 ? 12 : 40); ++trial) {
      MatrixXcd M(m, m);
      // Odd trials are real, like M(0): there the two largest singular values usually
      // coalesce at the optimal scaling, the nonsmooth case.
      for (int i = 0; i < m * m; ++i) M.data()[i] = cd(normal(rng), trial % 2 ? 0.0 : normal(rng));
      // Badly scaled rows and columns make the scaling matter.
      for (int i = 0; i < m; ++i) {
        const double s = std::exp(2.0 * normal(rng));
        M.row(i) *= s;
        M.col(i) /= s;
      }
      VectorXd logd;
      const double ub = mu_diagonal_upper_bound(M, &logd);
      ASSERT_EQ(logd.size(), m);
      EXPECT_EQ(logd(0), 0.0);
      // rho(M) <= mu <= bound <= sigma_max(M); rounding in sigma_max and rho is ~eps * norm.
      const double norm = sigma_max(M);
      EXPECT_GE(ub, rho(M) * (1 - 1e-12)) << "m " << m << " trial " << trial;
      EXPECT_LE(ub, norm * (1 + 1e-12)) << "m " << m << " trial " << trial;
      // Optimality: no nearby or random scaling does better (up to the optimiser's tolerance).
      for (int k = 0; k < 20; ++k) {
        VectorXd x = logd;
        for (int i = 1; i < m; ++i) x(i) += (k < 10 ? 0.01 : 1.0) * normal(rng);
        const VectorXd d = x.array().exp();
        const MatrixXcd DMD = d.asDiagonal() * M * d.cwiseInverse().asDiagonal();
        EXPECT_LE(ub, sigma_max(DMD) * (1 + 1e-8)) << "m " << m << " trial " << trial;
      }
      // Against the test's own minimiser of the convex problem: BOBYQA alone stalls up to
      // ~1% high on real 4x4 matrices (kinks); both should reach the minimum to ~1e-12.
      if (m >= 3) {
        EXPECT_LE(ub, ellipsoid_min_scaling(M) * (1 + 1e-9)) << "m " << m << " trial " << trial;
      }
      // The returned scaling attains the bound.
      const VectorXd d = logd.array().exp();
      EXPECT_NEAR(sigma_max(d.asDiagonal() * M * d.cwiseInverse().asDiagonal()), ub, 1e-13 * norm);
      // m <= 3: the bound is mu itself, which the phase search reaches from below.
      if (m <= 3) {
        const double lb = mu_lower_bound(M);
        EXPECT_GE(ub, lb * (1 - 1e-12)) << "m " << m << " trial " << trial;
        EXPECT_LE(ub, lb * (1 + 1e-7)) << "m " << m << " trial " << trial;
      }
    }
  }
}

TEST(MuUpperBound, TriangularAndDiagonalMatrices) {
  MatrixXcd M(3, 3);
  M << cd(0.5, 0.1), cd(3, -2), cd(1, 1), 0, cd(-0.2, 0.7), cd(4, 0), 0, 0, cd(0.3, 0);
  // Triangular: mu = max |m_ii|, approached as the scaling pushes the couplings to zero;
  // e^-30 leaves ~1e-12 of the couplings.
  const double mu = M.diagonal().cwiseAbs().maxCoeff();
  EXPECT_NEAR(mu_diagonal_upper_bound(M), mu, 1e-8 * mu);
  const MatrixXcd D = M.diagonal().asDiagonal();
  EXPECT_NEAR(mu_diagonal_upper_bound(D), mu, 4 * kEps * mu);
  EXPECT_NEAR(mu_diagonal_upper_bound(M.topLeftCorner(1, 1)), std::abs(M(0, 0)), 0.0);
}

// disk_margin_curve against an independent evaluation: S = (I + K P(jw))^-1 from freqresp on a
// random 6-state, 3-input, 4-output plant with feedthrough. 1/multiloop_alpha must lie in
// [rho(M), sigma_max(M)] and the loop curves must be 1/|M_ii|.
TEST(DiskMarginCurve, MatchesFreqrespAndBoundsAtEveryFrequency) {
  std::mt19937 rng(42);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> log_w(std::log(1e-2), std::log(1e2));
  const int n = 6, m = 3, p = 4;
  StateSpace P;
  MatrixXd K;
  for (int attempt = 0;; ++attempt) {
    ASSERT_LT(attempt, 100);
    MatrixXd A(n, n), B(n, m), C(p, n), D(p, m);
    for (int i = 0; i < n * n; ++i) A.data()[i] = normal(rng);
    for (int i = 0; i < n * m; ++i) B.data()[i] = normal(rng);
    for (int i = 0; i < p * n; ++i) C.data()[i] = normal(rng);
    for (int i = 0; i < p * m; ++i) D.data()[i] = 0.3 * normal(rng);
    A -= (spectral_abscissa(A) + 0.5) * MatrixXd::Identity(n, n);
    K.resize(m, p);
    for (int i = 0; i < m * p; ++i) K.data()[i] = 0.3 * normal(rng);
    P = make_state_space(A, B, C, D);
    const MatrixXd E = (MatrixXd::Identity(m, m) + K * D).inverse();
    if (spectral_abscissa(A - B * E * K * C) < -0.05) break;
  }
  std::vector<double> w(24);
  for (double& x : w) x = std::exp(log_w(rng));
  w.push_back(0.0);
  w.push_back(kInf);
  const double shift = 0.5 * (0.3 - 1.0);  // sigma = 0.3
  const DiskMarginCurve c = disk_margin_curve(P, K, w, 0.3);
  ASSERT_EQ(c.omega.size(), w.size());
  ASSERT_EQ(c.loop_alpha.size(), static_cast<std::size_t>(m));
  for (std::size_t k = 0; k < w.size(); ++k) {
    const MatrixXcd Pw = std::isinf(w[k]) ? P.D.cast<cd>() : freqresp(P, w[k]);
    MatrixXcd M = (MatrixXcd::Identity(m, m) + K.cast<cd>() * Pw).inverse();
    M.diagonal().array() += shift;
    // Two backward-stable evaluations of a well-conditioned S differ by ~1e-14; 1e-10 is slack
    // for the condition of (jw I - Acl) near the slowest pole.
    for (int i = 0; i < m; ++i) {
      const double alpha_i = 1.0 / std::abs(M(i, i));
      EXPECT_NEAR(c.loop_alpha[static_cast<std::size_t>(i)][k], alpha_i, 1e-10 * alpha_i) << "w " << w[k];
    }
    const double mu = 1.0 / c.multiloop_alpha[k];
    EXPECT_GE(mu, rho(M) * (1 - 1e-10)) << "w " << w[k];
    EXPECT_LE(mu, sigma_max(M) * (1 + 1e-10)) << "w " << w[k];
    EXPECT_NEAR(mu, mu_lower_bound(M), 1e-6 * mu) << "w " << w[k];  // m = 3: bound = mu
  }
  // The margin is the minimum of the curves: no sample lies below it.
  const DiskMarginReport r = disk_margins(P, K, 0.3);
  for (std::size_t k = 0; k < w.size(); ++k) {
    EXPECT_GE(c.multiloop_alpha[k], r.multiloop.alpha * (1 - 1e-9));
    for (int i = 0; i < m; ++i) {
      EXPECT_GE(c.loop_alpha[static_cast<std::size_t>(i)][k], r.loop_at_a_time[static_cast<std::size_t>(i)].alpha * (1 - 1e-9));
    }
  }
  // And the curve at the critical frequency reproduces it.
  const DiskMarginCurve at = disk_margin_curve(P, K, {r.multiloop.omega}, 0.3);
  EXPECT_NEAR(at.multiloop_alpha[0], r.multiloop.alpha, 1e-8 * r.multiloop.alpha);
  EXPECT_LE(r.multiloop.alpha, std::min({r.loop_at_a_time[0].alpha, r.loop_at_a_time[1].alpha,
                                         r.loop_at_a_time[2].alpha}) * (1 + 1e-9));
}

// A 9-state, 4-input loop (the size of the paper's inner loop): the multiloop margin should
// take well under a second.
TEST(DiskMargins, NineStateFourInputLoopIsFast) {
  std::mt19937 rng(9);
  std::normal_distribution<double> normal;
  const int n = 9, m = 4;
  MatrixXd A(n, n), B(n, m), K(m, n);
  for (int i = 0; i < n * n; ++i) A.data()[i] = normal(rng);
  for (int i = 0; i < n * m; ++i) B.data()[i] = normal(rng);
  for (int i = 0; i < m * n; ++i) K.data()[i] = 0.2 * normal(rng);
  A -= (spectral_abscissa(A - B * K) + 0.3) * MatrixXd::Identity(n, n);
  const StateSpace P = make_state_space(A, B, MatrixXd::Identity(n, n), MatrixXd::Zero(n, m));
  const auto t0 = std::chrono::steady_clock::now();
  const DiskMarginReport r = disk_margins(P, K);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("disk_margins_9x4_seconds", std::to_string(seconds));
  std::printf("disk_margins 9 states, 4 inputs: %.3f s, multiloop alpha %.6f at %.4f rad/s\n", seconds,
              r.multiloop.alpha, r.multiloop.omega);
  EXPECT_GT(r.multiloop.alpha, 0.0);
  for (const DiskMargin& d : r.loop_at_a_time) EXPECT_LE(r.multiloop.alpha, d.alpha * (1 + 1e-9));
  // Speed is measured and printed, never asserted (machines are noisy): see tests/bench/.
  // Against a dense alpha(w) curve (0, then 600 log points over 6 decades): no sample lies
  // below the margin, and the densest sample comes within the O(h^2) = 1e-3 of a grid of
  // ratio 1.023 around a non-resonant peak.
  std::vector<double> w = {0.0};
  for (int k = 0; k <= 600; ++k) w.push_back(std::pow(10.0, -3.0 + 6.0 * k / 600));
  const DiskMarginCurve c = disk_margin_curve(P, K, w);
  double curve_min = kInf;
  for (double v : c.multiloop_alpha) {
    EXPECT_GE(v, r.multiloop.alpha * (1 - 1e-9));
    curve_min = std::min(curve_min, v);
  }
  EXPECT_LE(curve_min, r.multiloop.alpha * (1 + 1e-3));
}

// No states: S = (I + K D)^-1 is constant; P = 0.5, K = 1 gives M = 2/3 - 1/2, alpha = 6.
TEST(DiskMargins, StaticLoop) {
  const DiskMarginReport r = disk_margins(static_gain(scalar(0.5)), scalar(1.0));
  EXPECT_NEAR(r.loop_at_a_time[0].alpha, 6.0, 8 * kEps * 6.0);
  EXPECT_NEAR(r.multiloop.alpha, 6.0, 8 * kEps * 6.0);
  EXPECT_EQ(r.multiloop.omega, 0.0);
}

}  // namespace
}  // namespace amcgen
