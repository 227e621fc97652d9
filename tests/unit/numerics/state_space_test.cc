#include "amcgen/numerics/state_space.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cd = std::complex<double>;

StateSpace random_system(std::mt19937& rng, int n, int m, int p, double shift = 3.0) {
  std::normal_distribution<double> N(0.0, 1.0);
  auto rnd = [&](int r, int c) { return MatrixXd(MatrixXd::NullaryExpr(r, c, [&] { return N(rng); })); };
  MatrixXd A = rnd(n, n) - shift * MatrixXd::Identity(n, n);
  return make_state_space(A, rnd(n, m), rnd(p, n), rnd(p, m));
}

// Relative difference of two frequency responses. Each is computed by an LU solve whose backward
// error is O(n eps ||.||), amplified by the condition of (sI - A): the points used here sit well
// away from the poles (|s - lambda| >= 1 for shift 3 and |s| on the unit circle around 0.5j), so
// a bound of 1e3 * eps covers n <= 12 with margin.
double rel_diff(const MatrixXcd& X, const MatrixXcd& Y) { return (X - Y).norm() / std::max(1.0, Y.norm()); }
constexpr double kResponseTol = 1e3 * kEps;

TEST(StateSpace, RejectsNonConformantAndNonFinite) {
  EXPECT_THROW(make_state_space(MatrixXd::Zero(2, 3), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 2), MatrixXd::Zero(1, 1)),
               std::invalid_argument);
  EXPECT_THROW(make_state_space(MatrixXd::Zero(2, 2), MatrixXd::Zero(3, 1), MatrixXd::Zero(1, 2), MatrixXd::Zero(1, 1)),
               std::invalid_argument);
  EXPECT_THROW(make_state_space(MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 3), MatrixXd::Zero(1, 1)),
               std::invalid_argument);
  EXPECT_THROW(make_state_space(MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 2), MatrixXd::Zero(2, 1)),
               std::invalid_argument);
  MatrixXd A = MatrixXd::Zero(2, 2);
  A(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(make_state_space(A, MatrixXd::Zero(2, 1), MatrixXd::Zero(1, 2), MatrixXd::Zero(1, 1)),
               std::invalid_argument);
  EXPECT_THROW(make_state_space(MatrixXd::Zero(1, 1), MatrixXd::Zero(1, 1), MatrixXd::Zero(1, 1), MatrixXd::Zero(1, 1), -1.0),
               std::invalid_argument);
}

TEST(StateSpace, StabilityContinuousAndDiscrete) {
  StateSpace c = make_state_space(MatrixXd::Constant(1, 1, -1e-9), MatrixXd::Ones(1, 1), MatrixXd::Ones(1, 1), MatrixXd::Zero(1, 1));
  EXPECT_TRUE(is_stable(c));
  c.A(0, 0) = 0.0;
  EXPECT_FALSE(is_stable(c));  // a pole on the axis is not asymptotically stable
  StateSpace d = c;
  d.Ts = 0.01;
  d.A(0, 0) = 0.999;
  EXPECT_TRUE(is_stable(d));
  d.A(0, 0) = -1.0;
  EXPECT_FALSE(is_stable(d));
  EXPECT_TRUE(is_stable(static_gain(MatrixXd::Identity(2, 2))));
}

TEST(StateSpace, TransferFunctionSecondOrder) {
  // 25 / (s^2 + 6 s + 25): the paper's C(s) channel, eq. (36).
  const StateSpace g = transfer_function({25.0}, {1.0, 6.0, 25.0});
  ASSERT_EQ(g.states(), 2);
  for (double w : {0.0, 0.5, 5.0, 40.0}) {
    const cd s(0.0, w);
    const cd expect = 25.0 / (s * s + 6.0 * s + 25.0);
    EXPECT_LE(std::abs(freqresp(g, w)(0, 0) - expect), 16 * kEps * std::max(1.0, std::abs(expect)));
  }
  // Biproper: (2 s + 3) / (s + 1) = 2 + 1 / (s + 1).
  const StateSpace b = transfer_function({2.0, 3.0}, {1.0, 1.0});
  EXPECT_DOUBLE_EQ(b.D(0, 0), 2.0);
  EXPECT_NEAR(freqresp(b, 0.0)(0, 0).real(), 3.0, 8 * kEps);
  // Leading zeros and a non-monic denominator.
  const StateSpace n = transfer_function({0.0, 0.0, 4.0}, {2.0, 4.0});
  EXPECT_NEAR(freqresp(n, 0.0)(0, 0).real(), 1.0, 8 * kEps);
}

