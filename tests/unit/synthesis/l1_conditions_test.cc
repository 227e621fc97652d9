#include "amcgen/synthesis/l1_conditions.h"

#include <gtest/gtest.h>

#include <cmath>

namespace amcgen {
namespace {

using Eigen::MatrixXd;

// A scalar loop with closed forms: H_b = b/(s+a), c(s) = w/(s+w).
//   C H_b^-1 = (w/b)(s+a)/(s+w)            -> L1 = (w + |a - w|)/b
//   F = H_b^-1 (sI - A)^-1 = 1/b, I - B C F = s/(s+w), H_beta (I - B C F) = s/((s+a)(s+w)),
//   whose impulse response (w e^-wt - a e^-at)/(w - a) changes sign once at t* = ln(w/a)/(w - a):
//   L1 = 2 (e^(-a t*) - e^(-w t*)) / (w - a).
const Condition* find(const L1Analysis& r, const std::string& prefix) {
  for (const auto& c : r.conditions)
    if (c.name.rfind(prefix, 0) == 0) return &c;
  return nullptr;
}

TEST(L1Conditions, ScalarLoopBracketsContainTheClosedForms) {
  const double a = 2.0, b = 3.0, w = 8.0;
  const StateSpace closed = make_state_space(MatrixXd::Constant(1, 1, -a), MatrixXd::Constant(1, 1, b),
                                             MatrixXd::Constant(1, 1, 1.0), MatrixXd::Zero(1, 1));
  FilterChannels f{{{w}}, {{1.0, w}}};
  const L1Analysis r = check_l1_conditions(closed, MatrixXd::Constant(1, 1, a / b), f, MatrixXd::Constant(1, 1, 0.25),
                                           100.0, 1.0);
  EXPECT_TRUE(r.all_hold);
  const Condition* c23b = find(r, "(23b) ||C(s) H_b^-1(s)||_L1");
  const Condition* c23c = find(r, "(23c) ||H_beta");
  ASSERT_TRUE(c23b && c23b->l1_lower && c23b->l1_upper);
  ASSERT_TRUE(c23c && c23c->l1_lower && c23c->l1_upper);
  const double l1_b = (w + std::abs(a - w)) / b;
  const double ts = std::log(w / a) / (w - a);
  const double l1_c = 2.0 * (std::exp(-a * ts) - std::exp(-w * ts)) / (w - a);
  // The brackets are certified to 1e-6 relative (plus their rounding allowance).
  EXPECT_LE(*c23b->l1_lower, l1_b * (1 + 1e-12));
  EXPECT_GE(*c23b->l1_upper, l1_b * (1 - 1e-12));
  EXPECT_LE(*c23c->l1_lower, l1_c * (1 + 1e-12));
  EXPECT_GE(*c23c->l1_upper, l1_c * (1 - 1e-12));
  // Containing the value is not enough ([0, inf) would): both brackets must be as narrow as certified.
  EXPECT_LE(*c23b->l1_upper - *c23b->l1_lower, 2e-6 * l1_b);
  EXPECT_LE(*c23c->l1_upper - *c23c->l1_lower, 2e-6 * l1_c);
  // (29): sqrt(4 M^2 / (lambda_min(P) Gamma)) = sqrt(4 / (0.25 * 100)).
  EXPECT_NEAR(r.eta_tilde_bound, std::sqrt(4.0 / 25.0), 1e-15);
}

TEST(L1Conditions, StructuralFailuresAreDecidedWithoutIntegrating) {
  // H = 1/s^2 (relative degree 2) closed by a stabilising loop, with a first-order filter:
  // C H^-1 grows like s, so (23b) fails structurally.
  MatrixXd A(2, 2), B(2, 1), C(1, 2);
  A << 0, 1, -4, -2;
  B << 0, 1;
  C << 1, 0;
  const StateSpace closed = make_state_space(A, B, C, MatrixXd::Zero(1, 1));
  const L1Analysis r = check_l1_conditions(closed, MatrixXd::Constant(1, 1, 4.0), FilterChannels{{{5.0}}, {{1.0, 5.0}}},
                                           MatrixXd::Identity(2, 2), 10.0, 1.0);
  EXPECT_FALSE(r.all_hold);
  const Condition* proper = find(r, "(23b) C(s) H_b^-1(s) proper");
  ASSERT_TRUE(proper);
  EXPECT_FALSE(proper->holds);
  const Condition* norm = find(r, "(23b) ||C(s) H_b^-1(s)||_L1");
  ASSERT_TRUE(norm);
  EXPECT_FALSE(norm->holds);
  EXPECT_FALSE(norm->l1_upper.has_value());  // not integrated
  // A second-order filter makes it proper and the norm finite.
  const L1Analysis ok = check_l1_conditions(closed, MatrixXd::Constant(1, 1, 4.0),
                                            FilterChannels{{{25.0}}, {{1.0, 10.0, 25.0}}}, MatrixXd::Identity(2, 2), 10.0, 1.0);
  EXPECT_TRUE(ok.all_hold);
}

TEST(L1Conditions, FilterWithoutUnitDcGainFails) {
  const StateSpace closed = make_state_space(MatrixXd::Constant(1, 1, -1.0), MatrixXd::Constant(1, 1, 1.0),
                                             MatrixXd::Constant(1, 1, 1.0), MatrixXd::Zero(1, 1));
  const L1Analysis r = check_l1_conditions(closed, MatrixXd::Constant(1, 1, 1.0), FilterChannels{{{4.0}}, {{1.0, 5.0}}},
                                           MatrixXd::Constant(1, 1, 0.5), 10.0, 1.0);
  const Condition* dc = find(r, "(23a) C(0) = I");
  ASSERT_TRUE(dc);
  EXPECT_FALSE(dc->holds);
}

}  // namespace
}  // namespace amcgen
