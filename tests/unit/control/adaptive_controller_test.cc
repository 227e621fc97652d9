#include "amcgen/control/adaptive_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "amcgen/numerics/discretise.h"
#include "amcgen/synthesis/adaptive_analysis.h"

namespace amcgen {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A scalar case with everything by hand: eta' = -a eta + b u_ad + mu (closed inner loop, K = k),
// P = 1/(2a) (eq. (21)), c(s) = w/(s+w), H(s) = b/(s+a) so K_des = a/b, C F = w/(b(s+w)).
// The predictor's error feedback k_sp: eta_hat' = -(a + k_sp) eta_hat + b u_ad + mu_hat + k_sp eta, so the ZOH
// gives Phi = e^{-(a + k_sp) Ts}, G_mu = (1 - Phi) / (a + k_sp), G_u = b G_mu, G_eta = k_sp G_mu.
struct Scalar {
  double a = 2.0, b = 3.0, k = 0.5, w = 8.0, Gamma = 50.0, M = 1e12, eps_mu = 0.1, Ts = 0.01, k_sp = 0.0;
  AdaptiveLaw law() const {
    const StateSpace CK = transfer_function({w * a / b}, {1.0, w});
    const StateSpace CF = transfer_function({w / b}, {1.0, w});
    return make_adaptive_law(MatrixXd::Constant(1, 1, k), MatrixXd::Constant(1, 1, -a), MatrixXd::Constant(1, 1, b),
                             MatrixXd::Constant(1, 1, 1.0 / (2 * a)), Gamma, M, eps_mu, k_sp, CK, CF, {"w"}, Ts);
  }
};

void expect_hand_computation(const Scalar& s) {
  AdaptiveVehicleController ctrl(s.law());
  const double E = std::exp(-(s.a + s.k_sp) * s.Ts), Ew = std::exp(-s.w * s.Ts);
  const double Phi = E, G_mu = (1 - E) / (s.a + s.k_sp), G_u = s.b * G_mu, G_eta = s.k_sp * G_mu;
  // By hand: filter outputs in output units, z[k+1] = Ew z[k] + (1 - Ew) gain input[k].
  double eta_hat = 0.0, mu_hat = 0.0, zk = 0.0, zf = 0.0;
  bool first = true;
  const double etas[] = {0.1, 0.05, -0.2, 0.3, 0.0, 0.7, -0.4};
  const double zetas[] = {1.0, 1.0, 0.5, 0.5, 0.0, -1.0, 2.0};
  for (int k = 0; k < 7; ++k) {
    const double eta = etas[k], zd = zetas[k];
    if (first) {
      eta_hat = eta;
      first = false;
    }
    mu_hat += s.Ts * s.Gamma * (-(1.0 / (2 * s.a)) * (eta_hat - eta));  // projection inactive (M huge)
    const double u_ad = zk - zf;
    zk = Ew * zk + (1 - Ew) * (s.a / s.b) * zd;
    zf = Ew * zf + (1 - Ew) * mu_hat / s.b;
    eta_hat = Phi * eta_hat + G_u * u_ad + G_mu * mu_hat + G_eta * eta;
    const double u = -s.k * eta + u_ad;
    const VectorXd got = ctrl.step(VectorXd::Constant(1, eta), VectorXd::Constant(1, zd));
    // Different but exact realisations of the same ZOH filters: the round-off of a few dozen flops.
    EXPECT_NEAR(got(0), u, 64 * 2.2e-16 * (1 + std::abs(u))) << "step " << k;
    EXPECT_NEAR(ctrl.mu_hat()(0), mu_hat, 64 * 2.2e-16 * (1 + std::abs(mu_hat)));
    EXPECT_NEAR(ctrl.eta_hat()(0), eta_hat, 64 * 2.2e-16 * (1 + std::abs(eta_hat)));
  }
}

TEST(AdaptiveController, MatchesAStepByStepHandComputation) { expect_hand_computation(Scalar{}); }

TEST(AdaptiveController, PredictorErrorFeedbackMatchesAStepByStepHandComputation) {
  Scalar s;
  s.k_sp = 10.0;
  expect_hand_computation(s);
  EXPECT_EQ(Scalar{}.law().G_eta(0, 0), 0.0);  // the paper's predictor has no eta input
}

// The flown size, 9 states and 4 inputs, with full, unstructured matrices: a transposed or
// mis-sliced K, P, B_bc, filter gain or predictor input shows here and not in the scalar case. The
// oracle integrates the continuous-time parts of Fig. 4 finely instead of using any ZOH matrix:
// over each period, with u_ad[k] and mu_hat[k] held,
//   eta_hat' = A_bc eta_hat + B_bc u_ad + mu_hat          (predictor, eq. (16))
//   z_k' = -w z_k + w K_des zeta_d,  z_f' = -w z_f + w F mu_hat   (C(s) = w / (s + w) I, eq. (22))
// by RK4, while the adaptation (18) is the sampled Euler step of the law. P is deliberately not
// symmetric (the design's is) so that P eta_tilde and P^T eta_tilde differ. With the predictor's error
// feedback k_sp, its equation gains - k_sp (eta_hat - eta[k]) (eta held over the period, as sampled).
void expect_finely_integrated_law(double k_sp) {
  constexpr int n = 9, m = 4;
  const double w = 6.0, Ts = 0.0025, Gamma = 30.0;
  std::mt19937 rng(20261218);
  std::normal_distribution<double> N01(0.0, 1.0);
  auto random = [&](int r, int c) {
    MatrixXd X(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) X(i, j) = N01(rng);
    return X;
  };
  const MatrixXd A = random(n, n) - 4.0 * MatrixXd::Identity(n, n);  // |A| ~ 10 1/s
  const MatrixXd B = random(n, m), K = random(m, n), P = random(n, n) + 3.0 * MatrixXd::Identity(n, n);
  const MatrixXd K_des = random(m, m), F = random(m, n);
  const StateSpace CK = make_state_space(-w * MatrixXd::Identity(m, m), w * K_des, MatrixXd::Identity(m, m),
                                         MatrixXd::Zero(m, m));
  const StateSpace CF = make_state_space(-w * MatrixXd::Identity(m, m), w * F, MatrixXd::Identity(m, m),
                                         MatrixXd::Zero(m, n));
  AdaptiveVehicleController ctrl(
      make_adaptive_law(K, A, B, P, Gamma, 1e12, 0.1, k_sp, CK, CF, {"u", "v", "w", "psi"}, Ts));

  // RK4 of x' = Acl x + b over Ts in 100 substeps: local error ~ (|Acl| h)^5 / 120 with |Acl| h
  // <= 10 * 2.5e-5, i.e. ~1e-20, so the result is exact to round-off (~100 steps x a few eps).
  auto integrate = [](const MatrixXd& Acl, const VectorXd& b, VectorXd x, double T) {
    const int steps = 100;
    const double h = T / steps;
    auto f = [&](const VectorXd& y) -> VectorXd { return Acl * y + b; };
    for (int i = 0; i < steps; ++i) {
      const VectorXd k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
      x += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return x;
  };
  VectorXd eta_hat = VectorXd::Zero(n), mu_hat = VectorXd::Zero(n), zk = VectorXd::Zero(m), zf = VectorXd::Zero(m);
  const MatrixXd Iw = -w * MatrixXd::Identity(m, m);
  for (int k = 0; k < 40; ++k) {
    const VectorXd eta = 0.1 * random(n, 1), zeta = random(m, 1);
    if (k == 0) eta_hat = eta;
    mu_hat += Ts * Gamma * (-P * (eta_hat - eta));  // (17)-(18), projection inactive (M huge)
    const VectorXd u_ad = zk - zf;                   // (22)
    const VectorXd u = -K * eta + u_ad;              // (15)
    zk = integrate(Iw, w * K_des * zeta, zk, Ts);
    zf = integrate(Iw, w * F * mu_hat, zf, Ts);
    eta_hat = integrate(A - k_sp * MatrixXd::Identity(n, n), B * u_ad + mu_hat + k_sp * eta, eta_hat, Ts);
    EtaVector e(n);
    e = eta;
    ZetaVector z(m);
    z = zeta;
    const VectorXd got = ctrl.step(e, z);
    // ZOH matrices (Pade exponential) against RK4, both accurate to round-off; the states are O(1)-O(10)
    // after 40 steps, so 1e-10 absolute is ~1e4 eps of them with room for the growth of errors.
    EXPECT_LE((got - u).cwiseAbs().maxCoeff(), 1e-10 * (1 + u.norm())) << "step " << k;
    EXPECT_LE((VectorXd(ctrl.mu_hat()) - mu_hat).cwiseAbs().maxCoeff(), 1e-10 * (1 + mu_hat.norm())) << "step " << k;
    EXPECT_LE((VectorXd(ctrl.eta_hat()) - eta_hat).cwiseAbs().maxCoeff(), 1e-10 * (1 + eta_hat.norm())) << "step " << k;
  }
  // The case is not trivial: the adaptation and both filters moved the command.
  EXPECT_GT(mu_hat.norm(), 1e-3);
  EXPECT_GT((zk - zf).norm(), 1e-3);
}

TEST(AdaptiveController, NineStatesFourInputsMatchTheFinelyIntegratedLaw) { expect_finely_integrated_law(0.0); }

TEST(AdaptiveController, PredictorErrorFeedbackMatchesTheFinelyIntegratedLaw) { expect_finely_integrated_law(10.0); }

}  // namespace
}  // namespace amcgen
