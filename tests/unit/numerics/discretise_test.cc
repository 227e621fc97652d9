#include "amcgen/numerics/discretise.h"

#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;


double rel_err(const MatrixXd& X, const MatrixXd& exact) {
  return (X - exact).norm() / exact.norm();
}

MatrixXd random_matrix(std::mt19937& gen, int rows, int cols, double scale = 1.0) {
  std::normal_distribution<double> nd(0.0, scale);
  MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) M(i, j) = nd(gen);
  return M;
}

// Eigenvalues of `got` matched greedily to `want` (each used once): the largest
// distance of a matched pair. Poles here are well separated, so greedy is exact.
double pole_mismatch(const VectorXcd& got, const VectorXcd& want) {
  std::vector<bool> used(static_cast<size_t>(got.size()), false);
  double worst = 0.0;
  for (Eigen::Index i = 0; i < want.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Index arg = -1;
    for (Eigen::Index j = 0; j < got.size(); ++j) {
      if (used[static_cast<size_t>(j)]) continue;
      const double d = std::abs(got(j) - want(i));
      if (d < best) best = d, arg = j;
    }
    used[static_cast<size_t>(arg)] = true;
    worst = std::max(worst, best);
  }
  return worst;
}

double cond2(const MatrixXcd& M) {
  Eigen::JacobiSVD<MatrixXcd> svd(M);
  const auto& s = svd.singularValues();
  return s(0) / s(s.size() - 1);
}

// ---------------------------------------------------------------- expm

// With ||E|| <= u ||M|| backward error (Higham 2005), the relative forward error is
// at most cond_exp(M) u; for normal M, cond_exp(M) <= ||M||_2. Tolerances below are
// c * eps * max(1, ||M||) with a small c covering the O(n) rounding of the final
// solve and the squarings.

TEST(Expm, EmptyAndZero) {
  EXPECT_EQ(expm(MatrixXd(0, 0)).size(), 0);
  EXPECT_EQ(expm(MatrixXd::Zero(3, 3)), MatrixXd::Identity(3, 3));
}

TEST(Expm, Nilpotent) {
  // N^3 = 0, so e^N = I + N + N^2 / 2 exactly; ||N||_1 = 30 forces three squarings.
  MatrixXd N(3, 3);
  N << 0, 10, 5, 0, 0, 20, 0, 0, 0;
  const MatrixXd exact = MatrixXd::Identity(3, 3) + N + 0.5 * N * N;
  // Non-normal: cond_exp ~ ||N||^2 / ||e^N|| ~ ||N||; bound 16 eps ||N||_1.
  EXPECT_LE(rel_err(expm(N), exact), 16 * kEps * 30.0);
}

TEST(Expm, RotationGenerator) {
  // e^{[0 -w; w 0]} is the rotation by w; the matrix is normal, cond_exp = ||M|| = w.
  for (double w : {1e-3, 0.5, 1.0, 10.0, 100.0}) {
    MatrixXd M(2, 2);
    M << 0, -w, w, 0;
    MatrixXd R(2, 2);
    R << std::cos(w), -std::sin(w), std::sin(w), std::cos(w);
    EXPECT_LE(rel_err(expm(M), R), 8 * kEps * std::max(1.0, w)) << "w = " << w;
  }
}

TEST(Expm, DiagonalisableKnownEigenvectors) {
  // Moler & Van Loan's example: A = V diag(-1, -17) V^-1 with V = [1 3; 2 4].
  MatrixXd A(2, 2);
  A << -49, 24, -64, 31;
  MatrixXd V(2, 2);
  V << 1, 3, 2, 4;
  const MatrixXd exact =
      V * VectorXd((VectorXd(2) << std::exp(-1.0), std::exp(-17.0)).finished()).asDiagonal() *
      V.inverse();
  // First-order bound: backward error u ||A||_1 (||A||_1 = 113) amplified by the
  // eigenvector condition kappa(V) ~ 15 (measured error: 112 eps, bound 1700 eps).
  const double kappaV = cond2(V.cast<std::complex<double>>());
  EXPECT_LE(rel_err(expm(A), exact), kEps * 113.0 * kappaV);
}

