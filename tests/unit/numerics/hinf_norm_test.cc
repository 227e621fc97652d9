#include "amcgen/numerics/hinf_norm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::MatrixXd;

constexpr double kHinfRelTol = 1e-10;  // the default rel_tol

// wn^2 / (s^2 + 2 zeta wn s + wn^2) scaled by gain.
StateSpace second_order(double wn, double zeta, double gain = 1.0) {
  return transfer_function({gain * wn * wn}, {1.0, 2.0 * zeta * wn, wn * wn});
}
// Closed-form resonance peak of second_order for zeta < 1/sqrt2 and its frequency.
double peak_value(double zeta, double gain = 1.0) {
  return gain / (2.0 * zeta * std::sqrt(1.0 - zeta * zeta));
}
double peak_omega(double wn, double zeta) { return wn * std::sqrt(1.0 - 2.0 * zeta * zeta); }

// The bracket contract: lower = value, lower <= upper <= lower (1 + rel_tol).
void expect_bracket(const HinfNorm& r, double rel_tol = kHinfRelTol) {
  EXPECT_EQ(r.value, r.lower);
  EXPECT_LE(r.lower, r.upper);
  EXPECT_LE(r.upper, r.lower * (1.0 + rel_tol));
}

// A closed-form norm N must lie in [lower, upper] up to the rounding of the
// evaluated sigma_max: eval_tol, by default 16 eps, which covers the O(n)
// operations of one evaluation for well-conditioned low-order systems (the
// lower bound can also lose the 2 eps the search ignores as noise).
void expect_norm(const HinfNorm& r, double exact, double rel_tol = kHinfRelTol,
                 double eval_tol = 16 * kEps) {
  expect_bracket(r, rel_tol);
  EXPECT_GE(r.upper, exact * (1.0 - eval_tol));
  EXPECT_LE(r.lower, exact * (1.0 + eval_tol));
}

TEST(HinfNorm, FirstOrderPeaksAtDc) {
  const auto G = transfer_function({3.0}, {1.0, 2.0});  // 3 / (s + 2)
  const auto r = hinf_norm(G);
  expect_norm(r, 1.5);
  EXPECT_NEAR(r.value, 1.5, 16 * kEps * 1.5);
  EXPECT_EQ(r.omega, 0.0);
  EXPECT_GE(r.iterations, 1);
}

TEST(HinfNorm, SecondOrderResonance) {
  for (double zeta : {0.05, 0.3, 0.6}) {
    const double wn = 5.0;
    const auto r = hinf_norm(second_order(wn, zeta));
    expect_norm(r, peak_value(zeta));
    // Near the peak sigma = P (1 - kappa (dw / w0)^2) with kappa = 2 / zeta^2 (1 - ...)
    // >= 1, so lower >= P / (1 + rel_tol) puts w within sqrt(rel_tol) of w0.
    EXPECT_NEAR(r.omega, peak_omega(wn, zeta), 2.0 * std::sqrt(kHinfRelTol) * wn) << zeta;
  }
}

TEST(HinfNorm, NoResonanceAboveCriticalDamping) {
  // zeta = 0.8 > 1/sqrt2: |G| decreases monotonically, the norm is G(0) = 1.
  const auto r = hinf_norm(second_order(2.0, 0.8));
  expect_norm(r, 1.0);
  EXPECT_EQ(r.omega, 0.0);
}

TEST(HinfNorm, MimoDiagonalTakesLargestChannel) {
  const double zeta = 0.1, wn = 3.0;
  const auto G = diagonal({transfer_function({2.0}, {1.0, 1.0}), second_order(wn, zeta, 0.5),
                           transfer_function({0.25}, {1.0, 4.0})});
  const auto r = hinf_norm(G);
  expect_norm(r, std::max(2.0, peak_value(zeta, 0.5)));  // 2.51 > 2
  EXPECT_NEAR(r.omega, peak_omega(wn, zeta), 2.0 * std::sqrt(kHinfRelTol) * wn);
}

