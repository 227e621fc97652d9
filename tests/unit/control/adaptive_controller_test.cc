#include "amcgen/control/adaptive_controller.h"

#include <gtest/gtest.h>

#include <cmath>

#include "amcgen/numerics/discretise.h"
#include "amcgen/synthesis/adaptive_analysis.h"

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
                             MatrixXd::Constant(1, 1, 1.0 / (2 * a)), Gamma, M, eps_mu, CK, CF, {"w"}, Ts);
  }
};

TEST(AdaptiveController, MatchesAStepByStepHandComputation) {
  const Scalar s;
  AdaptiveVehicleController ctrl(s.law());
  const double E = std::exp(-s.a * s.Ts), Ew = std::exp(-s.w * s.Ts);
  const double Phi = E, G_mu = (1 - E) / s.a, G_u = s.b * G_mu;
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
    eta_hat = Phi * eta_hat + G_u * u_ad + G_mu * mu_hat;
    const double u = -s.k * eta + u_ad;
    const VectorXd got = ctrl.step(VectorXd::Constant(1, eta), VectorXd::Constant(1, zd));
    // Different but exact realisations of the same ZOH filters: the round-off of a few dozen flops.
    EXPECT_NEAR(got(0), u, 64 * 2.2e-16 * (1 + std::abs(u))) << "step " << k;
    EXPECT_NEAR(ctrl.mu_hat()(0), mu_hat, 64 * 2.2e-16 * (1 + std::abs(mu_hat)));
    EXPECT_NEAR(ctrl.eta_hat()(0), eta_hat, 64 * 2.2e-16 * (1 + std::abs(eta_hat)));
  }
}

}  // namespace
}  // namespace amcgen
