#include "amcgen/numerics/lyapunov.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "amcgen/numerics/lyapunov_kron.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;


MatrixXd random_matrix(int n, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  MatrixXd M(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) M(i, j) = normal(rng);
  return M;
}

MatrixXd random_orthogonal(int n, std::mt19937& rng) {
  return Eigen::HouseholderQR<MatrixXd>(random_matrix(n, rng)).householderQ() * MatrixXd::Identity(n, n);
}

MatrixXd rotation_block(double sigma, double omega) {
  MatrixXd B(2, 2);
  B << sigma, omega, -omega, sigma;
  return B;
}

MatrixXd block_diagonal(const MatrixXd& A, const MatrixXd& B) {
  MatrixXd M = MatrixXd::Zero(A.rows() + B.rows(), A.cols() + B.cols());
  M.topLeftCorner(A.rows(), A.cols()) = A;
  M.bottomRightCorner(B.rows(), B.cols()) = B;
  return M;
}

template <typename F>
std::string thrown_message(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Residual bound, used throughout: residual <= kResidualC * n * eps. Bartels-Stewart
// is normwise backward stable with an O(n eps) residual (Higham, "Accuracy and
// Stability of Numerical Algorithms", 2nd ed., sec. 16.2, for the Sylvester
// equation); here the two orthogonal transformations U^T Q U and U Y U^T each
// contribute ~ n eps, and merely evaluating the residual of the exactly rounded
// solution costs up to ~ (n + 2) eps. Measured over 15000 seeded random cases with
// n <= 5: max 3.4 n eps (discrete, n = 3), typically below n eps; so c = 4.
constexpr double kResidualC = 4.0;

// Forward-error tolerance for X against an exact (or independently computed)
// solution: X_hat - X = L^-1(R) with R the residual matrix, so
// ||dX||_F <= ||L^-1||_F ||R||_F. With N = n^2 entries, ||L^-1||_F <= n ||L^-1||_1,
// and Hager's estimate undershoots ||L^-1||_1 by at most a factor 3 in practice;
// ||R||_F <= kResidualC n eps (2 ||A||_F ||X||_F + ||Q||_F) with the bracket
// <= ||L||_1 ||X||_F up to the norm conversion. Together:
// 3 n * kResidualC n eps * condition * ||X||_F. (Measured: the error is below
// 4 eps condition ||X||_F for n <= 20.)
double forward_tolerance(const LyapunovResult& r) {
  const double n = static_cast<double>(r.X.rows());
  return 3.0 * kResidualC * n * n * kEps * r.condition * r.X.norm();
}

bool is_exactly_symmetric(const MatrixXd& X) { return (X.array() == X.transpose().array()).all(); }

// --- Public examples and closed forms -------------------------------------

TEST(ContinuousLyapunov, MatlabLyapDocumentationExample) {
  // MATLAB: X = lyap(A, Q) solves A X + X A^T + Q = 0; with A = [1 2; -3 -4],
  // Q = [3 1; 1 1] its documentation shows X = [6.1667 -3.8333; -3.8333 3.0000].
  // Ours solves A'^T X + X A' = -Q, so A' = A^T. By hand (X = [x y; y z]):
  //   2x + 4y + 3 = 0,  -3x - 3y + 2z + 1 = 0,  -6y - 8z + 1 = 0
  //   => y = -23/6, x = 37/6, z = 3.
  MatrixXd A(2, 2), Q(2, 2), X_exact(2, 2);
  A << 1, 2, -3, -4;
  Q << 3, 1, 1, 1;
  X_exact << 37.0 / 6, -23.0 / 6, -23.0 / 6, 3.0;
  const LyapunovResult r = solve_continuous_lyapunov(A.transpose(), Q);
  EXPECT_LE((r.X - X_exact).norm(), forward_tolerance(r));
  EXPECT_LE(r.residual, kResidualC * 2 * kEps);
  EXPECT_TRUE(is_exactly_symmetric(r.X));
  // The MATLAB form itself, A X + X A^T + Q, vanishes to rounding.
  EXPECT_LE((A * r.X + r.X * A.transpose() + Q).norm(), 16 * kEps * A.norm() * r.X.norm());
  // The Kronecker cross-check gives the same closed form.
  EXPECT_LE((solve_continuous_lyapunov_kron(A.transpose(), Q) - X_exact).norm(), forward_tolerance(r));
}

TEST(ContinuousLyapunov, DiagonalClosedForm) {
  // A = diag(a): X_ij = -Q_ij / (a_i + a_j) for any symmetric Q; A need not be stable.
  VectorXd a(4);
  a << -1.0, -0.25, 3.0, -7.5;
  MatrixXd Q(4, 4);
  Q << 2, 1, 0, -1,  //
      1, 3, 0.5, 0,  //
      0, 0.5, 1, 2,  //
      -1, 0, 2, 4;
  MatrixXd X_exact(4, 4);
  double gmin = std::numeric_limits<double>::infinity(), gmax = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      X_exact(i, j) = -Q(i, j) / (a(i) + a(j));
      gmin = std::min(gmin, std::abs(a(i) + a(j)));
      gmax = std::max(gmax, std::abs(a(i) + a(j)));
    }
  const LyapunovResult r = solve_continuous_lyapunov(a.asDiagonal(), Q);
  EXPECT_LE((r.X - X_exact).norm(), forward_tolerance(r));
  EXPECT_TRUE(is_exactly_symmetric(r.X));
  // For diagonal A the operator is diagonal on the entries: ||L||_1 = max|a_i + a_j|,
  // ||L^-1||_1 = 1 / min|a_i + a_j|, and Hager's method finds the latter exactly.
  EXPECT_NEAR(r.sep_estimate, gmin, 4 * kEps * gmin);
  EXPECT_NEAR(r.condition, gmax / gmin, 8 * kEps * gmax / gmin);
}