TEST(HinfNorm, FeedthroughSupremumAtInfinity) {
  // (2s + 1)/(s + 1): |G|^2 = (4w^2 + 1)/(w^2 + 1) rises to 4; sup = 2 = sigma_max(D),
  // approached only as w -> infinity, so R = gamma^2 - 4 is ~1e-10 at the test level.
  const auto r = hinf_norm(transfer_function({2.0, 1.0}, {1.0, 1.0}));
  expect_norm(r, 2.0);
  EXPECT_EQ(r.omega, kInf);
  EXPECT_EQ(r.value, 2.0);
}

TEST(HinfNorm, FeedthroughMimoWithInteriorPeak) {
  // diag(0.5 + g, 1.5) with g a zeta = 0.2 resonance: channel 1 peaks near
  // |0.5 - 2.5j| ~ 2.55 > sigma_max(D) = 1.5, at no closed-form frequency, so a
  // golden-section search of the unimodal peak on [0.5, 1.2] is the oracle.
  const auto G = diagonal({parallel(second_order(1.0, 0.2), static_gain(MatrixXd::Constant(1, 1, 0.5))),
                           static_gain(MatrixXd::Constant(1, 1, 1.5))});
  const auto r = hinf_norm(G);
  expect_bracket(r);
  // Oracle: golden-section refinement of |0.5 + g(jw)| on the bracket [0.5, 1.2].
  double a = 0.5, b = 1.2;
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 200; ++i) {
    const double c = b - phi * (b - a), d = a + phi * (b - a);
    if (sigma_max_at(G, c) > sigma_max_at(G, d)) b = d; else a = c;
  }
  const double oracle = sigma_max_at(G, 0.5 * (a + b));
  EXPECT_GT(oracle, 1.5);
  EXPECT_LE(oracle, r.upper * (1.0 + 16 * kEps));
  EXPECT_GE(r.lower, oracle * (1.0 - 16 * kEps) / (1.0 + kHinfRelTol));
}

TEST(HinfNorm, LightlyDampedPeakMissedByGrid) {
  const double zeta = 1e-7, wn = 37.3;
  const auto G = second_order(wn, zeta);
  const double exact = peak_value(zeta);  // 5e6
  // A 1e5-point log grid over [1e-3, 1e3] steps by a factor 1.000138, i.e. 5e-3 rad/s
  // at 37.3 rad/s, while the half-power bandwidth is zeta wn = 3.7e-6 rad/s.
  FrequencyEvaluator eval(G);
  double grid = 0.0;
  const int N = 100000;
  for (int i = 0; i < N; ++i) grid = std::max(grid, eval.sigma_max(std::pow(10.0, -3.0 + 6.0 * i / (N - 1))));
  EXPECT_LT(grid, 1e-2 * exact);
  const auto r = hinf_norm(G);
  expect_norm(r, exact);
  EXPECT_NEAR(r.value, exact, 1e-9 * exact);
}

TEST(HinfNorm, DominantPeakNotAmongInitialGuesses) {
  // Twenty resonances; the initial guess probes the 16 least damped ones (and a
  // coarse grid that cannot resolve a relative bandwidth of 1e-6), but the
  // largest peak is channel 20 (zeta = 2e-6, gain 100: peak 2.5e7 against
  // <= 5e6 elsewhere), so only the Hamiltonian iteration can find it.
  std::vector<StateSpace> ch;
  double best = 0.0, best_w = 0.0;
  for (int k = 1; k <= 20; ++k) {
    const double wn = 37.3 * std::pow(1.3, k - 10), zeta = 1e-7 * k, gain = k == 20 ? 100.0 : 1.0;
    ch.push_back(second_order(wn, zeta, gain));
    if (peak_value(zeta, gain) > best) best = peak_value(zeta, gain), best_w = peak_omega(wn, zeta);
  }
  const auto G = diagonal(ch);
  const auto r = hinf_norm(G);
  // Each channel's peak is evaluated with relative error ~ eps (the residual's
  // real part cancels at resonance, the imaginary part 2 zeta wn w does not).
  expect_norm(r, best);
  EXPECT_NEAR(r.omega, best_w, 1e-6 * best_w);
  EXPECT_GE(r.iterations, 2);
}

