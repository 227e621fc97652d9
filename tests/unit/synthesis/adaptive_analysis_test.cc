#include "amcgen/synthesis/adaptive_analysis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "amcgen/numerics/discretise.h"
#include "amcgen/synthesis/adaptive_design.h"
#include "default_spec.h"

namespace amcgen {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A scalar case with everything by hand: eta' = -a eta + b u_ad + mu (closed inner loop, K = k),
// P = 1/(2a) (eq. (21)), c(s) = w/(s+w), H(s) = b/(s+a) so K_des = a/b, C F = w/(b(s+w)).
struct Scalar {
  double a = 2.0, b = 3.0, k = 0.5, w = 8.0, Gamma = 50.0, M = 1e12, eps_mu = 0.1, Ts = 0.01;
  AdaptiveLaw law() const {
    const StateSpace CK = transfer_function({w * a / b}, {1.0, w});
    const StateSpace CF = transfer_function({w / b}, {1.0, w});
    return make_adaptive_law(MatrixXd::Constant(1, 1, k), MatrixXd::Constant(1, 1, -a), MatrixXd::Constant(1, 1, b),
                             MatrixXd::Constant(1, 1, 1.0 / (2 * a)), Gamma, M, eps_mu, 0.0, CK, CF, {"w"}, Ts);
  }
};

// The discrete stability verdict against a long simulation (600 s at the rate): the controller runs
// on the exact ZOH plant with a constant disturbance; below gamma_max everything stays bounded, above
// it the estimation error diverges.
double run(const Scalar& s, double Gamma, double seconds) {
  Scalar t = s;
  t.Gamma = Gamma;
  AdaptiveVehicleController ctrl(t.law());
  const double E = std::exp(-s.a * s.Ts), G = (1 - E) / s.a;
  double eta = 0.0, worst = 0.0;
  const double mu = 0.3;
  const long steps = std::lround(seconds / s.Ts);
  for (long k = 0; k < steps; ++k) {
    const double u = ctrl.step(VectorXd::Constant(1, eta), VectorXd::Constant(1, 0.2))(0);
    // the plant itself: eta' = -(a) eta + b (u + k eta) + mu with u = -k eta + u_ad, i.e. the closed inner loop
    const double u_ad = u + s.k * eta;
    eta = E * eta + G * (s.b * u_ad + mu);
    worst = std::max(worst, std::abs(ctrl.eta_hat()(0) - eta));
    if (!(worst < 1e6)) return worst;
  }
  return worst;
}

TEST(AdaptiveAnalysis, DiscreteStabilityVerdictAgreesWithALongSimulation) {
  const Scalar s;
  const AdaptiveLaw law = s.law();
  const double gmax = adaptation_gamma_max(law);
  ASSERT_TRUE(std::isfinite(gmax));
  EXPECT_LT(adaptation_spectral_radius(law, 0.9 * gmax), 1.0);
  EXPECT_GT(adaptation_spectral_radius(law, 1.1 * gmax), 1.0);
  EXPECT_LT(run(s, 0.9 * gmax, 600.0), 1.0);    // bounded for 600 s
  EXPECT_GE(run(s, 1.1 * gmax, 600.0), 1e6);    // diverges
}

TEST(AdaptiveAnalysis, NaiveEulerIsWorseThanTheExactPredictor) {
  // The refusal check: at a high Gamma, explicit Euler of (16) and (18) is unstable where the exact
  // ZOH predictor with the newest-error law is not.
  const Scalar s;
  const AdaptiveLaw law = s.law();
  const double g = 0.5 * adaptation_gamma_max(law);
  EXPECT_LT(adaptation_spectral_radius(law, g), 1.0);
  EXPECT_GT(euler_spectral_radius(MatrixXd::Constant(1, 1, -s.a), MatrixXd::Constant(1, 1, 1 / (2 * s.a)), g, s.Ts, 0.0),
            1.0);
}

TEST(AdaptiveAnalysis, RejectsBadLaw) {
  const Scalar s;
  EXPECT_THROW(make_adaptive_law(MatrixXd::Constant(1, 1, 0.5), MatrixXd::Constant(1, 1, -1), MatrixXd::Constant(1, 1, 1),
                                 MatrixXd::Constant(1, 1, 0.5), 1.0, 1.0, 0.1, 0.0, transfer_function({1}, {1, 1}),
                                 transfer_function({1}, {1, 1}), {"w"}, 0.0),
               std::invalid_argument);
  for (double k_sp : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()})
    EXPECT_THROW(make_adaptive_law(MatrixXd::Constant(1, 1, 0.5), MatrixXd::Constant(1, 1, -1),
                                   MatrixXd::Constant(1, 1, 1), MatrixXd::Constant(1, 1, 0.5), 1.0, 1.0, 0.1, k_sp,
                                   transfer_function({1}, {1, 1}), transfer_function({1}, {1, 1}), {"w"}, 0.01),
                 std::invalid_argument)
        << k_sp;
  (void)s;
}