TEST(Expm, BadlyScaledTriangular) {
  // [a b; 0 c] has e^ = [e^a, b e^c expm1(a - c)/(a - c); 0, e^c]; b = 1e8 makes
  // ||A||_1 ~ 1e8 while the spectrum is O(1).
  const double a = -1.0, c = -1.5, b = 1e8;
  MatrixXd A(2, 2);
  A << a, b, 0, c;
  MatrixXd exact(2, 2);
  exact << std::exp(a), b * std::exp(c) * std::expm1(a - c) / (a - c), 0, std::exp(c);
  const MatrixXd X = expm(A);
  // The diagonal and off-diagonal live at scales 1 and 1e8: check each entry
  // relative to itself. Higham's 2005 choice s = 25 (from ||A||_1) overscales and
  // loses ~1e-9 relative accuracy in every entry here (Eigen's MatrixFunctions
  // does); the Al-Mohy & Higham choice from ||A^k||^{1/k} needs s ~ 5, and each
  // of the few squarings of a triangular matrix with O(1) spectrum costs a few eps
  // per entry (measured <= 9 eps): bound 64 eps per entry.
  EXPECT_NEAR(X(0, 0), exact(0, 0), 64 * kEps * exact(0, 0));
  EXPECT_NEAR(X(1, 1), exact(1, 1), 64 * kEps * exact(1, 1));
  EXPECT_NEAR(X(0, 1), exact(0, 1), 64 * kEps * exact(0, 1));
  EXPECT_EQ(X(1, 0), 0.0);
}

TEST(Expm, DiagonalSimilarityIsRespected) {
  // e^{D A D^-1} = D e^A D^-1 with D = diag(1, 1e4, 1e-4): the scaled matrix has
  // ||.||_1 ~ 1e4 but the same spectrum. Compare in the balanced coordinates,
  // where the error bound is the normwise one scaled by the amplification of
  // the scaled matrix's norm: 16 eps ||D A D^-1||_1.
  std::mt19937 gen(7);
  const MatrixXd A = random_matrix(gen, 3, 3);
  const VectorXd d = (VectorXd(3) << 1.0, 1e4, 1e-4).finished();
  const MatrixXd As = d.asDiagonal() * A * d.cwiseInverse().asDiagonal();
  const MatrixXd back = d.cwiseInverse().asDiagonal() * expm(As) * d.asDiagonal();
  const double nrm = As.cwiseAbs().colwise().sum().maxCoeff();
  EXPECT_LE(rel_err(back, expm(A)), 16 * kEps * nrm);
}

TEST(Expm, MatchesEigenMatrixFunctionsOnRandomMatrices) {
  // Independent oracle: Eigen's unsupported MatrixExponential. Both have backward
  // error ~u ||M||; for random (mildly non-normal) M the relative difference is
  // then ~ n eps ||M||_1 (measured: below 2 eps ||M||_1); we allow 8 n eps max(1, ||M||_1).
  std::mt19937 gen(20240611);
  for (int n : {1, 2, 4, 7, 12}) {
    for (double scale : {1e-3, 0.1, 1.0, 5.0}) {
      const MatrixXd M = random_matrix(gen, n, n, scale);
      const MatrixXd oracle = M.exp();
      const double nrm = M.cwiseAbs().colwise().sum().maxCoeff();
      EXPECT_LE(rel_err(expm(M), oracle), 8 * n * kEps * std::max(1.0, nrm))
          << "n = " << n << ", scale = " << scale;
    }
  }
}

