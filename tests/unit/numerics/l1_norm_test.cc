#include "amcgen/numerics/l1_norm.h"

#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;


// The bracket must contain `truth` and be as narrow as asked. `truth` is a closed
// form evaluated in double (a handful of operations: relative error <= 16 eps).
void expect_bracket(const L1Bracket& r, double truth, double rel_gap) {
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.lower, truth * (1.0 + 16.0 * kEps)) << "lower " << r.lower << " truth " << truth;
  EXPECT_GE(r.upper, truth * (1.0 - 16.0 * kEps)) << "upper " << r.upper << " truth " << truth;
  EXPECT_LE(r.upper - r.lower, rel_gap * r.lower);
  EXPECT_LE(r.lower, r.upper);
}

// L1 norm of wn^2/(s^2 + 2 zeta wn s + wn^2), 0 < zeta < 1. The impulse response
// h(t) = (wn/sqrt(1-zeta^2)) e^{-sigma t} sin(wd t), sigma = zeta wn, wd = wn sqrt(1-zeta^2),
// has lobes on [k pi/wd, (k+1) pi/wd] whose areas are A_0 r^k, r = e^{-sigma pi/wd}, with
//   A_0 = (wn/sqrt(1-zeta^2)) int_0^{pi/wd} e^{-sigma t} sin(wd t) dt
//       = (wn/sqrt(1-zeta^2)) wd (1 + r)/(sigma^2 + wd^2) = 1 + r.
// So ||G||_L1 = (1 + r)/(1 - r) = coth(zeta pi / (2 sqrt(1 - zeta^2))), independent of wn.
double underdamped_l1(double zeta) {
  return 1.0 / std::tanh(zeta * kPi / (2.0 * std::sqrt(1.0 - zeta * zeta)));
}

TEST(L1Norm, FirstOrderIsGainOverPole) {
  for (auto [k, a] : std::vector<std::pair<double, double>>{{3.0, 2.0}, {-0.5, 0.01}, {1e3, 1e3}}) {
    const auto r = l1_norm(transfer_function({k}, {1.0, a}));
    expect_bracket(r, std::abs(k) / a, 1e-6);
    ASSERT_EQ(r.row_lower.size(), 1u);
    EXPECT_GT(r.horizon, 0.0);
  }
}

TEST(L1Norm, PositiveImpulseResponsesEqualDcGain) {
  // Overdamped: 1/((s+1)(s+3)) and (s+2)/((s+1)(s+3)) = (1/2)/(s+1) + (1/2)/(s+3), both
  // with g >= 0, so the L1 norm is G(0).
  expect_bracket(l1_norm(transfer_function({1.0}, {1.0, 4.0, 3.0})), 1.0 / 3.0, 1e-6);
  expect_bracket(l1_norm(transfer_function({1.0, 2.0}, {1.0, 4.0, 3.0})), 2.0 / 3.0, 1e-6);
  // Repeated poles (Jordan blocks, strongly non-normal companion forms): t^{k-1} e^{-t}/(k-1)!.
  expect_bracket(l1_norm(transfer_function({1.0}, {1.0, 2.0, 1.0}), 1e-9), 1.0, 1e-9);
  expect_bracket(l1_norm(transfer_function({1.0}, {1.0, 4.0, 6.0, 4.0, 1.0})), 1.0, 1e-6);
  // Widely separated time scales: 1/(s+1000) + 1/(s+0.01) = 100.001.
  const StateSpace stiff =
      parallel(transfer_function({1.0}, {1.0, 1000.0}), transfer_function({1.0}, {1.0, 0.01}));
  expect_bracket(l1_norm(stiff), 100.001, 1e-6);
}

