#include "amcgen/numerics/riccati.h"

#include "paper_hover_model.h"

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
using Eigen::VectorXd;


MatrixXd normal_matrix(std::mt19937& gen, int rows, int cols, double scale = 1.0) {
  std::normal_distribution<double> nd(0.0, scale);
  MatrixXd M(rows, cols);
  for (int i = 0; i < rows; ++i)
    for (int j = 0; j < cols; ++j) M(i, j) = nd(gen);
  return M;
}

// Independent oracle for A^T P + P A = -F: the Kronecker form
// (I (x) A^T + A^T (x) I) vec(P) = -vec(F) with dense LU (n^2 x n^2, fine for n <= 20).
struct KronLyap {
  MatrixXd P;
  double rcond;  ///< of the Kronecker matrix (1-norm estimate)
};
KronLyap kron_lyapunov_solve(const MatrixXd& A, const MatrixXd& F) {
  const int n = static_cast<int>(A.rows());
  MatrixXd L = MatrixXd::Zero(n * n, n * n);
  const MatrixXd At = A.transpose();
  for (int j = 0; j < n; ++j) {
    L.block(j * n, j * n, n, n) += At;                                            // I (x) A^T
    for (int i = 0; i < n; ++i) L.block(i * n, j * n, n, n).diagonal().array() += At(i, j);  // A^T (x) I
  }
  const Eigen::PartialPivLU<MatrixXd> lu(L);
  const VectorXd p = lu.solve(-Eigen::Map<const VectorXd>(F.data(), n * n));
  return {Eigen::Map<const MatrixXd>(p.data(), n, n), lu.rcond()};
}

// Cost matrix of the stabilising feedback u = -K x: J(x0) = x0^T P x0 with
// Acl^T P + P Acl = -(Q - N K - K^T N^T + K^T R K), Acl = A - B K.
KronLyap closed_loop_cost(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                          const MatrixXd& R, const MatrixXd& N, const MatrixXd& K) {
  const MatrixXd W = Q - N * K - K.transpose() * N.transpose() + K.transpose() * R * K;
  return kron_lyapunov_solve(A - B * K, 0.5 * (W + W.transpose()));
}

double spectral_abscissa(const MatrixXd& A) { return A.eigenvalues().real().maxCoeff(); }

// Recomputes CareResult::residual from its definition (N = 0), to check the reported
// one, with the rounding bound of this naive evaluation (relative to the denominator):
// n eps (2 ||A|| ||X|| + ||X||^2 ||G|| + ||Q||) / den.
struct Residual {
  double value, rounding;
};
Residual normalised_residual(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                             const MatrixXd& R, const MatrixXd& X) {
  const MatrixXd G = B * R.llt().solve(B.transpose());
  const MatrixXd XGX = X * G * X;
  const MatrixXd res = A.transpose() * X + X * A - XGX + Q;
  const double den = Q.norm() + 2 * A.norm() * X.norm() + XGX.norm();
  const double n = static_cast<double>(A.rows());
  return {res.norm() / den,
          n * kEps * (2 * A.norm() * X.norm() + X.squaredNorm() * G.norm() + Q.norm()) / den};
}

// Stabilisable random system: Gaussian A scaled to spectral radius ~1 (about half the
// modes unstable), Gaussian B (controllable with probability one), Q and R positive
// definite.
struct Problem {
  MatrixXd A, B, Q, R;
};
Problem random_problem(std::mt19937& gen, int n, int m) {
  Problem p;
  p.A = normal_matrix(gen, n, n, 1.0 / std::sqrt(static_cast<double>(n)));
  p.B = normal_matrix(gen, n, m);
  const MatrixXd M = normal_matrix(gen, n, n);
  p.Q = M * M.transpose() / n + 0.1 * MatrixXd::Identity(n, n);
  const MatrixXd L = normal_matrix(gen, m, m);
  p.R = L * L.transpose() + MatrixXd::Identity(m, m);
  p.Q = 0.5 * (p.Q + p.Q.transpose());
  p.R = 0.5 * (p.R + p.R.transpose());
  return p;
}

// The normalised residual is a backward error: every term of the equation is formed
// with O(n) roundings relative to the denominator's terms, so a backward-stable
// solver reaches c n eps. Newton-refined results measure below 0.15 n eps on the
// random systems here; c = 2 leaves an order of magnitude.
double residual_tol(int n) { return 2.0 * n * kEps; }

