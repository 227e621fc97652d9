#include "amcgen/numerics/polynomial_ss.h"

#include <gtest/gtest.h>

#include <random>

#include "amcgen/numerics/riccati.h"
#include "amcgen/numerics/structure.h"
#include "paper_hover_model.h"

namespace amcgen {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cd = std::complex<double>;

// The paper's hover model (eq. (5)), closed by an LQR loop, with outputs [u, v, w, psi].
StateSpace hover_closed_loop(const std::vector<int>& outputs) {
  const MatrixXd A = test::hover_A(), B = test::hover_B();
  const MatrixXd K = lqr(A, B, MatrixXd::Identity(9, 9), MatrixXd::Identity(4, 4)).K;
  MatrixXd C = MatrixXd::Zero(static_cast<Eigen::Index>(outputs.size()), 9);
  for (std::size_t i = 0; i < outputs.size(); ++i) C(static_cast<Eigen::Index>(i), outputs[i]) = 1.0;
  return make_state_space(A - B * K, B, C, MatrixXd::Zero(C.rows(), 4));
}

StateSpace filters(int order, double wc, int m) {
  // c(s) = wc^order / (s + wc)^order, C(0) = 1.
  std::vector<double> den = {1.0};
  for (int k = 0; k < order; ++k) {
    std::vector<double> next(den.size() + 1, 0.0);
    for (std::size_t i = 0; i < den.size(); ++i) {
      next[i] += den[i];
      next[i + 1] += wc * den[i];
    }
    den = next;
  }
  std::vector<StateSpace> ch;
  for (int i = 0; i < m; ++i) ch.push_back(transfer_function({std::pow(wc, order)}, den));
  return diagonal(ch);
}

// Relative error of H^-1(s) H(s) against I at points away from poles and zeros. The normal-form
// transform and the products carry round-off amplified by cond(T); 1e-8 is far below any
// structural error (which would be O(1)) and above cond(T) * n * eps for these systems (~1e-11).
constexpr double kTol = 1e-8;

TEST(PolynomialSS, InverseTimesForwardIsIdentityOnTheHoverLoop) {
  const StateSpace H = hover_closed_loop({0, 1, 2, 8});
  const PolynomialSS Hinv = inverse(H);
  EXPECT_EQ(Hinv.sp.states(), 0);  // sum of relative degrees 3 + 3 + 1 + 2 = 9 = n: no zero dynamics
  for (cd s : {cd(0.3, 1.0), cd(-0.2, 4.0), cd(1.5, -0.5)}) {
    const MatrixXcd E = evaluate(Hinv, s) * evaluate(H, s) - MatrixXcd::Identity(4, 4);
    EXPECT_LE(E.norm(), kTol) << "s = " << s;
  }
}

TEST(PolynomialSS, InverseOfSystemsWithZeroDynamics) {
  std::mt19937 rng(5);
  std::normal_distribution<double> N(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 4 + trial % 4, m = 2;
    MatrixXd A = MatrixXd::NullaryExpr(n, n, [&] { return N(rng); }) - 2.0 * MatrixXd::Identity(n, n);
    MatrixXd B = MatrixXd::NullaryExpr(n, m, [&] { return N(rng); });
    MatrixXd C = MatrixXd::NullaryExpr(m, n, [&] { return N(rng); });
    const StateSpace H = make_state_space(A, B, C, MatrixXd::Zero(m, m));
    const PolynomialSS Hinv = inverse(H);
    // Generic relative degrees are 1: n - 2 zero-dynamics states whose poles are H's zeros.
    EXPECT_EQ(Hinv.sp.states(), n - 2);
    for (cd s : {cd(0.1, 0.7), cd(3.0, 2.0)}) {
      const MatrixXcd E = evaluate(Hinv, s) * evaluate(H, s) - MatrixXcd::Identity(m, m);
      EXPECT_LE(E.norm(), kTol * (1.0 + evaluate(Hinv, s).norm()));
    }
    // The zero dynamics are the transmission zeros.
    Eigen::VectorXcd z = transmission_zeros(H);
    Eigen::VectorXcd q = poles(Hinv.sp);
    ASSERT_EQ(z.size(), q.size());
    for (Eigen::Index i = 0; i < z.size(); ++i) EXPECT_LE((q.array() - z(i)).abs().minCoeff(), 1e-7 * (1.0 + std::abs(z(i))));
  }
}

TEST(PolynomialSS, FilterTimesInverseProperness) {
  const StateSpace H = hover_closed_loop({0, 1, 2, 8});
  // Second-order filters (relative degree 2) against relative degrees up to 3: improper, degree 1.
  const ProperResult second = to_proper(multiply(to_polynomial(filters(2, 5.0, 4)), inverse(H)));
  EXPECT_FALSE(second.proper);
  EXPECT_EQ(second.degree, 1);
  // Third order: proper, not strictly (row degree 0), as the Laurent-series decision says.
  const ProperResult third = to_proper(multiply(to_polynomial(filters(3, 5.0, 4)), inverse(H)));
  EXPECT_TRUE(third.proper);
  EXPECT_FALSE(third.strictly_proper);
  EXPECT_TRUE(is_stable(third.sys));
  const Properness decided = filter_inverse_product_properness({3, 3, 3, 3}, H, static_gain(MatrixXd::Identity(4, 4)));
  EXPECT_EQ(decided.proper, third.proper);
  EXPECT_EQ(decided.strictly_proper, third.strictly_proper);
  // The realisation agrees with the product evaluated pointwise.
  for (cd s : {cd(0.0, 0.5), cd(0.0, 7.0)}) {
    const MatrixXcd direct = evaluate(filters(3, 5.0, 4), s) * evaluate(H, s).inverse();
    EXPECT_LE((evaluate(third.sys, s) - direct).norm(), kTol * (1.0 + direct.norm()));
  }
  // C(0) = I: the DC gain of C H^-1 is H(0)^-1.
  EXPECT_LE((freqresp(third.sys, 0.0) - freqresp(H, 0.0).inverse()).norm(), kTol * freqresp(H, 0.0).inverse().norm());
}

TEST(PolynomialSS, FilterTimesFIsStrictlyProper) {
  // C(s) F(s) = C(s) H^-1(s) C_b (sI - A)^-1 with third-order filters: strictly proper, and C F B = C.
  const StateSpace H = hover_closed_loop({0, 1, 2, 8});
  const StateSpace Heta = make_state_space(H.A, MatrixXd::Identity(9, 9), MatrixXd::Identity(9, 9), MatrixXd::Zero(9, 9));
  PolynomialSS CF = multiply(multiply(to_polynomial(filters(3, 5.0, 4)), inverse(H)),
                             to_polynomial(make_state_space(H.A, MatrixXd::Identity(9, 9), H.C, MatrixXd::Zero(4, 9))));
  const ProperResult r = to_proper(CF);
  EXPECT_TRUE(r.strictly_proper);
  for (cd s : {cd(0.0, 0.5), cd(0.2, 3.0)}) {
    const MatrixXcd CFB = evaluate(r.sys, s) * H.B.cast<cd>();
    EXPECT_LE((CFB - evaluate(filters(3, 5.0, 4), s)).norm(), kTol);
  }
  (void)Heta;
}

TEST(PolynomialSS, InverseRejects) {
  EXPECT_THROW(inverse(make_state_space(MatrixXd::Identity(2, 2) * -1, MatrixXd::Ones(2, 1), MatrixXd::Ones(2, 2),
                                        MatrixXd::Zero(2, 1))),
               std::domain_error);  // not square
  EXPECT_THROW(inverse(transfer_function({1.0, 1.0}, {1.0, 2.0})), std::domain_error);  // D != 0
}

}  // namespace
}  // namespace amcgen