TEST(ContinuousLyapunov, PositiveDefiniteExactlyWhenStable) {
  std::mt19937 rng(7);
  const int n = 6;
  const MatrixXd V = random_orthogonal(n, rng);
  VectorXd stable(n), mixed(n);
  stable << -1, -2, -0.5, -3, -0.1, -4;
  mixed << -1, -2, 0.5, -3, -0.1, -4;
  const MatrixXd I = MatrixXd::Identity(n, n);
  const MatrixXd X_stable = solve_continuous_lyapunov(V * stable.asDiagonal() * V.transpose(), I).X;
  const MatrixXd X_mixed = solve_continuous_lyapunov(V * mixed.asDiagonal() * V.transpose(), I).X;
  EXPECT_EQ(Eigen::LLT<MatrixXd>(X_stable).info(), Eigen::Success);
  // One unstable eigenvalue: still solvable, but X is indefinite (Lyapunov's theorem).
  Eigen::SelfAdjointEigenSolver<MatrixXd> eig(X_mixed);
  EXPECT_LT(eig.eigenvalues().minCoeff(), 0.0);
  EXPECT_GT(eig.eigenvalues().maxCoeff(), 0.0);
}

TEST(DiscreteLyapunov, ScalarClosedForm) {
  // a^2 x - x = -q  =>  x = q / (1 - a^2), also for |a| > 1.
  for (const double a : {0.0, 0.5, -0.9, 2.0, -3.0}) {
    const double q = 3.0;
    const LyapunovResult r = solve_discrete_lyapunov(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, q));
    const double x = q / (1.0 - a * a);
    // One multiplication and one division: a few ulps (forward_tolerance covers the
    // condition 1 + a^2 / |1 - a^2| of the scalar problem).
    EXPECT_NEAR(r.X(0, 0), x, forward_tolerance(r)) << "a = " << a;
    // n = 1: sep is |a^2 - 1| up to the few roundings of forming and inverting it.
    EXPECT_NEAR(r.sep_estimate, std::abs(1.0 - a * a), 4 * kEps * std::abs(1.0 - a * a)) << "a = " << a;
  }
}

TEST(DiscreteLyapunov, DiagonalClosedForm) {
  VectorXd a(4);
  a << 0.5, -0.9, 3.0, 0.1;
  MatrixXd Q(4, 4);
  Q << 2, 1, 0, -1,  //
      1, 3, 0.5, 0,  //
      0, 0.5, 1, 2,  //
      -1, 0, 2, 4;
  MatrixXd X_exact(4, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) X_exact(i, j) = Q(i, j) / (1.0 - a(i) * a(j));
  const LyapunovResult r = solve_discrete_lyapunov(a.asDiagonal(), Q);
  EXPECT_LE((r.X - X_exact).norm(), forward_tolerance(r));
  EXPECT_TRUE(is_exactly_symmetric(r.X));
  EXPECT_LE(r.residual, kResidualC * 4 * kEps);
}

// --- Complex eigenvalues: 2x2 blocks of the real Schur form ---------------