TEST(Expm, RejectsBadInput) {
  EXPECT_THROW(expm(MatrixXd::Zero(2, 3)), std::invalid_argument);
  MatrixXd M = MatrixXd::Identity(2, 2);
  M(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(expm(M), std::invalid_argument);
}

// ---------------------------------------------------------------- ZOH

TEST(C2dZoh, ScipyTestCase) {
  // scipy/signal/tests/test_cont2discrete.py::test_zoh: A = I, B = 0.5 [1; 1],
  // dt = 0.5; closed form Ad = e^0.5 I, Bd = (e^0.5 - 1) B (A = I commutes).
  MatrixXd C(3, 2);
  C << 0.75, 1.0, 1.0, 1.0, 1.0, 0.25;
  MatrixXd D(3, 1);
  D << 0.0, 0.0, -0.33;
  const StateSpace G =
      make_state_space(MatrixXd::Identity(2, 2), MatrixXd::Constant(2, 1, 0.5), C, D);
  const StateSpace Gd = c2d_zoh(G, 0.5);
  EXPECT_EQ(Gd.Ts, 0.5);
  const MatrixXd Ad = std::exp(0.5) * MatrixXd::Identity(2, 2);
  const MatrixXd Bd = MatrixXd::Constant(2, 1, 0.5 * std::expm1(0.5));
  // ||[A B; 0 0] Ts||_1 = 0.5: a single degree-7 Pade solve, error a few eps.
  EXPECT_LE((Gd.A - Ad).cwiseAbs().maxCoeff(), 4 * kEps * Ad.norm());
  EXPECT_LE((Gd.B - Bd).cwiseAbs().maxCoeff(), 4 * kEps * Ad.norm());
  // SciPy's printed truths, to their 15 digits.
  EXPECT_NEAR(Gd.A(0, 0), 1.648721270700128, 1e-15);
  EXPECT_NEAR(Gd.B(1, 0), 0.324360635350064, 1e-15);
  EXPECT_EQ(Gd.C, C);
  EXPECT_EQ(Gd.D, D);
}

TEST(C2dZoh, DoubleIntegrator) {
  // A = [0 1; 0 0], B = [0; 1]: Ad = [1 T; 0 1], Bd = [T^2/2; T].
  for (double T : {1e-3, 0.01, 0.5, 3.0, 40.0}) {
    MatrixXd A(2, 2);
    A << 0, 1, 0, 0;
    const StateSpace G = make_state_space(A, (MatrixXd(2, 1) << 0, 1).finished(),
                                          MatrixXd::Identity(2, 2), MatrixXd::Zero(2, 1));
    const StateSpace Gd = c2d_zoh(G, T);
    MatrixXd Ad(2, 2);
    Ad << 1, T, 0, 1;
    MatrixXd Bd(2, 1);
    Bd << T * T / 2, T;
    // The block matrix is nilpotent with norm ~T; the squarings keep each
    // entry within ~8 eps of its own magnitude.
    EXPECT_LE((Gd.A - Ad).cwiseAbs().maxCoeff(), 8 * kEps * Ad.cwiseAbs().maxCoeff()) << T;
    EXPECT_LE((Gd.B - Bd).cwiseAbs().maxCoeff(), 8 * kEps * Bd.cwiseAbs().maxCoeff()) << T;
  }
}

TEST(C2dZoh, PolesMapToExponentialAndBdMatchesIntegral) {
  std::mt19937 gen(42);
  for (int n : {1, 3, 6}) {
    // Shifted random A: stable, spectrum well separated from 0 so A^-1 exists.
    MatrixXd A = random_matrix(gen, n, n);
    A.diagonal().array() -= 3.0;
    const MatrixXd B = random_matrix(gen, n, 2);
    const StateSpace G = make_state_space(A, B, MatrixXd::Identity(n, n), MatrixXd::Zero(n, 2));
    const double T = 0.2;
    const StateSpace Gd = c2d_zoh(G, T);
    const VectorXcd lambda = A.eigenvalues();
    const VectorXcd want = (lambda * T).array().exp();
    // Eigenvalue perturbation: |dz| <= kappa(V) ||dAd||, ||dAd|| ~ 8 eps ||Ad||;
    // random Gaussian A has kappa(V) of order 10, so 1e3 eps covers it.
    EXPECT_LE(pole_mismatch(Gd.A.eigenvalues(), want), 1e3 * kEps) << "n = " << n;
    // Bd = A^-1 (Ad - I) B (the integral of e^{At}, valid for invertible A).
    const MatrixXd Bd = A.partialPivLu().solve((Gd.A - MatrixXd::Identity(n, n)) * B);
    // cond(A) ~ 10 here; 100 eps cond(A) bounds the solve's amplification.
    const double condA = cond2(A.cast<std::complex<double>>());
    EXPECT_LE((Gd.B - Bd).norm(), 100 * kEps * condA * Bd.norm()) << "n = " << n;
  }
}

TEST(C2dZoh, RejectsBadInput) {
  const StateSpace G = make_state_space(MatrixXd::Identity(1, 1), MatrixXd::Ones(1, 1),
                                        MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
  EXPECT_THROW(c2d_zoh(G, 0.0), std::invalid_argument);
  EXPECT_THROW(c2d_zoh(G, -0.1), std::invalid_argument);
  EXPECT_THROW(c2d_zoh(G, std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(c2d_zoh(G, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  const StateSpace Gd = c2d_zoh(G, 0.1);
  EXPECT_THROW(c2d_zoh(Gd, 0.1), std::invalid_argument);
}

TEST(C2dZoh, StaticGain) {
  const StateSpace G = static_gain(MatrixXd::Constant(2, 3, 1.5));
  const StateSpace Gd = c2d_zoh(G, 0.01);
  EXPECT_EQ(Gd.states(), 0);
  EXPECT_EQ(Gd.D, G.D);
  EXPECT_EQ(Gd.Ts, 0.01);
}

// ---------------------------------------------------------------- Tustin

// Lightly damped second-order plant w0^2/(s^2 + 2 zeta w0 s + w0^2) plus a second
// output, the kind of mode pre-warping is meant for.
StateSpace resonant(double w0, double zeta) {
  MatrixXd A(2, 2);
  A << 0, 1, -w0 * w0, -2 * zeta * w0;
  MatrixXd C(2, 2);
  C << w0 * w0, 0, 0.3, 1.0;
  MatrixXd D(2, 1);
  D << 0.0, 0.1;
  return make_state_space(A, (MatrixXd(2, 1) << 0, 1).finished(), C, D);
}

TEST(C2dTustin, ScalarClosedForm) {
  // 1/(s + a): M = 1/(alpha + a), Ad = (alpha - a)/(alpha + a), Bd = 2 M,
  // Cd = alpha M, Dd = M, alpha = 2/Ts.
  const double a = 3.0, Ts = 0.1, alpha = 2.0 / Ts;
  const StateSpace G = make_state_space(MatrixXd::Constant(1, 1, -a), MatrixXd::Ones(1, 1),
                                        MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
  const StateSpace Gd = c2d_tustin(G, Ts);
  const double M = 1.0 / (alpha + a);
  // Each entry is a couple of roundings of an O(1) quantity.
  EXPECT_NEAR(Gd.A(0, 0), (alpha - a) / (alpha + a), 4 * kEps);
  EXPECT_NEAR(Gd.B(0, 0), 2 * M, 4 * kEps);
  EXPECT_NEAR(Gd.C(0, 0), alpha * M, 4 * kEps);
  EXPECT_NEAR(Gd.D(0, 0), M, 4 * kEps);
  EXPECT_EQ(Gd.Ts, Ts);
}

TEST(C2dTustin, PrewarpMatchesFrequencyResponseAtOmegaP) {
  const double Ts = 0.01;  // Nyquist 314 rad/s
  for (double w0 : {5.0, 50.0, 200.0}) {
    const StateSpace G = resonant(w0, 0.05);
    const StateSpace Gd = c2d_tustin(G, Ts, w0);
    const MatrixXcd Hc = freqresp(G, w0);
    const MatrixXcd Hd = freqresp(Gd, w0);
    // Both sides are exact algebraically; rounding is amplified by the conditioning
    // of the two resolvent solves and of alpha I - A, each < 1e4 here (zeta = 0.05
    // puts |G| ~ 10 at resonance). Bound 8 eps (k_c + k_d + k_alpha) ||G(j w0)||.
    const std::complex<double> jw(0.0, w0);
    const MatrixXcd Ac = G.A.cast<std::complex<double>>();
    const MatrixXcd I = MatrixXcd::Identity(2, 2);
    const double alpha = w0 / std::tan(w0 * Ts / 2);
    const double kc = cond2(jw * I - Ac);
    const double kd = cond2(std::exp(jw * Ts) * I - Gd.A.cast<std::complex<double>>());
    const double ka = cond2(alpha * I - Ac);
    EXPECT_LE((Hc - Hd).norm(), 8 * kEps * (kc + kd + ka) * Hc.norm()) << "w0 = " << w0;
    // Without pre-warping the resonance is misplaced: a sanity check that the test
    // can fail (relative mismatch far above rounding when w0 Ts is not small).
    if (w0 * Ts > 0.4) {
      const MatrixXcd Hplain = freqresp(c2d_tustin(G, Ts), w0);
      EXPECT_GT((Hc - Hplain).norm(), 1e-2 * Hc.norm());
    }
  }
}

TEST(C2dTustin, DcGainPreserved) {
  std::mt19937 gen(3);
  for (int n : {1, 4, 8}) {
    MatrixXd A = random_matrix(gen, n, n);
    A.diagonal().array() -= 2.5;
    const StateSpace G = make_state_space(A, random_matrix(gen, n, 2), random_matrix(gen, 3, n),
                                          random_matrix(gen, 3, 2));
    for (double wp : {0.0, 30.0}) {
      const StateSpace Gd = c2d_tustin(G, 0.05, wp);
      const MatrixXcd dc = evaluate(G, 0.0);
      const MatrixXcd dcd = evaluate(Gd, 1.0);
      // z = 1 <-> s = 0 exactly; rounding amplified by cond(A) and cond(I - Ad) = O(cond(A)).
      const double kA = cond2(A.cast<std::complex<double>>());
      EXPECT_LE((dc - dcd).norm(), 32 * kEps * kA * (1.0 + dc.norm())) << n << " " << wp;
    }
  }
}

TEST(C2dTustin, PolesMapBilinearlyAndStabilityIsPreserved) {
  std::mt19937 gen(11);
  const double Ts = 0.02;
  for (int n : {2, 5, 9}) {
    MatrixXd A = random_matrix(gen, n, n, 3.0);
    A.diagonal().array() -= 1.0 + 3.0 * std::sqrt(static_cast<double>(n));
    const StateSpace G = make_state_space(A, random_matrix(gen, n, 1), random_matrix(gen, 1, n),
                                          MatrixXd::Zero(1, 1));
    ASSERT_TRUE(is_stable(G));
    const StateSpace Gd = c2d_tustin(G, Ts);
    EXPECT_TRUE(is_stable(Gd));
    const VectorXcd lambda = A.eigenvalues();
    const VectorXcd want = (1.0 + lambda.array() * (Ts / 2)) / (1.0 - lambda.array() * (Ts / 2));
    // |z| <= 1 and the map is a contraction near the unit circle here; eigenvalue
    // sensitivity kappa(V) ~ 10..100 for random A: 1e3 eps.
    EXPECT_LE(pole_mismatch(Gd.A.eigenvalues(), want), 1e3 * kEps) << "n = " << n;
  }
  // An unstable pole stays outside the unit circle.
  const StateSpace U = make_state_space(MatrixXd::Constant(1, 1, 0.7), MatrixXd::Ones(1, 1),
                                        MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
  EXPECT_FALSE(is_stable(c2d_tustin(U, Ts)));
}

TEST(C2dTustin, RejectsBadInput) {
  const StateSpace G = resonant(10.0, 0.1);
  const double Ts = 0.01;
  EXPECT_THROW(c2d_tustin(G, 0.0), std::invalid_argument);
  EXPECT_THROW(c2d_tustin(G, -Ts), std::invalid_argument);
  EXPECT_THROW(c2d_tustin(G, Ts, -1.0), std::invalid_argument);
  EXPECT_THROW(c2d_tustin(G, Ts, kPi / Ts), std::invalid_argument);       // at Nyquist
  EXPECT_THROW(c2d_tustin(G, Ts, 1.5 * kPi / Ts), std::invalid_argument);  // beyond
  EXPECT_NO_THROW(c2d_tustin(G, Ts, 0.99 * kPi / Ts));
  EXPECT_THROW(c2d_tustin(c2d_tustin(G, Ts), Ts), std::invalid_argument);
  // A pole at alpha = 2/Ts maps to z = infinity.
  const StateSpace S = make_state_space(MatrixXd::Constant(1, 1, 2.0 / Ts), MatrixXd::Ones(1, 1),
                                        MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
  EXPECT_THROW(c2d_tustin(S, Ts), std::domain_error);
}

}  // namespace
}  // namespace amcgen
