#include "amcgen/synthesis/adaptive_analysis.h"

#include <gtest/gtest.h>

#include <cmath>

#include "amcgen/numerics/discretise.h"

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
  EXPECT_GT(euler_spectral_radius(MatrixXd::Constant(1, 1, -s.a), MatrixXd::Constant(1, 1, 1 / (2 * s.a)), g, s.Ts), 1.0);
}

TEST(AdaptiveAnalysis, RejectsBadLaw) {
  const Scalar s;
  EXPECT_THROW(make_adaptive_law(MatrixXd::Constant(1, 1, 0.5), MatrixXd::Constant(1, 1, -1), MatrixXd::Constant(1, 1, 1),
                                 MatrixXd::Constant(1, 1, 0.5), 1.0, 1.0, 0.1, transfer_function({1}, {1, 1}),
                                 transfer_function({1}, {1, 1}), {"w"}, 0.0),
               std::invalid_argument);
  (void)s;
}

}  // namespace
}  // namespace amcgen