TEST(StateSpace, TransferFunctionRejectsImproperAndZeroDenominator) {
  EXPECT_THROW(transfer_function({1.0, 0.0, 0.0}, {1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(transfer_function({1.0}, {0.0, 0.0}), std::invalid_argument);
}

TEST(StateSpace, InterconnectionsMatchFrequencyResponseAlgebra) {
  std::mt19937 rng(20261212);
  for (int trial = 0; trial < 20; ++trial) {
    const StateSpace G1 = random_system(rng, 1 + trial % 4, 2, 3);
    const StateSpace G2 = random_system(rng, 2 + trial % 3, 3, 2);
    const StateSpace G3 = random_system(rng, 1 + trial % 5, 2, 3);
    const StateSpace H = random_system(rng, 1 + trial % 2, 3, 2);
    for (double w : {0.0, 0.7, 3.1}) {
      const cd s(0.5, w);
      const MatrixXcd g1 = evaluate(G1, s), g2 = evaluate(G2, s), g3 = evaluate(G3, s), h = evaluate(H, s);
      EXPECT_LE(rel_diff(evaluate(series(G1, G2), s), g2 * g1), kResponseTol);
      EXPECT_LE(rel_diff(evaluate(parallel(G1, G3), s), g1 + g3), kResponseTol);
      // y = G (r - H y)  =>  y = (I + G H)^-1 G r
      const MatrixXcd I2 = MatrixXcd::Identity(3, 3);
      const MatrixXcd closed = (I2 + g1 * h).partialPivLu().solve(g1);
      EXPECT_LE(rel_diff(evaluate(feedback(G1, H), s), closed), 1e2 * kResponseTol);
      const MatrixXcd closed_pos = (I2 - g1 * h).partialPivLu().solve(g1);
      EXPECT_LE(rel_diff(evaluate(feedback(G1, H, +1), s), closed_pos), 1e2 * kResponseTol);
      const MatrixXcd app = evaluate(append(G1, G2), s);
      EXPECT_LE(rel_diff(app.topLeftCorner(3, 2), g1), kResponseTol);
      EXPECT_LE(rel_diff(app.bottomRightCorner(2, 3), g2), kResponseTol);
      EXPECT_EQ(app.topRightCorner(3, 3).norm(), 0.0);
      const MatrixXcd so = evaluate(stack_outputs(G1, G3), s);
      EXPECT_LE(rel_diff(so.topRows(3), g1), kResponseTol);
      EXPECT_LE(rel_diff(so.bottomRows(3), g3), kResponseTol);
      const MatrixXcd si = evaluate(stack_inputs(G1, G1), s);
      EXPECT_LE(rel_diff(si.leftCols(2), g1), kResponseTol);
      const MatrixXcd sub = evaluate(subsystem(G1, {2, 0}, {1}), s);
      EXPECT_LE(std::abs(sub(0, 0) - g1(2, 1)), kResponseTol * std::max(1.0, std::abs(g1(2, 1))));
      EXPECT_LE(std::abs(sub(1, 0) - g1(0, 1)), kResponseTol * std::max(1.0, std::abs(g1(0, 1))));
    }
  }
}

TEST(StateSpace, InterconnectionErrors) {
  std::mt19937 rng(1);
  const StateSpace a = random_system(rng, 2, 2, 3), b = random_system(rng, 2, 2, 2);
  EXPECT_THROW(series(a, b), std::invalid_argument);
  EXPECT_THROW(parallel(a, b), std::invalid_argument);
  StateSpace d = b;
  d.Ts = 0.1;
  EXPECT_THROW(parallel(b, d), std::invalid_argument);
  // Ill-posed: G = 1 (static), H = 1 static, negative sign with... positive feedback I - 1*1 = 0.
  EXPECT_THROW(feedback(static_gain(MatrixXd::Ones(1, 1)), static_gain(MatrixXd::Ones(1, 1)), +1), std::domain_error);
}

TEST(StateSpace, MinimalRealisationRemovesCancelledModes) {
  // G(s) = (s + 2) / ((s + 2)(s + 5)) realised with 2 states: one uncontrollable-or-unobservable mode.
  const StateSpace g = transfer_function({1.0, 2.0}, {1.0, 7.0, 10.0});
  const StateSpace m = minimal_realisation(g);
  EXPECT_EQ(m.states(), 1);
  EXPECT_NEAR(poles(m)(0).real(), -5.0, 1e3 * kEps * 5.0);
  for (double w : {0.0, 1.0, 10.0}) EXPECT_LE(rel_diff(freqresp(m, w), freqresp(g, w)), kResponseTol);

  // A random minimal system padded with an uncontrollable and an unobservable block.
  std::mt19937 rng(7);
  const StateSpace core = random_system(rng, 4, 2, 2);
  StateSpace pad = append(core, random_system(rng, 3, 1, 1));
  pad = subsystem(pad, {0, 1}, {0, 1});  // drop the extra block's input and output: 3 modes unreachable and unobservable
  EXPECT_EQ(pad.states(), 7);
  const StateSpace red = minimal_realisation(pad);
  EXPECT_EQ(red.states(), 4);
  for (double w : {0.0, 0.3, 2.0, 9.0}) EXPECT_LE(rel_diff(freqresp(red, w), freqresp(pad, w)), kResponseTol);
  // A minimal system stays as it is.
  EXPECT_EQ(minimal_realisation(core).states(), 4);
}

TEST(StateSpace, DiscreteFrequencyResponseOnTheUnitCircle) {
  // G(z) = 1 / (z - 0.5), Ts = 0.1: at w the response is 1 / (e^{j w Ts} - 0.5).
  const StateSpace g = transfer_function({1.0}, {1.0, -0.5}, 0.1);
  for (double w : {0.0, 3.0, 31.4}) {
    const cd z = std::exp(cd(0.0, w * 0.1));
    EXPECT_LE(std::abs(freqresp(g, w)(0, 0) - 1.0 / (z - 0.5)), 16 * kEps);
  }
}

TEST(StateSpace, EvaluateAtAPoleThrows) {
  const StateSpace g = transfer_function({1.0}, {1.0, 0.0});
  EXPECT_THROW(evaluate(g, cd(0.0, 0.0)), std::domain_error);
}

TEST(StateSpace, DiagonalChannels) {
  const StateSpace c = diagonal({transfer_function({25.0}, {1.0, 6.0, 25.0}), transfer_function({2.0}, {1.0, 2.0})});
  EXPECT_EQ(c.inputs(), 2);
  EXPECT_EQ(c.outputs(), 2);
  const MatrixXcd dc = freqresp(c, 0.0);
  EXPECT_NEAR(dc(0, 0).real(), 1.0, 16 * kEps);
  EXPECT_NEAR(dc(1, 1).real(), 1.0, 16 * kEps);
  EXPECT_EQ(std::abs(dc(0, 1)), 0.0);
}

}  // namespace
}  // namespace amcgen