TEST(ContinuousLyapunov, ComplexPairsClosedForm) {
  // A = sigma I + omega J (J skew) has A^T + A = 2 sigma I, so X = -I / (2 sigma)
  // solves A^T X + X A = -I; block-diagonal stacking and an orthogonal similarity
  // V A V^T (X -> V X V^T) keep that closed form while scrambling the Schur form.
  std::mt19937 rng(11);
  const MatrixXd A0 = block_diagonal(rotation_block(-0.3, 5.0), rotation_block(-2.0, 0.7));
  MatrixXd X0 = MatrixXd::Zero(4, 4);
  X0.diagonal() << 1 / 0.6, 1 / 0.6, 1 / 4.0, 1 / 4.0;
  const MatrixXd V = random_orthogonal(4, rng);
  const LyapunovResult r = solve_continuous_lyapunov(V * A0 * V.transpose(), MatrixXd::Identity(4, 4));
  EXPECT_LE((r.X - V * X0 * V.transpose()).norm(), forward_tolerance(r));
  EXPECT_LE(r.residual, kResidualC * 4 * kEps);
  EXPECT_TRUE(is_exactly_symmetric(r.X));
  // A is normal, so the Frobenius sep is min |lambda_i + lambda_j| = 0.6 (the pair
  // -0.3 +- 5i with its conjugate); the 1-norm estimate lies within [sep / n, 3 n sep]
  // (see LyapunovConditionEstimate below).
  EXPECT_GE(r.sep_estimate, 0.6 / 4);
  EXPECT_LE(r.sep_estimate, 3 * 4 * 0.6);
}

TEST(DiscreteLyapunov, ComplexPairsClosedForm) {
  // A = rho R(theta) with R a rotation: A^T A = rho^2 I, so X = I / (1 - rho^2).
  std::mt19937 rng(12);
  const MatrixXd A0 = block_diagonal(rotation_block(0.6, 0.6), rotation_block(-0.2, 1.4));
  const double rho1 = 0.72, rho2 = 2.0;  // rho^2 = 0.72 and 2.0: one pair outside the unit circle
  MatrixXd X0 = MatrixXd::Zero(4, 4);
  X0.diagonal() << 1 / (1 - rho1), 1 / (1 - rho1), 1 / (1 - rho2), 1 / (1 - rho2);
  const MatrixXd V = random_orthogonal(4, rng);
  const LyapunovResult r = solve_discrete_lyapunov(V * A0 * V.transpose(), MatrixXd::Identity(4, 4));
  EXPECT_LE((r.X - V * X0 * V.transpose()).norm(), forward_tolerance(r));
  EXPECT_LE(r.residual, kResidualC * 4 * kEps);
  EXPECT_TRUE(is_exactly_symmetric(r.X));
}

TEST(ContinuousLyapunov, MixedBlocksAgreeWithKronecker) {
  // Real eigenvalues and complex pairs coupled through an upper triangular part.
  std::mt19937 rng(13);
  MatrixXd T = MatrixXd::Zero(7, 7);
  T.block(0, 0, 2, 2) = rotation_block(-1.0, 2.0);
  T(2, 2) = -0.5;
  T.block(3, 3, 2, 2) = rotation_block(0.4, 3.0);  // unstable pair, still solvable
  T(5, 5) = -2.5;
  T(6, 6) = 1.5;
  for (int j = 0; j < 7; ++j)
    for (int i = 0; i < j; ++i)
      if (T(i, j) == 0.0) T(i, j) = std::uniform_real_distribution<double>(-1, 1)(rng);
  const MatrixXd V = random_orthogonal(7, rng);
  const MatrixXd A = V * T * V.transpose();
  const MatrixXd B = random_matrix(7, rng);
  const MatrixXd Q = B * B.transpose();
  const LyapunovResult rc = solve_continuous_lyapunov(A, Q);
  EXPECT_LE((rc.X - solve_continuous_lyapunov_kron(A, Q)).norm(), forward_tolerance(rc));
  EXPECT_LE(rc.residual, kResidualC * 7 * kEps);
  const MatrixXd Ad = A / 2.0;  // eigenvalue moduli up to ~1.6: solvable, not stable
  const LyapunovResult rd = solve_discrete_lyapunov(Ad, Q);
  EXPECT_LE((rd.X - solve_discrete_lyapunov_kron(Ad, Q)).norm(), forward_tolerance(rd));
  EXPECT_LE(rd.residual, kResidualC * 7 * kEps);
}