TEST(HinfNorm, GammaJustAboveNormAtTightestTolerance) {
  // rel_tol = 1e-14: the final level sits 1e-14 above the peak, where H has a
  // pair lambda = +-delta + j w0 with delta ~ zeta w0 sqrt(2e-14) — numerically
  // indistinguishable from a double imaginary eigenvalue. Either reading must
  // give the right bracket.
  for (double zeta : {0.3, 1e-3}) {
    const auto r = hinf_norm(second_order(10.0, zeta), 1e-14);
    expect_norm(r, peak_value(zeta), 1e-14);
  }
}

TEST(HinfNorm, AllpassIsFlat) {
  // Products of (s - p)/(s + p), Re p > 0: |G(jw)| = 1 for every w.
  StateSpace G = transfer_function({1.0, -1.0}, {1.0, 1.0});
  G = series(G, transfer_function({1.0, -0.4, 4.04}, {1.0, 0.4, 4.04}));  // poles -0.2 +- 2j
  G = series(G, transfer_function({1.0, -30.0}, {1.0, 30.0}));
  // The series realisation has entries up to ~1e2 (the s + 30 factor and the
  // couplings), so one evaluation is exact only to ~ n eps 1e2 ~ 500 eps, and the search
  // maximises over that noise: eval_tol = 1e3 eps.
  const auto r = hinf_norm(G);
  expect_norm(r, 1.0, kHinfRelTol, 1e3 * kEps);
  // Test of the test: G is allpass.
  for (double w : {0.0, 0.3, 2.0, 7.0, 1e3}) EXPECT_NEAR(sigma_max_at(G, w), 1.0, 1e3 * kEps);

  // MIMO: an orthogonal rotation times an allpass.
  StateSpace H = diagonal({transfer_function({1.0, -2.0}, {1.0, 2.0}),
                           transfer_function({1.0, -5.0}, {1.0, 5.0})});
  MatrixXd Rot(2, 2);
  Rot << std::cos(0.7), -std::sin(0.7), std::sin(0.7), std::cos(0.7);
  H = series(H, static_gain(Rot));
  expect_norm(hinf_norm(H), 1.0);
}

TEST(HinfNorm, DiscreteFirstOrder) {
  const double Ts = 0.01, b = 2.0;
  // b / (z - a): |G(e^{j theta})| = |b| / |e^{j theta} - a|, largest at theta = 0
  // (a > 0) or theta = pi (a < 0), equal to |b| / (1 - |a|).
  const auto rp = hinf_norm(transfer_function({b}, {1.0, -0.5}, Ts));
  expect_norm(rp, b / 0.5);
  EXPECT_NEAR(rp.omega, 0.0, 1e-12);
  const auto rn = hinf_norm(transfer_function({-b}, {1.0, 0.8}, Ts));
  expect_norm(rn, b / 0.2);
  EXPECT_NEAR(rn.omega, M_PI / Ts, 1e-9 * M_PI / Ts);
}

TEST(HinfNorm, DiscreteResonanceMatchesContinuousFrequency) {
  // Poles r e^{+-j phi}: the peak sits near theta = phi; compare with a
  // golden-section oracle on sigma_max(G(e^{j w Ts})) around it.
  const double Ts = 0.02, rad = 0.999, phi = 0.6;
  const auto G = transfer_function({0.1, 0.05}, {1.0, -2.0 * rad * std::cos(phi), rad * rad}, Ts);
  const auto r = hinf_norm(G);
  expect_bracket(r);
  double a = 0.5 / Ts, b = 0.7 / Ts;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 200; ++i) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (sigma_max_at(G, c) > sigma_max_at(G, d)) b = d; else a = c;
  }
  const double oracle = sigma_max_at(G, 0.5 * (a + b));
  EXPECT_LE(oracle, r.upper * (1.0 + 1e3 * kEps));  // evaluation near a pole at distance 1e-3
  EXPECT_GE(r.lower, oracle * (1.0 - 1e3 * kEps) / (1.0 + kHinfRelTol));
  EXPECT_NEAR(r.omega, 0.5 * (a + b), 1e-4 / Ts);
  EXPECT_NEAR(sigma_max_at(G, r.omega), r.value, 1e3 * kEps * r.value);
}

