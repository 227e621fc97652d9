#include "amcgen/control/projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace amcgen {
namespace {

TEST(Projection, InteriorPassesThrough) {
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(9), y = Eigen::VectorXd::LinSpaced(9, -1, 1);
  EXPECT_EQ(projection(mu, y, 10.0, 0.1), y);
}

TEST(Projection, OutwardComponentRemovedOnTheBoundary) {
  // On f = 1 (|mu| = M) the projected direction has no outward component: grad f . Proj = 0.
  const double M = 2.0, eps = 0.1;
  Eigen::VectorXd mu(3);
  mu << M, 0, 0;  // f = ((1.1) 4 - 4) / (0.1 * 4) = 1
  Eigen::VectorXd y(3);
  y << 5.0, 1.0, -2.0;
  const Eigen::VectorXd p = projection(mu, y, M, eps);
  // grad f is along e_1 and f = 1 removes all of y's outward part. f = ((1+eps)|mu|^2 - M^2)/(eps M^2)
  // cancels to relative error ~ 2 u / eps (u the unit round-off), so p(0) = y(0)(1 - f) is within
  // 8 u |y(0)| / eps of zero.
  EXPECT_NEAR(p(0), 0.0, 8 * 1.1e-16 * 5.0 / eps);
  EXPECT_EQ(p(1), 1.0);
  EXPECT_EQ(p(2), -2.0);
  // Inward directions are untouched.
  y(0) = -5.0;
  EXPECT_EQ(projection(mu, y, M, eps), y);
}

TEST(Projection, LyapunovPropertyHolds) {
  // (mu_hat - mu)^T (Proj(mu_hat, y) - y) <= 0 for every |mu| <= M/sqrt(1+eps) (the property eq. (27) uses).
  std::mt19937 rng(1);
  std::normal_distribution<double> N(0.0, 1.0);
  const double M = 3.0, eps = 0.1;
  for (int k = 0; k < 20000; ++k) {
    Eigen::VectorXd mu_hat = Eigen::VectorXd::NullaryExpr(9, [&] { return N(rng); });
    mu_hat *= M * (0.9 + 0.1 * std::abs(N(rng))) / mu_hat.norm();
    Eigen::VectorXd mu = Eigen::VectorXd::NullaryExpr(9, [&] { return N(rng); });
    mu *= (M / std::sqrt(1.0 + eps)) * std::abs(std::tanh(N(rng))) / mu.norm();
    const Eigen::VectorXd y = 10.0 * Eigen::VectorXd::NullaryExpr(9, [&] { return N(rng); });
    // Round-off of the products: 16 eps times the magnitudes involved.
    EXPECT_LE((mu_hat - mu).dot(projection(mu_hat, y, M, eps) - y), 16 * 2.2e-16 * 10 * M * 9 * 10);
  }
}

// Property (issue contract): the sampled law keeps mu_hat inside the ball of radius M under
// adversarial inputs for 10^5 steps: y always points outward and is huge.
TEST(Projection, SampledLawStaysInTheBallUnderAdversarialInputs) {
  std::mt19937 rng(2);
  std::normal_distribution<double> N(0.0, 1.0);
  const double M = 15.6, eps = 0.1, dt = 1.0 / 400, Gamma = 1000;
  Eigen::VectorXd mu = Eigen::VectorXd::Zero(9);
  double worst = 0.0;
  for (int k = 0; k < 100000; ++k) {
    Eigen::VectorXd y = Eigen::VectorXd::NullaryExpr(9, [&] { return N(rng); });
    if (k % 3 == 0 && mu.norm() > 0) y = 1e3 * mu.normalized() + y;  // push straight out
    else y *= std::pow(10.0, 4.0 * std::abs(N(rng)));                  // random bursts up to ~1e8
    mu = adaptive_step(mu, y, dt, Gamma, M, eps);
    worst = std::max(worst, mu.norm());
    ASSERT_TRUE(mu.allFinite());
  }
  // The radial clip makes |mu| <= M exact up to one rounding of the scaling.
  EXPECT_LE(worst, M * (1.0 + 4 * 2.2e-16));
  EXPECT_GT(worst, 0.99 * M);  // the adversary did reach the boundary: the test is not vacuous
}

TEST(Projection, ReportsWhetherItWasActive) {
  // On the boundary an outward y is projected (active), an inward one passes (inactive), and the
  // sampled step reports either projection, including the radial clip.
  const double M = 2.0, eps = 0.1;
  MuVector mu(3), out(3), in(3);
  mu << M, 0, 0;
  out << 5.0, 1.0, -2.0;
  in << -5.0, 1.0, -2.0;
  bool active = false;
  projection(mu, out, M, eps, &active);
  EXPECT_TRUE(active);
  projection(mu, in, M, eps, &active);
  EXPECT_FALSE(active);
  bool boundary = true;
  adaptive_step(MuVector::Zero(3), in, 1e-3, 1.0, M, eps, &boundary);
  EXPECT_FALSE(boundary);
  // From the interior (f < 0, Proj inactive) a huge step leaves the ball: the clip is the active part.
  adaptive_step(MuVector::Zero(3), 1e6 * out, 1e-3, 1.0, M, eps, &boundary);
  EXPECT_TRUE(boundary);
}

TEST(Projection, RejectsBadParameters) {
  EXPECT_THROW(check_projection_parameters(0.0, 0.1, "test"), std::invalid_argument);
  EXPECT_THROW(check_projection_parameters(1.0, 0.0, "test"), std::invalid_argument);
  EXPECT_THROW(check_projection_parameters(INFINITY, 0.1, "test"), std::invalid_argument);
  EXPECT_THROW(check_projection_parameters(1.0, NAN, "test"), std::invalid_argument);
  EXPECT_NO_THROW(check_projection_parameters(1.0, 0.1, "test"));
}

}  // namespace
}  // namespace amcgen