TEST(Lyapunov, ManyBlocksClosedForm) {
  // n = 130 spans several column panels of the triangular solver (48 columns each),
  // with 2x2 blocks falling on panel edges. A = V D V^T with D block diagonal of
  // sigma I + omega J blocks and real eigenvalues: X = V diag(-1 / (2 sigma)) V^T
  // (continuous) and, for D = rho R(theta) blocks, V diag(1 / (1 - rho^2)) V^T.
  std::mt19937 rng(51);
  std::uniform_real_distribution<double> uniform(0.2, 2.0), angle(0.1, 3.0);
  const int pairs = 50, reals = 30, n = 2 * pairs + reals;
  MatrixXd Dc = MatrixXd::Zero(n, n), Dd = MatrixXd::Zero(n, n);
  VectorXd xc(n), xd(n);
  for (int k = 0; k < pairs; ++k) {
    const double sigma = -uniform(rng), rho = uniform(rng) / 2.1, theta = angle(rng);
    Dc.block(2 * k, 2 * k, 2, 2) = rotation_block(sigma, 3.0 * uniform(rng));
    Dd.block(2 * k, 2 * k, 2, 2) = rotation_block(rho * std::cos(theta), rho * std::sin(theta));
    xc.segment(2 * k, 2).setConstant(-1.0 / (2.0 * sigma));
    xd.segment(2 * k, 2).setConstant(1.0 / (1.0 - rho * rho));
  }
  for (int i = 2 * pairs; i < n; ++i) {
    const double lc = -uniform(rng), ld = uniform(rng) - 1.1;  // |ld| <= 0.9
    Dc(i, i) = lc;
    Dd(i, i) = ld;
    xc(i) = -1.0 / (2.0 * lc);
    xd(i) = 1.0 / (1.0 - ld * ld);
  }
  const MatrixXd V = random_orthogonal(n, rng);
  const MatrixXd I = MatrixXd::Identity(n, n);
  const LyapunovResult rc = solve_continuous_lyapunov(V * Dc * V.transpose(), I);
  EXPECT_LE(rc.residual, kResidualC * n * kEps);
  EXPECT_LE((rc.X - V * xc.asDiagonal() * V.transpose()).norm(), forward_tolerance(rc));
  EXPECT_TRUE(is_exactly_symmetric(rc.X));
  const LyapunovResult rd = solve_discrete_lyapunov(V * Dd * V.transpose(), I);
  EXPECT_LE(rd.residual, kResidualC * n * kEps);
  EXPECT_LE((rd.X - V * xd.asDiagonal() * V.transpose()).norm(), forward_tolerance(rd));
  EXPECT_TRUE(is_exactly_symmetric(rd.X));
}

TEST(LyapunovKronecker, SparseCompanionMatrix) {
  // Companion form of (s + 1)(s + 2)(s + 3)(s + 4): zero diagonal entries and
  // mostly structural zeros, which the sparse Kronecker assembly must still place
  // (diagonal entries of K built from absent A_bb, A_cc). A / 30 is a stable
  // discrete system with the same pattern.
  MatrixXd A(4, 4);
  A << 0, 1, 0, 0,  //
      0, 0, 1, 0,   //
      0, 0, 0, 1,   //
      -24, -50, -35, -10;
  MatrixXd Q = MatrixXd::Identity(4, 4);
  Q(0, 3) = Q(3, 0) = 0.5;
  const LyapunovResult rc = solve_continuous_lyapunov(A, Q);
  EXPECT_LE((rc.X - solve_continuous_lyapunov_kron(A, Q)).norm(), forward_tolerance(rc));
  const LyapunovResult rd = solve_discrete_lyapunov(A / 30.0, Q);
  EXPECT_LE((rd.X - solve_discrete_lyapunov_kron(A / 30.0, Q)).norm(), forward_tolerance(rd));
}

// --- Hard cases ------------------------------------------------------------

TEST(ContinuousLyapunov, SmallSeparation) {
  // Symmetric A with eigenvalue -1e-6: the pair (-1e-6, -1e-6) gives
  // lambda_i + lambda_j = -2e-6, so sep = 2e-6 and X has an entry ~ 5e5.
  std::mt19937 rng(21);
  const int n = 5;
  VectorXd lambda(n);
  lambda << -1e-6, -1.0, -2.0, -0.5, -3.0;
  const MatrixXd V = random_orthogonal(n, rng);
  const MatrixXd A = V * lambda.asDiagonal() * V.transpose();
  VectorXd x(n);
  for (int i = 0; i < n; ++i) x(i) = -1.0 / (2.0 * lambda(i));
  const MatrixXd X_exact = V * x.asDiagonal() * V.transpose();
  const LyapunovResult r = solve_continuous_lyapunov(A, MatrixXd::Identity(n, n));
  EXPECT_LE(r.residual, kResidualC * n * kEps);  // backward stability does not depend on sep
  EXPECT_LE((r.X - X_exact).norm(), forward_tolerance(r));
  // The computed eigenvalues of symmetric A are off by at most ~n eps ||A||_2
  // (Weyl), so the computed sep by twice that; 10x margin for the Schur iteration.
  EXPECT_NEAR(r.sep_estimate, 2e-6, 2 * 10 * n * kEps * 3.0);
  EXPECT_GT(r.condition, 1e6);  // ||L||_1 >= 6, / 2e-6
  EXPECT_LE((solve_continuous_lyapunov_kron(A, MatrixXd::Identity(n, n)) - r.X).norm(),
            forward_tolerance(r));
}