TEST(SolveCare, ScalarClosedForm) {
  // 2 a x - b^2 x^2 / r + q = 0, stabilising root x = (a r + sqrt(a^2 r^2 + b^2 q r)) / b^2,
  // evaluated as q r / (sqrt(a^2 r^2 + b^2 q r) - a r) for a < 0 to avoid cancellation.
  struct Case {
    double a, b, q, r;
  };
  for (const Case& c : {Case{1, 1, 1, 1}, Case{-2, 0.5, 3, 0.1}, Case{0, 2, 1, 4},
                        Case{5, 1e-2, 1, 1}, Case{-1e3, 1, 1e-3, 1}, Case{0.3, 7, 0, 2}}) {
    const double disc = std::sqrt(c.a * c.a * c.r * c.r + c.b * c.b * c.q * c.r);
    const double x = c.a >= 0 ? (c.a * c.r + disc) / (c.b * c.b) : c.q * c.r / (disc - c.a * c.r);
    const CareResult res = solve_care(MatrixXd::Constant(1, 1, c.a), MatrixXd::Constant(1, 1, c.b),
                                      MatrixXd::Constant(1, 1, c.q), MatrixXd::Constant(1, 1, c.r));
    // Scalar CARE: the root is simple with derivative 2 disc / r, and the refined X
    // has residual ~eps, so the forward error is a few eps relative (Q = 0 with
    // a > 0 gives x = 2 a r / b^2 > 0, the stabilising root, not 0).
    EXPECT_NEAR(res.X(0, 0), x, 16 * kEps * std::abs(x))
        << "a = " << c.a << " b = " << c.b << " q = " << c.q << " r = " << c.r;
    EXPECT_LE(res.residual, residual_tol(1));
    EXPECT_LT(c.a - c.b * c.b / c.r * res.X(0, 0), 0.0);
  }
}

TEST(Lqr, DoubleIntegratorClosedForm) {
  // x'' = u, Q = I, R = 1: X = [sqrt3 1; 1 sqrt3], K = [1 sqrt3], closed-loop
  // s^2 + sqrt3 s + 1 with poles -sqrt3/2 +- j/2.
  MatrixXd A(2, 2);
  A << 0, 1, 0, 0;
  const MatrixXd B = (MatrixXd(2, 1) << 0, 1).finished();
  const double s3 = std::sqrt(3.0);
  const LqrResult r = lqr(A, B, MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
  MatrixXd X(2, 2);
  X << s3, 1, 1, s3;
  // Well conditioned (closed-loop poles at |s| = 1): 16 eps ||X|| forward error.
  EXPECT_LE((r.X - X).norm(), 16 * kEps * X.norm());
  EXPECT_NEAR(r.K(0, 0), 1.0, 16 * kEps);
  EXPECT_NEAR(r.K(0, 1), s3, 16 * kEps);
  ASSERT_EQ(r.closed_loop_poles.size(), 2);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(r.closed_loop_poles(i).real(), -s3 / 2, 64 * kEps);
    EXPECT_NEAR(std::abs(r.closed_loop_poles(i).imag()), 0.5, 64 * kEps);
  }
  EXPECT_LE(r.residual, residual_tol(2));
  EXPECT_EQ(r.X, r.X.transpose());
}

TEST(Lqr, DoubleIntegratorBadlyScaledWeights) {
  // Q = diag(1, 0), R = r: X = [x2 x3 / r, x2; x2, x3], x2 = sqrt(r), x3 = sqrt(2) r^{3/4},
  // K = [r^{-1/2}, sqrt(2) r^{-1/4}]. r from 1e-8 to 1e8 spreads the entries of X over
  // 12 orders of magnitude and the closed-loop bandwidth r^{-1/4} over 4.
  MatrixXd A(2, 2);
  A << 0, 1, 0, 0;
  const MatrixXd B = (MatrixXd(2, 1) << 0, 1).finished();
  MatrixXd Q = MatrixXd::Zero(2, 2);
  Q(0, 0) = 1.0;
  for (double r : {1e-8, 1e-4, 1.0, 1e4, 1e8}) {
    const LqrResult res = lqr(A, B, Q, MatrixXd::Constant(1, 1, r));
    const double x2 = std::sqrt(r), x3 = std::sqrt(2.0) * std::pow(r, 0.75);
    // Entrywise relative accuracy: the equation decouples into three scalar
    // equations (x2^2 = r, x3^2 = 2 r x2, x1 = x2 x3 / r), each well conditioned in
    // relative terms, so a solver that is accurate only normwise would lose the
    // small entries (||X|| spans 12 decades over r). The sign function is normwise;
    // Newton refinement restores relative accuracy (measured <= 1.2 eps): 16 eps.
    const double tol = 16 * kEps;
    EXPECT_NEAR(res.X(0, 1), x2, tol * x2) << "r = " << r;
    EXPECT_NEAR(res.X(1, 1), x3, tol * x3) << "r = " << r;
    EXPECT_NEAR(res.X(0, 0), x2 * x3 / r, tol * x2 * x3 / r) << "r = " << r;
    EXPECT_NEAR(res.K(0, 0), 1 / std::sqrt(r), tol / std::sqrt(r)) << "r = " << r;
    EXPECT_NEAR(res.K(0, 1), std::sqrt(2.0) * std::pow(r, -0.25), tol * std::pow(r, -0.25))
        << "r = " << r;
    EXPECT_LE(res.residual, residual_tol(2)) << "r = " << r;
  }
}