// The predictor with error feedback is the exact ZOH of (A_bc - k_sp I, [B_bc, I, k_sp I]): the blocks of
// e^{Z Ts}, Z = [[A_bc - k_sp I, B_bc, I, k_sp I], [0, 0, 0, 0]] (Van Loan), here by its Taylor series summed
// to 40 terms (|Z Ts| ~ 0.1: the remainder is below 1e-60), independent of the library's Pade exponential.
// Tolerance: both are accurate to a few eps times |e^{Z Ts}| ~ 1 plus the series' rounding (~40 terms
// of eps each): 1e-13.
TEST(AdaptiveAnalysis, PredictorErrorFeedbackIsTheExactZohOfTheAugmentedSystem) {
  constexpr int n = 9, m = 4;
  const double Ts = 0.0025, k_sp = 10.0;
  std::mt19937 rng(20260407);
  std::normal_distribution<double> N01(0.0, 1.0);
  auto random = [&](int r, int c) {
    MatrixXd X(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) X(i, j) = N01(rng);
    return X;
  };
  const MatrixXd A = random(n, n) - 4.0 * MatrixXd::Identity(n, n), B = random(n, m), K = random(m, n);
  const MatrixXd P = MatrixXd::Identity(n, n), I = MatrixXd::Identity(n, n);
  const StateSpace CK = make_state_space(-6.0 * MatrixXd::Identity(m, m), 6.0 * random(m, m),
                                         MatrixXd::Identity(m, m), MatrixXd::Zero(m, m));
  const StateSpace CF = make_state_space(-6.0 * MatrixXd::Identity(m, m), 6.0 * random(m, n),
                                         MatrixXd::Identity(m, m), MatrixXd::Zero(m, n));
  const AdaptiveLaw law = make_adaptive_law(K, A, B, P, 100.0, 1e12, 0.1, k_sp, CK, CF, {"u", "v", "w", "psi"}, Ts);
  const int N = n + m + 2 * n;
  MatrixXd Z = MatrixXd::Zero(N, N);
  Z.topLeftCorner(n, n) = A - k_sp * I;
  Z.block(0, n, n, m) = B;
  Z.block(0, n + m, n, n) = I;
  Z.block(0, n + m + n, n, n) = k_sp * I;
  Z *= Ts;
  MatrixXd E = MatrixXd::Identity(N, N), term = MatrixXd::Identity(N, N);
  for (int j = 1; j <= 40; ++j) {
    term = term * Z / j;
    E += term;
  }
  const double tol = 1e-13;
  EXPECT_LE((MatrixXd(law.Phi) - E.topLeftCorner(n, n)).cwiseAbs().maxCoeff(), tol);
  EXPECT_LE((MatrixXd(law.G_u) - E.block(0, n, n, m)).cwiseAbs().maxCoeff(), tol);
  EXPECT_LE((MatrixXd(law.G_mu) - E.block(0, n + m, n, n)).cwiseAbs().maxCoeff(), tol);
  EXPECT_LE((MatrixXd(law.G_eta) - E.block(0, n + m + n, n, n)).cwiseAbs().maxCoeff(), tol);
  EXPECT_GT(MatrixXd(law.G_eta).cwiseAbs().maxCoeff(), 0.02);  // ~ k_sp Ts: the term is there
}

// The estimation loop (16) + (18) of the default design (Gamma = 1000, 400 Hz). With the paper's predictor its
// slowest mode is nearly undamped (Re s > -0.1 1/s at >= 20 rad/s: zeta < 5e-3). With k_sp = 10 1/s the
// sampled loop decays as its continuous model [e; mu_tilde]' = [[A_bc - k_sp I, I], [-Gamma P, 0]]
// (adaptive_analysis.h) predicts: its slowest mode, the overdamped root of the smallest eigenvalue of
// Gamma P, is slow against the rate (|s| Ts ~ 0.007), so the sampling moves it by well under 5 %.
// Re s = ln(rho) / Ts of the error dynamics' spectral radius.
TEST(AdaptiveAnalysis, PredictorErrorFeedbackDampsTheEstimationLoop) {
  struct Decay {
    double sampled, continuous, frequency;
  };
  auto decay = [](double k_sp) {
    Spec spec = test::spec();
    spec.adaptive.predictor_gain = k_sp;
    const AdaptiveDesign d = design_adaptive(spec);
    const auto n = d.A_bc.rows();
    MatrixXd E = MatrixXd::Zero(2 * n, 2 * n);
    E << d.A_bc - k_sp * MatrixXd::Identity(n, n), MatrixXd::Identity(n, n), -d.Gamma * d.P, MatrixXd::Zero(n, n);
    const Eigen::VectorXcd s = Eigen::EigenSolver<MatrixXd>(E, false).eigenvalues();
    Eigen::Index slowest = 0;
    for (Eigen::Index i = 0; i < s.size(); ++i)
      if (s(i).real() > s(slowest).real()) slowest = i;
    return Decay{std::log(adaptation_spectral_radius(*d.law, d.Gamma)) / d.law->Ts, s(slowest).real(),
                 std::abs(s(slowest).imag())};
  };
  const Decay paper = decay(0.0), fed_back = decay(10.0);
  EXPECT_LT(paper.sampled, 0.0);
  EXPECT_GT(paper.sampled, -0.1);
  EXPECT_GT(paper.frequency, 20.0);
  EXPECT_NEAR(fed_back.sampled, fed_back.continuous, 0.05 * std::abs(fed_back.continuous));
  EXPECT_LT(fed_back.sampled, 20.0 * paper.sampled);  // at least 20 times faster
}

}  // namespace
}  // namespace amcgen