TEST(DiscreteLyapunov, SmallSeparation) {
  // Eigenvalue 1 - 1e-7 of symmetric A: 1 - lambda^2 ~ 2e-7.
  std::mt19937 rng(22);
  const int n = 4;
  VectorXd lambda(n);
  lambda << 1 - 1e-7, 0.5, -0.3, 0.9;
  const MatrixXd V = random_orthogonal(n, rng);
  const MatrixXd A = V * lambda.asDiagonal() * V.transpose();
  VectorXd x(n);
  for (int i = 0; i < n; ++i) x(i) = 1.0 / (1.0 - lambda(i) * lambda(i));
  const LyapunovResult r = solve_discrete_lyapunov(A, MatrixXd::Identity(n, n));
  EXPECT_LE(r.residual, kResidualC * n * kEps);
  EXPECT_LE((r.X - V * x.asDiagonal() * V.transpose()).norm(), forward_tolerance(r));
  const double sep = 1.0 - lambda(0) * lambda(0);
  // d(1 - lambda^2) = 2 lambda d lambda, d lambda <= 10 n eps ||A||_2 as above.
  EXPECT_NEAR(r.sep_estimate, sep, 2 * 10 * n * kEps);
}

TEST(ContinuousLyapunov, NonNormalIllConditioned) {
  // Eigenvalues all -1 (lambda_i + lambda_j = -2), yet the strong coupling makes
  // the operator nearly singular: sep << min |lambda_i + lambda_j|.
  MatrixXd A(3, 3);
  A << -1, 100, 0,  //
      0, -1, 100,   //
      0, 0, -1;
  const MatrixXd Q = MatrixXd::Identity(3, 3);
  const LyapunovResult r = solve_continuous_lyapunov(A, Q);
  EXPECT_LT(r.sep_estimate, 1e-3);
  EXPECT_LE(r.residual, kResidualC * 3 * kEps);
  EXPECT_LE((r.X - solve_continuous_lyapunov_kron(A, Q)).norm(), forward_tolerance(r));
  EXPECT_EQ(Eigen::LLT<MatrixXd>(r.X).info(), Eigen::Success);  // stable A, Q > 0
}

// sep on the symmetric subspace in the Frobenius norm: the smallest singular value
// of the operator in the orthonormal basis {E_ii, (E_ij + E_ji) / sqrt 2}.
double symmetric_sep_frobenius(const MatrixXd& A, bool discrete) {
  const int n = static_cast<int>(A.rows());
  std::vector<MatrixXd> basis;
  for (int j = 0; j < n; ++j)
    for (int i = j; i < n; ++i) {
      MatrixXd E = MatrixXd::Zero(n, n);
      E(i, j) = E(j, i) = (i == j) ? 1.0 : 1.0 / std::sqrt(2.0);
      basis.push_back(E);
    }
  const int m = static_cast<int>(basis.size());
  MatrixXd M(m, m);
  for (int q = 0; q < m; ++q) {
    const MatrixXd& E = basis[static_cast<size_t>(q)];
    const MatrixXd LE = discrete ? MatrixXd(A.transpose() * E * A - E) : MatrixXd(A.transpose() * E + E * A);
    for (int p = 0; p < m; ++p) M(p, q) = (basis[static_cast<size_t>(p)].array() * LE.array()).sum();
  }
  return Eigen::JacobiSVD<MatrixXd>(M).singularValues().minCoeff();
}