TEST(SolveCare, LightlyWeightedOscillatorNearImaginaryAxis) {
  // Undamped oscillator A = [0 1; -1 0], B = [0; 1], Q = delta I, R = 1. Closed form:
  // x2 = sqrt(1 + delta) - 1 = delta / (1 + sqrt(1 + delta)), x3 = sqrt(2 x2 + delta),
  // x1 = x3 (1 + x2). As delta -> 0 the Hamiltonian's eigenvalues approach +-j
  // (closed-loop damping ~ sqrt(delta / 2)), the hard regime for the sign function.
  MatrixXd A(2, 2);
  A << 0, 1, -1, 0;
  const MatrixXd B = (MatrixXd(2, 1) << 0, 1).finished();
  for (double delta : {1e-2, 1e-6, 1e-10}) {
    const LqrResult r = lqr(A, B, delta * MatrixXd::Identity(2, 2), MatrixXd::Identity(1, 1));
    const double x2 = delta / (1 + std::sqrt(1 + delta));
    const double x3 = std::sqrt(2 * x2 + delta), x1 = x3 * (1 + x2);
    // Each entry again solves a scalar equation with a simple root, relatively well
    // conditioned; the refined X reaches a few eps relative (16 eps), even for the
    // entry x2 ~ delta / 2, which is 1e-5 of ||X|| at delta = 1e-10.
    EXPECT_NEAR(r.X(0, 0), x1, 16 * kEps * x1) << "delta = " << delta;
    EXPECT_NEAR(r.X(0, 1), x2, 16 * kEps * x2) << "delta = " << delta;
    EXPECT_NEAR(r.X(1, 1), x3, 16 * kEps * x3) << "delta = " << delta;
    EXPECT_LT(r.closed_loop_poles.real().maxCoeff(), 0.0);
    EXPECT_LE(r.residual, residual_tol(2));
  }
}

TEST(Lqr, OptimalCostMatchesClosedLoopIntegralAndIsMinimal) {
  // x0^T X x0 must equal the cost integral of the closed-loop trajectory, which is
  // x0^T P x0 with P from a Lyapunov equation (solved here independently by the
  // Kronecker form), for every x0: so X = P. And any other stabilising gain costs
  // more: P(K + dK) - X is positive semidefinite, with trace growing like |dK|^2.
  std::mt19937 gen(1234);
  for (bool with_cross : {false, true}) {
    const int n = 5, m = 2;
    Problem p = random_problem(gen, n, m);
    MatrixXd N = MatrixXd::Zero(n, m);
    if (with_cross) {
      // Keep [Q N; N^T R] >= 0 so the cost is a genuine quadratic cost.
      N = 0.5 * normal_matrix(gen, n, m);
      p.Q += N * p.R.llt().solve(N.transpose());
      p.Q = 0.5 * (p.Q + p.Q.transpose());
    }
    const LqrResult r = lqr(p.A, p.B, p.Q, p.R, N);
    ASSERT_LT(spectral_abscissa(p.A - p.B * r.K), 0.0);
    const KronLyap cost = closed_loop_cost(p.A, p.B, p.Q, p.R, N, r.K);
    // X - P = L^-1(Res(X)) + Kronecker rounding: both ~ n eps ||X|| cond(L), with
    // cond(L) = 1/rcond; factor 10 for the 1-norm estimate's slack.
    EXPECT_LE((r.X - cost.P).norm(), 10 * n * kEps / cost.rcond * r.X.norm())
        << "with N: " << with_cross;
    // Minimality: perturb K along random directions.
    for (int trial = 0; trial < 5; ++trial) {
      const MatrixXd dK = 1e-3 * normal_matrix(gen, m, n);
      const MatrixXd K2 = r.K + dK;
      ASSERT_LT(spectral_abscissa(p.A - p.B * K2), 0.0);
      const KronLyap other = closed_loop_cost(p.A, p.B, p.Q, p.R, N, K2);
      const MatrixXd gap = other.P - r.X;
      // First-order terms cancel at the optimum; the gap is O(|dK|^2) = O(1e-6) ||X||
      // and PSD; rounding is ~1e-13 ||X||.
      const double min_eig = Eigen::SelfAdjointEigenSolver<MatrixXd>(MatrixXd(0.5 * (gap + gap.transpose())))
                                 .eigenvalues()(0);
      EXPECT_GE(min_eig, -1e3 * n * kEps * r.X.norm()) << "trial " << trial;
      EXPECT_GT(gap.trace(), 1e-9 * r.X.norm()) << "trial " << trial;
    }
  }
}