TEST(HinfNorm, UnstableRejectedButLinfWorks) {
  // 1 / (s - 1): |G(jw)| = 1 / sqrt(w^2 + 1), L-infinity norm 1 at DC.
  const auto G = transfer_function({1.0}, {1.0, -1.0});
  try {
    hinf_norm(G);
    FAIL() << "expected std::domain_error";
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("unstable"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1+0j"), std::string::npos) << e.what();
  }
  expect_norm(linf_norm(G), 1.0);
  // Unstable resonance: 1 / (s^2 - 2 zeta wn s + wn^2) has the same magnitude as
  // its stable mirror.
  const double zeta = 0.05, wn = 4.0;
  const auto U = transfer_function({wn * wn}, {1.0, -2.0 * zeta * wn, wn * wn});
  EXPECT_THROW(hinf_norm(U), std::domain_error);
  expect_norm(linf_norm(U), peak_value(zeta));
  // Discrete: pole at 1.25.
  EXPECT_THROW(hinf_norm(transfer_function({1.0}, {1.0, -1.25}, 0.1)), std::domain_error);
  expect_norm(linf_norm(transfer_function({1.0}, {1.0, -1.25}, 0.1)), 4.0);  // 1/|1 - 1.25|
}

TEST(HinfNorm, AxisPolesRejected) {
  for (const auto& G : {transfer_function({1.0}, {1.0, 0.0}),           // 1/s
                        transfer_function({1.0}, {1.0, 0.0, 4.0}),      // 1/(s^2 + 4)
                        transfer_function({1.0}, {1.0, -1.0}, 0.1),     // 1/(z - 1)
                        transfer_function({1.0}, {1.0, 1.0}, 0.1)}) {   // 1/(z + 1)
    EXPECT_THROW(linf_norm(G), std::domain_error);
    EXPECT_THROW(hinf_norm(G), std::domain_error);
  }
  try {
    linf_norm(transfer_function({1.0}, {1.0, 0.0, 4.0}));
    FAIL();
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("imaginary axis"), std::string::npos) << e.what();
  }
}

TEST(HinfNorm, DegenerateSystems) {
  MatrixXd D(2, 3);
  D << 1, 2, 0, 0, 1, -1;
  const auto s = hinf_norm(static_gain(D));
  EXPECT_NEAR(s.value, Eigen::JacobiSVD<MatrixXd>(D).singularValues()(0), 8 * kEps * 3);
  EXPECT_EQ(s.upper, s.lower);
  EXPECT_EQ(s.iterations, 0);
  // States but C = 0: G = 0 exactly.
  const auto z = hinf_norm(make_state_space(-MatrixXd::Identity(2, 2), MatrixXd::Ones(2, 1),
                                            MatrixXd::Zero(1, 2), MatrixXd::Zero(1, 1)));
  EXPECT_EQ(z.value, 0.0);
  EXPECT_EQ(z.upper, 0.0);
  // Bad tolerance and malformed systems.
  const auto G = transfer_function({1.0}, {1.0, 1.0});
  EXPECT_THROW(hinf_norm(G, 0.0), std::invalid_argument);
  EXPECT_THROW(hinf_norm(G, 1.0), std::invalid_argument);
  EXPECT_THROW(hinf_norm(G, std::nan("")), std::invalid_argument);
  StateSpace bad = G;
  bad.B.resize(2, 1);
  EXPECT_THROW(hinf_norm(bad), std::invalid_argument);
}

// Seeded random stable (or, for linf, merely axis-free) systems.
StateSpace random_system(std::mt19937& rng, int n, int m, int p, bool stable, double Ts) {
  std::normal_distribution<double> N(0.0, 1.0);
  MatrixXd A(n, n), B(n, m), C(p, n), D(p, m);
  for (int i = 0; i < A.size(); ++i) A(i) = N(rng);
  for (int i = 0; i < B.size(); ++i) B(i) = N(rng);
  for (int i = 0; i < C.size(); ++i) C(i) = N(rng);
  for (int i = 0; i < D.size(); ++i) D(i) = std::uniform_real_distribution<double>(0, 1)(rng) < 0.5 ? 0.0 : N(rng);
  if (Ts > 0.0) {
    // Scale A to spectral radius 0.95 (stable) or 1.3 with no modulus near 1 being likely.
    A *= (stable ? 0.95 : 1.3) / spectral_radius(A);
  } else {
    const double shift = spectral_abscissa(A) + (stable ? 0.1 : -0.05);
    A -= shift * MatrixXd::Identity(n, n);
  }
  return make_state_space(A, B, C, D, Ts);
}