TEST(L1Norm, UnderdampedSecondOrderIsGeometricSeriesOfLobes) {
  for (double zeta : {0.7, 0.3, 0.1, 0.02}) {
    for (double wn : {0.7, 3.0, 40.0}) {
      const StateSpace G = transfer_function({wn * wn}, {1.0, 2.0 * zeta * wn, wn * wn});
      for (double gap : {1e-4, 1e-6, 1e-9}) {
        SCOPED_TRACE(testing::Message() << "zeta " << zeta << " wn " << wn << " gap " << gap);
        expect_bracket(l1_norm(G, gap), underdamped_l1(zeta), gap);
      }
    }
  }
}

TEST(L1Norm, StaticGainIsExactRowSum) {
  MatrixXd D(2, 3);
  D << 1.0, -2.0, 0.5, -4.0, 0.0, 0.25;
  const auto r = l1_norm(static_gain(D));
  EXPECT_EQ(r.lower, 4.25);
  EXPECT_EQ(r.upper, 4.25);
  EXPECT_EQ(r.row_lower[0], 3.5);
  EXPECT_EQ(r.row_upper[1], 4.25);
  EXPECT_EQ(r.steps, 0);
  // D adds exactly |D_ij| to a dynamic entry: 2/(s+1) - 3 has L1 norm 2 + 3.
  expect_bracket(l1_norm(transfer_function({-3.0, -1.0}, {1.0, 1.0})), 5.0, 1e-6);
}

TEST(L1Norm, MimoIsMaxOverRowsOfRowSums) {
  const double zeta = 0.15;
  const StateSpace g11 = transfer_function({2.0}, {1.0, 1.0});                       // 2
  const StateSpace g12 = transfer_function({-1.0}, {1.0, 4.0});                      // 0.25
  const StateSpace g21 = transfer_function({9.0}, {1.0, 2.0 * zeta * 3.0, 9.0});     // coth(...)
  const StateSpace g22 = transfer_function({0.5}, {1.0});                            // 0.5 (D only)
  const StateSpace G = stack_outputs(stack_inputs(g11, g12), stack_inputs(g21, g22));
  const double row0 = 2.25, row1 = underdamped_l1(zeta) + 0.5;
  const auto r = l1_norm(G, 1e-7);
  expect_bracket(r, std::max(row0, row1), 1e-7);
  ASSERT_EQ(r.row_lower.size(), 2u);
  // Every row bracket is valid (the refined one also narrow).
  EXPECT_LE(r.row_lower[0], row0 * (1 + 16 * kEps));
  EXPECT_GE(r.row_upper[0], row0 * (1 - 16 * kEps));
  EXPECT_LE(r.row_lower[1], row1 * (1 + 16 * kEps));
  EXPECT_GE(r.row_upper[1], row1 * (1 - 16 * kEps));
}

TEST(L1Norm, ZeroSystemIsExactlyZero) {
  StateSpace G = transfer_function({1.0}, {1.0, 3.0, 2.0});
  G.B.setZero();
  const auto r = l1_norm(G);
  EXPECT_EQ(r.lower, 0.0);
  EXPECT_EQ(r.upper, 0.0);
  EXPECT_TRUE(r.converged);
}

TEST(L1Norm, DiscreteFirstOrderIsGeometricSeries) {
  // b/(z - a): h[k] = b a^{k-1}, sum |b| / (1 - |a|).
  for (auto [b, a] : std::vector<std::pair<double, double>>{{1.0, 0.9}, {-2.0, -0.7}, {0.3, 0.999}}) {
    SCOPED_TRACE(testing::Message() << "b " << b << " a " << a);
    const auto r = l1_norm(transfer_function({b}, {1.0, -a}, 0.01));
    expect_bracket(r, std::abs(b) / (1.0 - std::abs(a)), 1e-6);
    EXPECT_GT(r.horizon, 0.0);
  }
  // (2z + 1)/(z - 0.5) = 2 + 2/(z - 0.5): h[0] = 2, h[k] = 2 0.5^{k-1}; sum 6.
  expect_bracket(l1_norm(transfer_function({2.0, 1.0}, {1.0, -0.5}, 0.1), 1e-9), 6.0, 1e-9);
  // Nilpotent (FIR): (z^2 + 2z - 3)/z^2 = 1 + 2 z^-1 - 3 z^-2: sum 6, exactly.
  expect_bracket(l1_norm(transfer_function({1.0, 2.0, -3.0}, {1.0, 0.0, 0.0}, 1.0)), 6.0, 1e-12);
}