TEST(SolveCare, SeededRandomStabilisableSystems) {
  std::mt19937 gen(20240611);
  for (int n : {2, 5, 9, 20}) {
    for (int rep = 0; rep < 3; ++rep) {
      const int m = 1 + n / 4;
      const Problem p = random_problem(gen, n, m);
      const CareResult c = solve_care(p.A, p.B, p.Q, p.R);
      const MatrixXd K = p.R.llt().solve(p.B.transpose() * c.X);
      EXPECT_LT(spectral_abscissa(p.A - p.B * K), 0.0) << "n = " << n;
      EXPECT_LE(c.residual, residual_tol(n)) << "n = " << n << " rep " << rep;
      // The reported residual is honest: recomputed from its definition, equal up to
      // the rounding of the naive evaluation (times 2 for the norm-bound slack).
      const Residual check = normalised_residual(p.A, p.B, p.Q, p.R, c.X);
      EXPECT_NEAR(c.residual, check.value, 2 * check.rounding) << "n = " << n;
      EXPECT_EQ(c.X, c.X.transpose());
      // Q > 0: X > 0 (X is a cost matrix with positive-definite state weight).
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(c.X).eigenvalues()(0), 0.0);
      // X against the independent cost oracle (as in the test above).
      const KronLyap cost = closed_loop_cost(p.A, p.B, p.Q, p.R, MatrixXd::Zero(n, m), K);
      EXPECT_LE((c.X - cost.P).norm(), 10 * n * kEps / cost.rcond * c.X.norm()) << "n = " << n;
    }
  }
}

TEST(Lqr, PaperHoverModel) {
  // Ducted-fan hover model, paper eq. (4)-(5) (paper_data.yaml hover_model): state
  // [u v w p q r phi theta psi], input [alt rol pit yaw].
  const MatrixXd A = test::hover_A(), B = test::hover_B();
  // The open loop is not stable (the psi integrator and the lateral modes), so the
  // test exercises genuine stabilisation.
  ASSERT_GE(spectral_abscissa(A), 0.0);
  const MatrixXd Q = MatrixXd::Identity(9, 9), R = MatrixXd::Identity(4, 4);
  const LqrResult r = lqr(A, B, Q, R);
  EXPECT_LT(r.closed_loop_poles.real().maxCoeff(), 0.0);
  EXPECT_LE(r.residual, residual_tol(9));
  const KronLyap cost = closed_loop_cost(A, B, Q, R, MatrixXd::Zero(9, 4), r.K);
  EXPECT_LE((r.X - cost.P).norm(), 10 * 9 * kEps / cost.rcond * r.X.norm());
  // Kalman's identity for R = I, N = 0: (I + L)^* (I + L) = I + Phi^* Q Phi with
  // L = K Phi, Phi = (j w I - A)^-1 B, so sigma_min(I + L(j w)) >= 1 at every w (the
  // loop is singular at w = 0: the psi integrator). The identity holds to the
  // residual of X (~eps); the resolvent solve and the SVD round at eps ||I + L||:
  // 64 eps (1 + ||L||). The margin shrinks with w (measured 6e-4 at 100 rad/s).
  for (double w : {0.1, 1.0, 10.0, 100.0}) {
    const std::complex<double> jw(0.0, w);
    const Eigen::MatrixXcd L =
        r.K.cast<std::complex<double>>() *
        (jw * Eigen::MatrixXcd::Identity(9, 9) - A.cast<std::complex<double>>())
            .partialPivLu()
            .solve(B.cast<std::complex<double>>());
    const Eigen::MatrixXcd T = Eigen::MatrixXcd::Identity(4, 4) + L;
    const double sigma_min = Eigen::JacobiSVD<Eigen::MatrixXcd>(T).singularValues()(3);
    EXPECT_GE(sigma_min, 1.0 - 64 * kEps * (1.0 + L.norm())) << "w = " << w;
  }
}

