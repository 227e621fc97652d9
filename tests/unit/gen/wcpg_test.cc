// Worst-case peak bounds (wcpg.h, state_bounds.h): closed forms, the worst input sequence, and the
// controller's states on the fixture design.
#include "codegen/wcpg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "codegen/interpret.h"
#include "codegen/state_bounds.h"
#include "gen_fixture.h"

namespace amcgen::codegen {
namespace {

TEST(Wcpg, ScalarSystemHasTheGeometricSum) {
  // x' = a x + b u, |u| <= U, |x0| <= X: sup |x| = |b| U / (1 - |a|) + X (a < 0 alternates: the same).
  for (double a : {0.9, -0.95, 0.5}) {
    const PeakBound r = peak_bound({{a}}, {{2.0}}, {3.0}, {0.5});
    const double exact = 2.0 * 3.0 / (1.0 - std::fabs(a)) + 0.5;
    EXPECT_GE(r.state[0], exact);
    EXPECT_LE(r.state[0], exact * (1 + 1e-5)) << a;
  }
}

TEST(Wcpg, TheWorstInputSequenceReachesTheBound) {
  // A lightly damped oscillator: u_k = U sign((A^(n-1-k) B)_0) drives x_0 to the peak sum at step n.
  const double r = 0.97, t = 0.3;
  const Mat A = {{r * std::cos(t), -r * std::sin(t)}, {r * std::sin(t), r * std::cos(t)}};
  const Mat B = {{1.0}, {0.5}};
  const PeakBound pb = peak_bound(A, B, {1.0}, {0.0, 0.0});
  const int n = 2000;
  std::vector<std::vector<double>> AkB(static_cast<std::size_t>(n), std::vector<double>(2));
  AkB[0] = {1.0, 0.5};
  for (int k = 1; k < n; ++k)
    AkB[static_cast<std::size_t>(k)] = {A[0][0] * AkB[k - 1][0] + A[0][1] * AkB[k - 1][1],
                                        A[1][0] * AkB[k - 1][0] + A[1][1] * AkB[k - 1][1]};
  double x0 = 0.0, x1 = 0.0;
  for (int k = 0; k < n; ++k) {
    const double u = AkB[static_cast<std::size_t>(n - 1 - k)][0] >= 0.0 ? 1.0 : -1.0;
    const double y0 = A[0][0] * x0 + A[0][1] * x1 + B[0][0] * u, y1 = A[1][0] * x0 + A[1][1] * x1 + B[1][0] * u;
    x0 = y0;
    x1 = y1;
  }
  EXPECT_GE(pb.state[0], std::fabs(x0));
  EXPECT_LE(pb.state[0], std::fabs(x0) * (1 + 1e-5));
}

TEST(Wcpg, UnstableSystemIsRefused) {
  EXPECT_THROW(peak_bound({{1.0}}, {{1.0}}, {1.0}, {0.0}), std::invalid_argument);
  EXPECT_THROW(peak_bound({{1.0, 0.0}}, {{1.0}}, {1.0}, {0.0}), std::invalid_argument);
}

TEST(StateBounds, AdaptiveStatesStayInsideTheirDeclaredRanges) {
  // The controller in the adaptive mode on random inputs inside their ranges (the filters driven hard:
  // white noise), from amc_init: no state leaves its declared range.
  const Program& p = test::fixture_program();
  Interpreter<double> db(p);
  std::mt19937_64 rng(12);
  std::vector<double> peak(p.states.size(), 0.0);
  for (int k = 0; k < 3000; ++k) {
    db.step(test::random_inputs(p, rng, true, k & 1, false));
    const std::vector<double> s = db.states();
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Range& r = p[p.states[i]].range;
      peak[i] = std::max(peak[i], std::fabs(s[i]) / r.max_abs());
      ASSERT_LE(s[i], r.hi) << p[p.states[i]].name;
      ASSERT_GE(s[i], r.lo) << p[p.states[i]].name;
    }
  }
  double worst = 0.0;  // of the worst-case-peak bounds (mu_hat reaches M: the clip)
  for (std::size_t i = 0; i < peak.size(); ++i) {
    const std::string& n = p[p.states[i]].name;
    if (n.rfind("x_c", 0) == 0 || n.rfind("eta_hat", 0) == 0) worst = std::max(worst, peak[i]);
  }
  std::printf("filter and predictor states: the largest reaches %.3f of its declared bound\n", worst);
}

TEST(StateBounds, BeyondThePidIntegralsBoundTheTorqueIsSaturated) {
  // With |integral| >= 1.1 I_max (one step of the error cannot bring it below I_max) the joint PID's
  // torque exceeds tau_max whatever the error and the rates.
  const Program& p = test::fixture_program();
  Interpreter<double> db(p);
  std::mt19937_64 rng(13);
  for (int k = 0; k < 200; ++k) {
    std::vector<double> s(p.states.size(), 0.0);
    for (std::size_t i = 0; i < s.size(); ++i)
      if (p[p.states[i]].name.rfind("pid_integral", 0) == 0) s[i] = (k % 2 ? 1.1 : -1.1) * p[p.states[i]].range.hi;
    db.set_states(s);
    db.step(test::random_inputs(p, rng, false, false, false));
    EXPECT_TRUE(db.status() & (1u << kTauSaturated));
    for (std::size_t i = 0; i < 3; ++i)
      EXPECT_EQ(std::fabs(db.outputs()[4 + i]), test::fixture_design().links[i].tau_max);
  }
}

}  // namespace
}  // namespace amcgen::codegen