TEST(L1Norm, SlowAndNearlyMarginalPoles) {
  // 1/(s + 1e-3): ||G||_L1 = 1000, horizon ~ 2e4 s; reached by step doubling, not 1e6 steps.
  const auto r = l1_norm(transfer_function({1.0}, {1.0, 1e-3}));
  expect_bracket(r, 1000.0, 1e-6);
  EXPECT_LT(r.steps, 2000);
  // Lightly damped and slow next to fast: the sum of the two closed forms (same output,
  // separate inputs).
  const StateSpace G = stack_inputs(transfer_function({1e-4}, {1.0, 2e-4, 1e-4}),  // zeta 0.01
                                    transfer_function({5.0}, {1.0, 50.0}));
  expect_bracket(l1_norm(G), underdamped_l1(0.01) + 0.1, 1e-6);
}

TEST(L1Norm, GapBelowRoundingIsReportedButStillValid) {
  const double zeta = 0.05;
  const auto r = l1_norm(transfer_function({4.0}, {1.0, 2.0 * zeta * 2.0, 4.0}), 1e-16);
  EXPECT_FALSE(r.converged);
  EXPECT_LE(r.lower, underdamped_l1(zeta) * (1 + 16 * kEps));
  EXPECT_GE(r.upper, underdamped_l1(zeta) * (1 - 16 * kEps));
  // What is reachable: 4x the rounding allowance u = 4 n eps N, N ~ 3e4 base steps.
  EXPECT_LE(r.upper - r.lower, 1e-9 * r.lower);
}