TEST(LyapunovConditionEstimate, BracketsTheFrobeniusSeparation) {
  // With sigma the Frobenius sep on symmetric matrices and N = n^2 entries,
  // ||v||_F <= ||v||_1 <= n ||v||_F gives sigma / n <= 1 / ||L^-1||_1 <= n sigma.
  // Hager's estimate is a true lower bound on ||L^-1||_1, so sep_estimate >= sigma / n
  // always (up to rounding); it overestimates 1 / ||L^-1||_1 by at most a factor 3
  // in practice, so sep_estimate <= 3 n sigma.
  std::mt19937 rng(31);
  for (const int n : {2, 3, 4, 6}) {
    for (int trial = 0; trial < 4; ++trial) {
      MatrixXd A = random_matrix(n, rng);
      if (trial % 2 == 1) A.triangularView<Eigen::StrictlyUpper>() *= 30.0;  // non-normal
      const MatrixXd Ac = A - (std::sqrt(n) + 1.0) * MatrixXd::Identity(n, n);
      const MatrixXd Ad = A / (2.0 * std::sqrt(n) + (trial % 2 == 1 ? 30.0 * n : 0.0));
      const MatrixXd Q = MatrixXd::Identity(n, n);
      const double sc = symmetric_sep_frobenius(Ac, false);
      const double sd = symmetric_sep_frobenius(Ad, true);
      const LyapunovResult rc = solve_continuous_lyapunov(Ac, Q);
      const LyapunovResult rd = solve_discrete_lyapunov(Ad, Q);
      EXPECT_GE(rc.sep_estimate, sc / n * (1 - 1e-10)) << "n = " << n << " trial " << trial;
      EXPECT_LE(rc.sep_estimate, 3.0 * n * sc) << "n = " << n << " trial " << trial;
      EXPECT_GE(rd.sep_estimate, sd / n * (1 - 1e-10)) << "n = " << n << " trial " << trial;
      EXPECT_LE(rd.sep_estimate, 3.0 * n * sd) << "n = " << n << " trial " << trial;
      EXPECT_GE(rc.condition, 1.0);
      EXPECT_GE(rd.condition, 1.0);
    }
  }
}

// --- Rejections ------------------------------------------------------------