TEST(SolveCare, RejectsUnstabilisablePairs) {
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  const MatrixXd B = (MatrixXd(2, 1) << 0, 1).finished();
  // Unstable mode +1 that the input does not reach.
  MatrixXd A = MatrixXd::Zero(2, 2);
  A(0, 0) = 1.0;
  A(1, 1) = -1.0;
  try {
    solve_care(A, B, Q, R);
    ADD_FAILURE() << "expected domain_error";
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("not stabilisable"), std::string::npos) << e.what();
  }
  // Uncontrollable mode exactly on the imaginary axis (an integrator).
  A(0, 0) = 0.0;
  EXPECT_THROW(solve_care(A, B, Q, R), std::domain_error);
  // Uncontrollable but stable: fine (X exists and is stabilising).
  A(0, 0) = -2.0;
  EXPECT_NO_THROW(solve_care(A, B, Q, R));
  // Coupled: uncontrollable unstable mode that is not aligned with a coordinate.
  MatrixXd T(2, 2);
  T << 1, 2, -1, 1;
  MatrixXd A2(2, 2);
  A2 << 0.5, 0, 0, -1;
  EXPECT_THROW(solve_care(T * A2 * T.inverse(), T * B, Q, R), std::domain_error);
}

TEST(SolveCare, RejectsImaginaryAxisHamiltonian) {
  // Undamped oscillator with Q = 0: H has eigenvalues +-j twice, no stabilising X.
  MatrixXd A(2, 2);
  A << 0, 1, -1, 0;
  const MatrixXd B = (MatrixXd(2, 1) << 0, 1).finished();
  EXPECT_THROW(solve_care(A, B, MatrixXd::Zero(2, 2), MatrixXd::Identity(1, 1)),
               std::domain_error);
  // Double integrator with Q = 0: H nilpotent.
  A << 0, 1, 0, 0;
  EXPECT_THROW(solve_care(A, B, MatrixXd::Zero(2, 2), MatrixXd::Identity(1, 1)),
               std::domain_error);
  // Q weighting only the velocity leaves the position integrator unobservable at s = 0.
  MatrixXd Qv = MatrixXd::Zero(2, 2);
  Qv(1, 1) = 1.0;
  EXPECT_THROW(solve_care(A, B, Qv, MatrixXd::Identity(1, 1)), std::domain_error);
}

TEST(SolveCare, RejectsBadInput) {
  const MatrixXd A = MatrixXd::Identity(2, 2), B = MatrixXd::Ones(2, 1);
  const MatrixXd Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  EXPECT_THROW(solve_care(MatrixXd::Ones(2, 3), B, Q, R), std::invalid_argument);
  EXPECT_THROW(solve_care(A, MatrixXd::Ones(3, 1), Q, R), std::invalid_argument);
  EXPECT_THROW(solve_care(A, B, MatrixXd::Identity(3, 3), R), std::invalid_argument);
  EXPECT_THROW(solve_care(A, B, Q, MatrixXd::Identity(2, 2)), std::invalid_argument);
  EXPECT_THROW(solve_care(A, B, Q, R, MatrixXd::Ones(2, 2)), std::invalid_argument);
  MatrixXd Qa = Q;
  Qa(0, 1) = 0.5;  // asymmetric
  EXPECT_THROW(solve_care(A, B, Qa, R), std::invalid_argument);
  EXPECT_THROW(solve_care(A, B, Q, MatrixXd::Zero(1, 1)), std::invalid_argument);
  EXPECT_THROW(solve_care(A, B, Q, -R), std::invalid_argument);
  MatrixXd R2(2, 2);
  R2 << 1, 2, 2, 1;  // symmetric indefinite
  EXPECT_THROW(solve_care(A, MatrixXd::Ones(2, 2), Q, R2), std::invalid_argument);
  MatrixXd An = A;
  An(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solve_care(An, B, Q, R), std::invalid_argument);
  EXPECT_THROW(lqr(A, B, Qa, R), std::invalid_argument);
}

TEST(SolveCare, RoundingLevelAsymmetryIsAccepted) {
  // Q = M^T M formed in floating point may be asymmetric in the last bit.
  std::mt19937 gen(5);
  const Problem p = random_problem(gen, 4, 2);
  MatrixXd Q = p.Q;
  Q(0, 1) *= 1 + 4 * kEps;
  const CareResult c = solve_care(p.A, p.B, Q, p.R);
  EXPECT_LE(c.residual, residual_tol(4));
}

TEST(SolveCare, EmptySystem) {
  const CareResult c = solve_care(MatrixXd(0, 0), MatrixXd(0, 1), MatrixXd(0, 0),
                                  MatrixXd::Identity(1, 1));
  EXPECT_EQ(c.X.size(), 0);
}

}  // namespace
}  // namespace amcgen