TEST(L1Norm, RejectsUnstableAndMarginalSystems) {
  auto expect_domain = [](const StateSpace& G, const std::string& fragment) {
    try {
      l1_norm(G);
      ADD_FAILURE() << "no exception";
    } catch (const std::domain_error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_domain(transfer_function({1.0}, {1.0, -1.0}), "pole s = 1");
  expect_domain(transfer_function({1.0}, {1.0, 0.0}), "pole s = 0");      // integrator
  expect_domain(transfer_function({1.0}, {1.0, 0.0, 4.0}), "real part");  // poles +-2j
  expect_domain(transfer_function({1.0}, {1.0, -1.0}, 0.1), "|z| = 1");
  expect_domain(transfer_function({1.0}, {1.0, 1.2}, 0.1), "|z| = 1.2");
}

TEST(L1Norm, RejectsBadInput) {
  const StateSpace G = transfer_function({1.0}, {1.0, 1.0});
  for (double gap : {0.0, -1e-6, std::nan(""), std::numeric_limits<double>::infinity()})
    EXPECT_THROW(l1_norm(G, gap), std::invalid_argument);
  StateSpace bad = G;
  bad.B = MatrixXd::Ones(2, 1);
  EXPECT_THROW(l1_norm(bad), std::invalid_argument);
  bad = G;
  bad.A(0, 0) = std::nan("");
  EXPECT_THROW(l1_norm(bad), std::invalid_argument);
}

// ---------------------------------------------------------------------------
// Seeded random systems.

// Stable A = S blockdiag(modal 2x2 blocks [-s w; -w -s], one real pole if n is odd) S^-1
// with wn log-uniform in [wlo, whi], zeta uniform in [zlo, zhi]. S orthogonal (A normal)
// or Gaussian (non-normal).
MatrixXd random_stable(int n, std::mt19937& rng, double wlo, double whi, double zlo, double zhi,
                       bool normal) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  MatrixXd L = MatrixXd::Zero(n, n);
  for (int k = 0; k + 1 < n; k += 2) {
    const double wn = wlo * std::pow(whi / wlo, U(rng));
    const double zeta = zlo + (zhi - zlo) * U(rng);
    const double s = zeta * wn, w = wn * std::sqrt(1.0 - zeta * zeta);
    L(k, k) = -s;
    L(k + 1, k + 1) = -s;
    L(k, k + 1) = w;
    L(k + 1, k) = -w;
  }
  if (n % 2 == 1) L(n - 1, n - 1) = -wlo * std::pow(whi / wlo, U(rng));
  MatrixXd S(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) S(i, j) = N(rng);
  if (normal) {
    S = Eigen::HouseholderQR<MatrixXd>(S).householderQ();
    return S * L * S.transpose();
  }
  S += 2.0 * MatrixXd::Identity(n, n);  // keeps cond(S) moderate
  return S * L * S.inverse();
}

MatrixXd gaussian(int r, int c, std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  MatrixXd M(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) M(i, j) = N(rng);
  return M;
}

// Independent oracle for the rows of a continuous system: g sampled on the uniform grid
// t_k = k delta with Phi = exp(A delta) from Eigen's MatrixFunctions (Pade), and the
// integral of |p| of the linear interpolant taken exactly on each cell. Rolle/Taylor:
// |g - p| <= K_k s (delta - s)/2 on cell k, with sup |g''| = sup |C_i e^{As} A^2 x_k| <=
// K_k = min(||C_i A^2|| ||x_k||, ||C_i|| ||A^2 x_k||) e^{max(mu,0) delta} (mu the logarithmic
// norm), so the quadrature error is <= sum_k K_k delta^3/12. Beyond
// T (where the states are < 1e-13 of their start): with ||exp(A tau)|| <= 1/2,
// int_0^inf ||e^{As} x|| ds <= tau e^{max(mu,0) tau} ||x|| / (1 - 1/2).
// Rounding: the recurrence x_{k+1} = Phi x_k loses about n eps relative per step
// (the grid is stopped where the sum has converged), bounded by 4 n eps N L.
struct Oracle {
  std::vector<double> value, error;
};

Oracle fine_grid_oracle(const StateSpace& G, double delta) {
  const int n = static_cast<int>(G.states()), m = static_cast<int>(G.inputs()),
            p = static_cast<int>(G.outputs());
  const MatrixXd Phi = (G.A * delta).exp();
  const double mu =
      Eigen::SelfAdjointEigenSolver<MatrixXd>(MatrixXd(0.5 * (G.A + G.A.transpose()))).eigenvalues().maxCoeff();
  const double grow = std::exp(std::max(mu, 0.0) * delta);
  const MatrixXd A2 = G.A * G.A, CA2 = G.C * A2;
  Oracle o{std::vector<double>(static_cast<std::size_t>(p), 0.0),
           std::vector<double>(static_cast<std::size_t>(p), 0.0)};
  MatrixXd X = G.B, Xn(n, m), G0 = G.C * X, G1(p, m), Y(n, m);
  const double x0 = X.norm();
  long N = 0;
  while (X.norm() > 1e-13 * x0 || N < 10) {
    Xn.noalias() = Phi * X;
    G1.noalias() = G.C * Xn;
    Y.noalias() = A2 * X;
    for (int j = 0; j < m; ++j) {
      const double xn = X.col(j).norm(), yn = Y.col(j).norm();
      for (int i = 0; i < p; ++i) {
        const double a = G0(i, j), b = G1(i, j);
        const double cell = a * b >= 0 ? 0.5 * delta * (std::abs(a) + std::abs(b))
                                        : 0.5 * delta * (a * a + b * b) / (std::abs(a) + std::abs(b));
        o.value[static_cast<std::size_t>(i)] += cell;
        const double K = std::min(CA2.row(i).norm() * xn, G.C.row(i).norm() * yn) * grow;
        o.error[static_cast<std::size_t>(i)] += K * delta * delta * delta / 12.0;
      }
    }
    X.swap(Xn);
    G0.swap(G1);
    ++N;
  }
  double tau = delta;
  MatrixXd E = Phi;
  while (E.norm() > 0.5) {
    E = E * E;
    tau *= 2.0;
  }
  const double tail_factor = 2.0 * tau * std::exp(std::max(mu, 0.0) * tau);
  for (int i = 0; i < p; ++i) {
    auto iu = static_cast<std::size_t>(i);
    for (int j = 0; j < m; ++j) {
      o.value[iu] += std::abs(G.D(i, j));
      o.error[iu] += G.C.row(i).norm() * X.col(j).norm() * tail_factor;
    }
    o.error[iu] += 4.0 * n * kEps * static_cast<double>(N) * o.value[iu];
  }
  return o;
}

TEST(L1Norm, RandomSystemsAgreeWithFineGridQuadrature) {
  std::mt19937 rng(20240611);
  for (int trial = 0; trial < 4; ++trial) {
    const bool normal = trial % 2 == 0;
    const int n = 4 + trial % 2;
    StateSpace G = make_state_space(random_stable(n, rng, 1.0, 4.0, 0.2, 0.8, normal),
                                    gaussian(n, 2, rng), gaussian(2, n, rng), gaussian(2, 2, rng));
    const double gap = 1e-6;
    const auto r = l1_norm(G, gap);
    EXPECT_TRUE(r.converged);
    EXPECT_LE(r.upper - r.lower, gap * r.lower);
    // The derivative bound is looser for the non-normal A: a finer grid keeps the
    // oracle error well inside the bracket width.
    const Oracle o = fine_grid_oracle(G, normal ? 1e-4 : 5e-5);
    for (std::size_t i = 0; i < 2; ++i) {
      SCOPED_TRACE(testing::Message() << "trial " << trial << " row " << i << " oracle " << o.value[i]
                                      << " +- " << o.error[i] << " bracket [" << r.row_lower[i] << ", "
                                      << r.row_upper[i] << "]");
      // The oracle error must be small enough for the check to mean something.
      EXPECT_LT(o.error[i], 0.5 * gap * o.value[i]);
      EXPECT_GE(o.value[i] + o.error[i], r.row_lower[i]);
      EXPECT_LE(o.value[i] - o.error[i], r.row_upper[i]);
    }
  }
}

TEST(L1Norm, RandomDiscreteSystemsAgreeWithDirectSum) {
  std::mt19937 rng(77);
  for (int trial = 0; trial < 5; ++trial) {
    const int n = 3 + trial;
    // Continuous modes sampled at Ts: poles e^{lambda Ts}, some oscillating, some negative real.
    MatrixXd Ac = random_stable(n, rng, 0.5, 20.0, 0.05, 0.9, trial % 2 == 0);
    MatrixXd A = (Ac * 0.1).exp();
    if (trial == 3) A = -A;  // poles near -1: alternating signs
    const StateSpace G = make_state_space(A, gaussian(n, 3, rng), gaussian(2, n, rng),
                                          gaussian(2, 3, rng), 0.1);
    const auto r = l1_norm(G, 1e-8);
    EXPECT_TRUE(r.converged);
    // Direct sum with an independent tail: once ||A^K|| <= 1/2 (checked by powers), the
    // remainder after k terms is <= ||C_i|| ||X_k e_j|| K sup_{r<K}||A^r|| / (1 - 1/2).
    MatrixXd X = G.B;
    std::vector<double> s(2, 0.0);
    for (int i = 0; i < 2; ++i) s[static_cast<std::size_t>(i)] = G.D.row(i).cwiseAbs().sum();
    for (long k = 0; k < 200000 && X.norm() > 1e-15 * G.B.norm(); ++k) {
      const MatrixXd H = G.C * X;
      for (int i = 0; i < 2; ++i) s[static_cast<std::size_t>(i)] += H.row(i).cwiseAbs().sum();
      X = A * X;
    }
    int K = 1;
    double sup = 1.0;
    MatrixXd P = A;
    while (P.norm() > 0.5) {
      sup = std::max(sup, P.norm());
      P = P * A;
      ++K;
    }
    for (std::size_t i = 0; i < 2; ++i) {
      const double tail = 2.0 * K * sup * G.C.row(static_cast<Eigen::Index>(i)).norm() * X.norm();
      // Rounding of the direct sum: ~n eps per product, ~1e4 products at most here.
      const double round = 1e5 * n * kEps * s[i];
      SCOPED_TRACE(testing::Message() << "trial " << trial << " direct " << s[i] << " bracket ["
                                      << r.row_lower[i] << ", " << r.row_upper[i] << "]");
      EXPECT_GE(s[i] + tail + round, r.row_lower[i]);
      EXPECT_LE(s[i] - round, r.row_upper[i]);
    }
  }
}

TEST(L1Norm, SmallerGapGivesNestedBracket) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 3; ++trial) {
    const int n = 6;
    const StateSpace G = make_state_space(random_stable(n, rng, 0.5, 10.0, 0.03, 0.7, trial == 0),
                                          gaussian(n, 3, rng), gaussian(3, n, rng), MatrixXd::Zero(3, 3));
    L1Bracket prev = l1_norm(G, 1e-2);
    for (double gap : {1e-4, 1e-6, 1e-8}) {
      SCOPED_TRACE(testing::Message() << "trial " << trial << " gap " << gap);
      const L1Bracket r = l1_norm(G, gap);
      EXPECT_TRUE(r.converged);
      EXPECT_LE(r.upper - r.lower, gap * r.lower);
      EXPECT_GE(r.lower, prev.lower);
      EXPECT_LE(r.upper, prev.upper);
      prev = r;
    }
  }
}