TEST(LyapunovRejects, SingularContinuous) {
  const MatrixXd I2 = MatrixXd::Identity(2, 2);
  MatrixXd saddle(2, 2), center(2, 2);
  saddle << 1, 5, 0, -1;         // lambda = 1, -1: 1 + (-1) = 0
  center << 0, 2, -2, 0;         // lambda = +-2i: 2i + (-2i) = 0
  for (const MatrixXd& A : {saddle, center, MatrixXd(MatrixXd::Zero(2, 2))}) {
    EXPECT_THROW(solve_continuous_lyapunov(A, I2), std::domain_error);
    EXPECT_THROW(solve_continuous_lyapunov_kron(A, I2), std::domain_error);
    const std::string msg = thrown_message([&] { solve_continuous_lyapunov(A, I2); });
    EXPECT_NE(msg.find("lambda_0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("lambda_i + lambda_j"), std::string::npos) << msg;
  }
  // Numerically singular: 1 + (-1 + 1e-17) rounds to a sum far below n eps ||A||.
  MatrixXd near(2, 2);
  near << 1, 0, 0, -1 + 1e-17;
  EXPECT_THROW(solve_continuous_lyapunov(near, I2), std::domain_error);
}

TEST(LyapunovRejects, SingularDiscrete) {
  const MatrixXd I2 = MatrixXd::Identity(2, 2);
  MatrixXd reciprocal(2, 2), rotation(2, 2);
  reciprocal << 2, 1, 0, 0.5;  // 2 * 0.5 = 1
  rotation << 0.6, 0.8, -0.8, 0.6;  // |lambda| = 1: lambda * conj(lambda) = 1
  for (const MatrixXd& A : {reciprocal, rotation, MatrixXd(I2), MatrixXd(-I2)}) {
    EXPECT_THROW(solve_discrete_lyapunov(A, I2), std::domain_error);
    EXPECT_THROW(solve_discrete_lyapunov_kron(A, I2), std::domain_error);
    const std::string msg = thrown_message([&] { solve_discrete_lyapunov(A, I2); });
    EXPECT_NE(msg.find("1 - lambda_i lambda_j"), std::string::npos) << msg;
  }
}

TEST(LyapunovRejects, AsymmetricQ) {
  MatrixXd A = -MatrixXd::Identity(2, 2), Q(2, 2);
  Q << 1, 2, 3, 4;
  EXPECT_THROW(solve_continuous_lyapunov(A, Q), std::invalid_argument);
  EXPECT_THROW(solve_discrete_lyapunov(A / 2, Q), std::invalid_argument);
  EXPECT_THROW(solve_continuous_lyapunov_kron(A, Q), std::invalid_argument);
  const std::string msg = thrown_message([&] { solve_continuous_lyapunov(A, Q); });
  EXPECT_NE(msg.find("not symmetric"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Q(1, 0) = 3"), std::string::npos) << msg;
  // Rounding-level asymmetry (as left by forming B B^T) is accepted.
  MatrixXd Qr(2, 2);
  Qr << 1, 0.5, 0.5 * (1 + 4 * kEps), 1;
  EXPECT_NO_THROW(solve_continuous_lyapunov(A, Qr));
}

TEST(LyapunovRejects, BadShapesAndValues) {
  const MatrixXd I2 = MatrixXd::Identity(2, 2);
  EXPECT_THROW(solve_continuous_lyapunov(MatrixXd::Ones(2, 3), I2), std::invalid_argument);
  EXPECT_THROW(solve_discrete_lyapunov(MatrixXd::Ones(3, 2), I2), std::invalid_argument);
  EXPECT_THROW(solve_continuous_lyapunov(-I2, MatrixXd::Identity(3, 3)), std::invalid_argument);
  EXPECT_THROW(solve_continuous_lyapunov_kron(MatrixXd::Ones(2, 3), I2), std::invalid_argument);
  EXPECT_THROW(solve_discrete_lyapunov_kron(-I2, MatrixXd::Identity(3, 3)), std::invalid_argument);
  MatrixXd bad = -I2;
  bad(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solve_continuous_lyapunov(bad, I2), std::invalid_argument);
  EXPECT_THROW(solve_discrete_lyapunov(0.5 * I2, bad), std::invalid_argument);
  const std::string msg = thrown_message([&] { solve_continuous_lyapunov(MatrixXd::Ones(2, 3), I2); });
  EXPECT_NE(msg.find("2x3"), std::string::npos) << msg;
  EXPECT_THROW(continuous_lyapunov_residual(-I2, I2, MatrixXd::Identity(3, 3)), std::invalid_argument);
  EXPECT_THROW(discrete_lyapunov_residual(MatrixXd::Ones(2, 3), I2, I2), std::invalid_argument);
}

TEST(Lyapunov, EmptySystem) {
  const LyapunovResult r = solve_continuous_lyapunov(MatrixXd(0, 0), MatrixXd(0, 0));
  EXPECT_EQ(r.X.rows(), 0);
  EXPECT_EQ(r.residual, 0.0);
  EXPECT_EQ(solve_discrete_lyapunov(MatrixXd(0, 0), MatrixXd(0, 0)).X.size(), 0);
  EXPECT_EQ(solve_discrete_lyapunov_kron(MatrixXd(0, 0), MatrixXd(0, 0)).size(), 0);
}

// --- The residual contract -------------------------------------------------

TEST(LyapunovResidual, ScalarByHand) {
  const auto s = [](double v) { return MatrixXd::Constant(1, 1, v); };
  // |2 a x + q| / (2 |a| |x| + |q|) with a = -1, q = 2, x = 2: |-4 + 2| / (4 + 2) = 1/3.
  EXPECT_NEAR(continuous_lyapunov_residual(s(-1), s(2), s(2)), 1.0 / 3, kEps);
  // |a^2 x - x + q| / (a^2 |x| + |x| + |q|), a = 0.5, q = 1, x = 1: 0.25 / 2.25 = 1/9.
  EXPECT_NEAR(discrete_lyapunov_residual(s(0.5), s(1), s(1)), 1.0 / 9, kEps);
  EXPECT_EQ(continuous_lyapunov_residual(s(0), s(0), s(0)), 0.0);
  // A nonsymmetric candidate is measured as given (A^T X + X A, not its symmetric part).
  MatrixXd A(2, 2), X(2, 2);
  A << 0, 1, 0, 0;
  X << 0, 1, 0, 0;
  // A^T X = [0 0; 0 1] and X A = 0: norm 1 over 2 ||A||_F ||X||_F = 2.
  EXPECT_NEAR(continuous_lyapunov_residual(A, MatrixXd::Zero(2, 2), X), 1.0 / 2.0, kEps);
}

TEST(LyapunovResidual, ReportedResidualMatchesPublicFunction) {
  std::mt19937 rng(41);
  const int n = 8;
  const MatrixXd A = random_matrix(n, rng) - 4.0 * MatrixXd::Identity(n, n);
  const MatrixXd B = random_matrix(n, rng);
  const MatrixXd Q = B * B.transpose();
  const LyapunovResult rc = solve_continuous_lyapunov(A, Q);
  // Two evaluations of the same rounded quantity: they differ by the rounding of the
  // residual itself, ~ n eps relative to the denominator.
  EXPECT_NEAR(rc.residual, continuous_lyapunov_residual(A, Q, rc.X), 4 * n * kEps);
  const LyapunovResult rd = solve_discrete_lyapunov(A / 8.0, Q);
  EXPECT_NEAR(rd.residual, discrete_lyapunov_residual(A / 8.0, Q, rd.X), 4 * n * kEps);
}

// --- Seeded random properties ---------------------------------------------

class LyapunovRandom : public ::testing::TestWithParam<int> {};

TEST_P(LyapunovRandom, ContinuousStable) {
  const int n = GetParam();
  std::mt19937 rng(1000 + static_cast<unsigned>(n));
  for (int trial = 0; trial < 3; ++trial) {
    // Circular law: the spectrum of an n x n standard normal matrix lies in a disc of
    // radius ~ sqrt(n); shifting by sqrt(n) + 1 makes A stable.
    const MatrixXd A = random_matrix(n, rng) - (std::sqrt(n) + 1.0) * MatrixXd::Identity(n, n);
    const MatrixXd B = random_matrix(n, rng);
    const MatrixXd Q = B * B.transpose() + MatrixXd::Identity(n, n);
    const LyapunovResult r = solve_continuous_lyapunov(A, Q);
    EXPECT_LE(r.residual, kResidualC * n * kEps) << "n = " << n;
    EXPECT_TRUE(is_exactly_symmetric(r.X));
    EXPECT_EQ(Eigen::LLT<MatrixXd>(r.X).info(), Eigen::Success) << "stable A, Q > 0 => X > 0";
    if (n <= 20) {
      EXPECT_LE((r.X - solve_continuous_lyapunov_kron(A, Q)).norm(), forward_tolerance(r)) << "n = " << n;
    }
  }
}

TEST_P(LyapunovRandom, ContinuousUnstableSolvable) {
  const int n = GetParam();
  std::mt19937 rng(2000 + static_cast<unsigned>(n));
  // Unshifted: eigenvalues on both sides of the imaginary axis; the seeds give no
  // pair with lambda_i + lambda_j near 0 (the solver would reject it).
  const MatrixXd A = random_matrix(n, rng) + 0.1 * MatrixXd::Identity(n, n);
  const MatrixXd B = random_matrix(n, rng);
  const MatrixXd Q = B + B.transpose();
  const LyapunovResult r = solve_continuous_lyapunov(A, Q);
  EXPECT_LE(r.residual, kResidualC * n * kEps) << "n = " << n;
  EXPECT_TRUE(is_exactly_symmetric(r.X));
  if (n <= 20) {
    EXPECT_LE((r.X - solve_continuous_lyapunov_kron(A, Q)).norm(), forward_tolerance(r)) << "n = " << n;
  }
}

TEST_P(LyapunovRandom, DiscreteStable) {
  const int n = GetParam();
  std::mt19937 rng(3000 + static_cast<unsigned>(n));
  for (int trial = 0; trial < 3; ++trial) {
    // Spectral radius ~ sqrt(n) / (1.5 sqrt(n) + 0.5) < 1.
    const MatrixXd A = random_matrix(n, rng) / (1.5 * std::sqrt(n) + 0.5);
    const MatrixXd B = random_matrix(n, rng);
    const MatrixXd Q = B * B.transpose() + MatrixXd::Identity(n, n);
    const LyapunovResult r = solve_discrete_lyapunov(A, Q);
    EXPECT_LE(r.residual, kResidualC * n * kEps) << "n = " << n;
    EXPECT_TRUE(is_exactly_symmetric(r.X));
    EXPECT_EQ(Eigen::LLT<MatrixXd>(r.X).info(), Eigen::Success) << "stable A, Q > 0 => X > 0";
    if (n <= 20) {
      EXPECT_LE((r.X - solve_discrete_lyapunov_kron(A, Q)).norm(), forward_tolerance(r)) << "n = " << n;
    }
  }
}

TEST_P(LyapunovRandom, DiscreteUnstableSolvable) {
  const int n = GetParam();
  std::mt19937 rng(4000 + static_cast<unsigned>(n));
  const MatrixXd A = random_matrix(n, rng) / std::sqrt(n) * 1.3;  // moduli both sides of 1
  const MatrixXd B = random_matrix(n, rng);
  const MatrixXd Q = B + B.transpose();
  const LyapunovResult r = solve_discrete_lyapunov(A, Q);
  EXPECT_LE(r.residual, kResidualC * n * kEps) << "n = " << n;
  EXPECT_TRUE(is_exactly_symmetric(r.X));
  if (n <= 20) {
    EXPECT_LE((r.X - solve_discrete_lyapunov_kron(A, Q)).norm(), forward_tolerance(r)) << "n = " << n;
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, LyapunovRandom, ::testing::Values(1, 2, 3, 5, 9, 20, 50));

}  // namespace
}  // namespace amcgen