void check_random_property(const StateSpace& G, const HinfNorm& r, std::mt19937& rng) {
  expect_bracket(r);
  FrequencyEvaluator eval(G);
  const double wmax = G.discrete() ? M_PI / G.Ts : 1e3;
  std::uniform_real_distribution<double> U(G.discrete() ? 0.0 : -3.0, G.discrete() ? wmax : 3.0);
  // Evaluation error of sigma_max(G(jw)) on these shifted Gaussian systems:
  // backward error n eps ||A|| times ||(jwI - A)^-1|| (<= ~1e2 here) relative to
  // the peak; 1e4 eps covers it with margin for n <= 12.
  const double slack = 1e4 * kEps * r.upper;
  for (int i = 0; i < 2000; ++i) {
    const double u = U(rng);
    const double w = G.discrete() ? u : std::pow(10.0, u);
    ASSERT_LE(eval.sigma_max(w), r.upper + slack) << "w = " << w;
  }
  // omega = +infinity (continuous) evaluates D.
  EXPECT_NEAR(eval.sigma_max(r.omega), r.value, std::max(kHinfRelTol * r.value, slack));
}

TEST(HinfNorm, RandomContinuousProperty) {
  std::mt19937 rng(20240601);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + trial % 12, m = 1 + trial % 3, p = 1 + (trial / 3) % 3;
    const bool stable = trial % 4 != 3;
    const auto G = random_system(rng, n, m, p, stable, 0.0);
    const auto r = stable ? hinf_norm(G) : linf_norm(G);
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " n=" << n);
    check_random_property(G, r, rng);
  }
}

TEST(HinfNorm, RandomDiscreteProperty) {
  std::mt19937 rng(777);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 1 + trial % 10, m = 1 + trial % 2, p = 1 + (trial / 2) % 3;
    const bool stable = trial % 5 != 4;
    const auto G = random_system(rng, n, m, p, stable, 0.05);
    if (!stable && (poles(G).cwiseAbs().array() - 1.0).abs().minCoeff() < 1e-3) continue;
    const auto r = stable ? hinf_norm(G) : linf_norm(G);
    SCOPED_TRACE(::testing::Message() << "trial " << trial << " n=" << n);
    check_random_property(G, r, rng);
    EXPECT_GE(r.omega, 0.0);
    EXPECT_LE(r.omega, M_PI / G.Ts * (1.0 + 4 * kEps));
  }
}

TEST(FrequencyEvaluator, MatchesFreqresp) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const double Ts = trial % 2 ? 0.1 : 0.0;
    const auto G = random_system(rng, 3 + trial, 2, 3, true, Ts);
    FrequencyEvaluator eval(G);
    for (double w : {0.0, 0.37, 1.0, 4.2, 20.0}) {
      const Eigen::MatrixXcd ref = freqresp(G, w);
      // Both are backward-stable solves of the same system; the difference is
      // bounded by cond(jwI - A) n eps ||G|| (cond <= ~1e2 for these shifts).
      EXPECT_LE((eval.response(w) - ref).norm(), 1e4 * kEps * (1.0 + ref.norm())) << trial << " " << w;
    }
  }
  const auto G = transfer_function({1.0}, {1.0, 0.0, 4.0});  // poles +-2j
  FrequencyEvaluator eval(G);
  EXPECT_THROW(eval.sigma_max(2.0), std::domain_error);
  EXPECT_EQ(eval.response(kInf).norm(), 0.0);
  EXPECT_THROW(sigma_max_at(transfer_function({1.0}, {1.0, 0.5}, 0.1), kInf), std::invalid_argument);
}

}  // namespace
}  // namespace amcgen