TEST(L1Norm, BoundsFrequencyResponseRowSums) {
  // |G_ij(jw)| = |int g_ij e^{-jwt} dt + D_ij| <= ||g_ij||_1 + |D_ij|, so every row sum of
  // |G(jw)| (in particular the DC gain, w = 0) is a lower bound on the row's L1 norm.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 4; ++trial) {
    const int n = 5 + trial;
    const StateSpace G = make_state_space(random_stable(n, rng, 0.3, 30.0, 0.02, 0.9, trial % 2 == 1),
                                          gaussian(n, 2, rng), gaussian(3, n, rng), gaussian(3, 2, rng));
    const auto r = l1_norm(G, 1e-6);
    EXPECT_TRUE(r.converged);
    for (double w : {0.0, 0.1, 1.0, 3.0, 10.0, 100.0}) {
      const Eigen::MatrixXcd F = freqresp(G, w);
      for (int i = 0; i < 3; ++i) {
        // evaluate() solves (jw - A) X = B: relative error ~ n eps cond; 1e-10 is generous.
        EXPECT_LE(F.row(i).cwiseAbs().sum(), r.row_upper[static_cast<std::size_t>(i)] * (1 + 1e-10))
            << "trial " << trial << " w " << w;
      }
    }
  }
}

// The benchmark case: 12 states (six modes, wn in [1, 10] rad/s, zeta in [0.05, 0.7],
// non-normal modal basis), 4 outputs, 9 inputs, rel_gap 1e-6.
TEST(L1Norm, Benchmark12States4x9) {
  std::mt19937 rng(12);
  const StateSpace G = make_state_space(random_stable(12, rng, 1.0, 10.0, 0.05, 0.7, false),
                                        gaussian(12, 9, rng), gaussian(4, 12, rng), MatrixXd::Zero(4, 9));
  L1Bracket r{};
  const int reps = 5;
  std::vector<double> ms;
  for (int k = 0; k < reps; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    r = l1_norm(G, 1e-6);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.upper - r.lower, 1e-6 * r.lower);
  RecordProperty("median_ms", std::to_string(ms[reps / 2]));
  std::printf("l1_norm 12x4x9: %.3f ms median, [%.9g, %.9g], horizon %.1f s, %ld steps\n", ms[reps / 2],
              r.lower, r.upper, r.horizon, r.steps);
}

}  // namespace
}  // namespace amcgen
