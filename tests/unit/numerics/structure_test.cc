#include "amcgen/numerics/structure.h"

#include "paper_hover_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <random>
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXcd;
using Eigen::VectorXd;


using test::hover_A;
using test::hover_B;

// Outputs zeta_b = [u v w r] (paper, outputs_paper).
MatrixXd hover_C() {
  MatrixXd C = MatrixXd::Zero(4, 9);
  C(0, 0) = C(1, 1) = C(2, 2) = C(3, 5) = 1;
  return C;
}

StateSpace hover(const MatrixXd& A) { return make_state_space(A, hover_B(), hover_C(), MatrixXd::Zero(4, 4)); }

const std::vector<std::string> kInputs = {"alt", "rol", "pit", "yaw"};

StateSpace chain3() {  // x1' = x2, x2' = x3, x3' = u, y = x1: 1/s^3
  MatrixXd A = MatrixXd::Zero(3, 3);
  A(0, 1) = A(1, 2) = 1;
  MatrixXd B = MatrixXd::Zero(3, 1);
  B(2, 0) = 1;
  MatrixXd C = MatrixXd::Zero(1, 3);
  C(0, 0) = 1;
  return make_state_space(A, B, C, MatrixXd::Zero(1, 1));
}

MatrixXd gaussian_matrix(int r, int c, std::mt19937& gen) {
  std::normal_distribution<double> N(0.0, 1.0);
  MatrixXd M(r, c);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < c; ++j) M(i, j) = N(gen);
  return M;
}

MatrixXd orthogonal_from_gaussian(int n, std::mt19937& gen) {
  const Eigen::HouseholderQR<MatrixXd> qr(gaussian_matrix(n, n, gen));
  return qr.householderQ() * MatrixXd::Identity(n, n);
}

// x -> Q x with Q orthogonal: dense data, every structural zero becomes round-off.
StateSpace rotate(const StateSpace& G, const MatrixXd& Q) {
  return make_state_space(Q * G.A * Q.transpose(), Q * G.B, G.C * Q.transpose(), G.D, G.Ts);
}

// Random square system in normal form with prescribed vector relative degree r: output i is
// the head of an r_i-chain whose tail is driven by a random row of A and of B (r_i = 0:
// y_i = c_i x + d_i u), plus n0 states of internal dynamics that the inputs drive.
StateSpace normal_form(const std::vector<int>& r, int n0, std::mt19937& gen) {
  const int m = static_cast<int>(r.size());
  int n = n0;
  for (int ri : r) n += ri;
  MatrixXd A = MatrixXd::Zero(n, n), B = MatrixXd::Zero(n, m), C = MatrixXd::Zero(m, n),
           D = MatrixXd::Zero(m, m);
  int at = 0;
  for (int i = 0; i < m; ++i) {
    if (r[i] == 0) {
      C.row(i) = gaussian_matrix(1, n, gen);
      D.row(i) = gaussian_matrix(1, m, gen);
      continue;
    }
    C(i, at) = 1;
    for (int j = 0; j + 1 < r[i]; ++j) A(at + j, at + j + 1) = 1;
    A.row(at + r[i] - 1) = gaussian_matrix(1, n, gen);
    B.row(at + r[i] - 1) = gaussian_matrix(1, m, gen);
    at += r[i];
  }
  A.bottomRows(n0) = gaussian_matrix(n0, n, gen);
  B.bottomRows(n0) = gaussian_matrix(n0, m, gen);
  return make_state_space(A, B, C, D);
}

// Every z in `got` matches a distinct element of `want` within tol, and the sizes agree.
void expect_same_set(const VectorXcd& got, const VectorXcd& want, double tol) {
  ASSERT_EQ(got.size(), want.size()) << "got " << got.transpose() << "\nwant " << want.transpose();
  std::vector<bool> used(want.size(), false);
  for (Eigen::Index i = 0; i < got.size(); ++i) {
    Eigen::Index best = -1;
    double dist = INFINITY;
    for (Eigen::Index j = 0; j < want.size(); ++j)
      if (!used[j] && std::abs(got(i) - want(j)) < dist) dist = std::abs(got(i) - want(best = j));
    ASSERT_GE(best, 0);
    used[best] = true;
    EXPECT_LE(dist, tol) << "zero " << got(i) << " vs " << want(best);
  }
}

double system_norm(const StateSpace& G) {
  return std::sqrt(G.A.squaredNorm() + G.B.squaredNorm() + G.C.squaredNorm() + G.D.squaredNorm());
}

// Smallest singular value of the Rosenbrock matrix at z, relative to its norm: ~eps at a
// simple zero.
double rosenbrock_sigma_min(const StateSpace& G, std::complex<double> z) {
  const Eigen::Index n = G.states(), m = G.inputs(), p = G.outputs();
  Eigen::MatrixXcd P(n + p, n + m);
  P << G.A.cast<std::complex<double>>() - z * Eigen::MatrixXcd::Identity(n, n), G.B.cast<std::complex<double>>(),
      G.C.cast<std::complex<double>>(), G.D.cast<std::complex<double>>();
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXcd>(P).singularValues();
  return sv(sv.size() - 1) / sv(0);
}

// ---------------- Markov parameters and relative degrees ----------------

TEST(MarkovParameters, ChainOfIntegratorsIsExact) {
  const auto M = markov_parameters(chain3(), 6);
  ASSERT_EQ(M.size(), 6u);
  // Sparsity makes every product exact: M_3 = C A^2 B = 1, all others exactly 0.
  for (int k = 0; k < 6; ++k) EXPECT_EQ(M[k](0, 0), k == 3 ? 1.0 : 0.0) << "k = " << k;
  EXPECT_TRUE(markov_parameters(chain3(), 0).empty());
  EXPECT_THROW(markov_parameters(chain3(), -1), std::invalid_argument);
}

TEST(MarkovParameters, MatchClosedFormOfSisoTransferFunction) {
  // 1/(s + 2) = sum_k (-2)^{k-1} s^-k: M_k = (-2)^{k-1}, exact in binary.
  const StateSpace G = transfer_function({1}, {1, 2});
  const auto M = markov_parameters(G, 8);
  EXPECT_EQ(M[0](0, 0), 0.0);
  for (int k = 1; k < 8; ++k) EXPECT_EQ(M[k](0, 0), std::pow(-2.0, k - 1));
}

TEST(RelativeDegree, ChainAndFeedthrough) {
  EXPECT_EQ(relative_degrees(chain3()), std::vector<int>{3});
  EXPECT_EQ(decoupling_matrix(chain3())(0, 0), 1.0);
  // Biproper: relative degree 0, decoupling matrix D.
  const StateSpace G = transfer_function({2, 1}, {1, 3});
  EXPECT_EQ(relative_degrees(G), std::vector<int>{0});
  EXPECT_EQ(decoupling_matrix(G)(0, 0), 2.0);
  // Static gain with a zero row: relative degree -1 for that output.
  MatrixXd D(2, 2);
  D << 1, 2, 0, 0;
  EXPECT_EQ(relative_degrees(static_gain(D)), (std::vector<int>{0, -1}));
  EXPECT_THROW(decoupling_matrix(static_gain(D)), std::domain_error);
}

TEST(RelativeDegree, OutputUnaffectedByInputs) {
  // y2 reads a state the input never reaches: relative degree -1 (checked up to k = n).
  MatrixXd A(2, 2), B(2, 1), C(2, 2);
  A << -1, 0, 1, -2;  // x2 is driven by x1 only, x1 by nothing but itself
  B << 0, 0;
  B(1, 0) = 1;        // the input drives x2 only
  C << 0, 1, 1, 0;    // y1 = x2 (r = 1), y2 = x1 (never reached)
  const StateSpace G = make_state_space(A, B, C, MatrixXd::Zero(2, 1));
  EXPECT_EQ(relative_degrees(G), (std::vector<int>{1, -1}));
  try {
    decoupling_matrix(G);
    FAIL() << "expected domain_error";
  } catch (const std::domain_error& e) {
    EXPECT_NE(std::string(e.what()).find("[1]"), std::string::npos) << e.what();
  }
}

TEST(RelativeDegree, HoverModelIsThreeThreeOneOne) {
  const StateSpace H = hover(hover_A());
  EXPECT_EQ(relative_degrees(H), (std::vector<int>{3, 3, 1, 1}));
  // Closed form from the model's chains: u''' = -9.801 q' + ..., v''' = 9.801 p' + ...,
  // so Dec rows u, v are -9.801 B_q and 9.801 B_p; w and r read B directly.
  const MatrixXd B = hover_B();
  MatrixXd expected(4, 4);
  expected.row(0) = -9.8010 * B.row(4);
  expected.row(1) = 9.8010 * B.row(3);
  expected.row(2) = B.row(2);
  expected.row(3) = B.row(5);
  const MatrixXd dec = decoupling_matrix(H);
  // Rows w, r are copies of B (exact); rows u, v come from a few products whose other terms
  // are exact zeros, so they agree to a couple of roundings of each entry.
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(dec(i, j), expected(i, j), 4 * kEps * std::abs(expected(i, j)));
}

TEST(RelativeDegree, InvariantUnderStateFeedback) {
  std::mt19937 gen(20240611);
  const StateSpace H = hover(hover_A());
  const MatrixXd dec = decoupling_matrix(H);
  for (int trial = 0; trial < 5; ++trial) {
    const MatrixXd K = 3.0 * gaussian_matrix(4, 9, gen);
    const StateSpace Hc = hover(hover_A() - hover_B() * K);
    EXPECT_EQ(relative_degrees(Hc), (std::vector<int>{3, 3, 1, 1}));
    // C_i (A - BK)^j B = C_i A^j B for j < r_i; the rows of A - BK that matter are exact
    // copies of A (B's rows u, v, phi, theta are exactly zero), so only reordered roundings.
    const MatrixXd decc = decoupling_matrix(Hc);
    EXPECT_LE((decc - dec).norm(), 16 * kEps * dec.norm()) << decc - dec;
  }
}

TEST(RelativeDegree, InvariantUnderOrthogonalStateTransformation) {
  // Dense coordinates: the zero Markov rows C_i A^j B (j < r_i - 1) are now round-off, not
  // exact zeros, and must still be recognised.
  std::mt19937 gen(7);
  const StateSpace H = hover(hover_A());
  const MatrixXd dec = decoupling_matrix(H);
  for (int trial = 0; trial < 5; ++trial) {
    const StateSpace Hq = rotate(H, orthogonal_from_gaussian(9, gen));
    EXPECT_EQ(relative_degrees(Hq), (std::vector<int>{3, 3, 1, 1}));
    // Forward error of C A^2 B in the rotated data: ~ (3 products + 3 rotations) * n eps
    // * ||C|| ||A||^2 ||B||; 10 n eps covers it.
    const double scale = hover_C().norm() * std::pow(hover_A().norm(), 2) * hover_B().norm();
    EXPECT_LE((decoupling_matrix(Hq) - dec).norm(), 10 * 9 * kEps * scale);
  }
}

TEST(RelativeDegree, ExplicitToleranceIgnoresWeakCouplings) {
  // y = x1 + 1e-9 x2 with x1' = x2, x2' = u: relative degree 1 through the 1e-9 coupling,
  // which the default (round-off) decision keeps; tol = 1e-6 relative to ||C|| ||B|| drops
  // it and finds the relative degree 2 of x1.
  MatrixXd A = MatrixXd::Zero(2, 2), B(2, 1), C(1, 2);
  A(0, 1) = 1;
  B << 0, 1;
  C << 1, 1e-9;
  const StateSpace G = make_state_space(A, B, C, MatrixXd::Zero(1, 1));
  EXPECT_EQ(relative_degrees(G), std::vector<int>{1});
  EXPECT_EQ(relative_degrees(G, 1e-12), std::vector<int>{1});
  EXPECT_EQ(relative_degrees(G, 1e-6), std::vector<int>{2});
  EXPECT_EQ(decoupling_matrix(G, 1e-6)(0, 0), 1.0);
}

// ---------------- transmission zeros ----------------

TEST(TransmissionZeros, SisoKnownZero) {
  const StateSpace G = transfer_function({1, 2}, {1, 4, 3});  // (s+2)/((s+1)(s+3))
  const VectorXcd z = transmission_zeros(G);
  // A simple, well-conditioned zero: backward-stable reduction + QZ give |dz| ~ n eps ||S||.
  expect_same_set(z, VectorXcd::Constant(1, -2.0), 64 * kEps * system_norm(G));
  EXPECT_TRUE(is_minimum_phase(G));
  EXPECT_FALSE(is_minimum_phase(transfer_function({1, -2}, {1, 4, 3})));
}

TEST(TransmissionZeros, NoFiniteZeros) {
  EXPECT_EQ(transmission_zeros(chain3()).size(), 0);
  EXPECT_TRUE(is_minimum_phase(chain3()));
  // Dense coordinates: the order-3 infinite zero would become three spurious eigenvalues of
  // size ~eps^(-1/3) in a QZ of the unreduced pencil; the reduction removes it.
  std::mt19937 gen(3);
  for (int trial = 0; trial < 5; ++trial)
    EXPECT_EQ(transmission_zeros(rotate(chain3(), orthogonal_from_gaussian(3, gen))).size(), 0);
  EXPECT_EQ(transmission_zeros(static_gain(MatrixXd::Identity(2, 2))).size(), 0);
}

TEST(TransmissionZeros, MimoRightHalfPlaneZero) {
  // Skogestad & Postlethwaite, Multivariable Feedback Control, Example 4.11:
  // G(s) = 1/(s+2) [s-1, 4; 4.5, 2(s-1)] has a zero at s = 4 and a pole at -2.
  // Realisation: G = diag(1, 2) + [1; -1.5] [-3, 4] / (s + 2).
  MatrixXd A(1, 1), B(1, 2), C(2, 1), D(2, 2);
  A << -2;
  B << -3, 4;
  C << 1, -1.5;
  D << 1, 0, 0, 2;
  const StateSpace G = make_state_space(A, B, C, D);
  expect_same_set(transmission_zeros(G), VectorXcd::Constant(1, 4.0), 64 * kEps * system_norm(G));
  EXPECT_FALSE(is_minimum_phase(G));
  // Check against the transfer matrix: det G(4) = 0.
  EXPECT_LE(std::abs(evaluate(G, 4.0).determinant()), 64 * kEps * evaluate(G, 4.0).norm());
}

TEST(TransmissionZeros, NonSquareCommonZero) {
  // [ (s+2)/((s+1)(s+3)), (s+2)/((s+4)(s+5)) ] loses rank only at s = -2 (D = 0, wide).
  const StateSpace G = stack_inputs(transfer_function({1, 2}, {1, 4, 3}), transfer_function({1, 2}, {1, 9, 20}));
  expect_same_set(transmission_zeros(G), VectorXcd::Constant(1, -2.0), 256 * kEps * system_norm(G));
  // The tall transpose exercises the dual pass.
  const StateSpace Gt = make_state_space(G.A.transpose(), G.C.transpose(), G.B.transpose(), G.D.transpose());
  expect_same_set(transmission_zeros(Gt), VectorXcd::Constant(1, -2.0), 256 * kEps * system_norm(G));
  // Without a common zero a wide system generically has none.
  const StateSpace H = stack_inputs(transfer_function({1, 2}, {1, 4, 3}), transfer_function({1, 3}, {1, 9, 20}));
  EXPECT_EQ(transmission_zeros(H).size(), 0);
}

TEST(TransmissionZeros, SingularPencilHasNoSpuriousZeros) {
  // G(s) = ones(2,2)/(s+1) has normal rank 1: the square Rosenbrock pencil is singular, so a
  // plain QZ would return arbitrary "eigenvalues"; the Smith zeros are none.
  MatrixXd A(1, 1), B(1, 2), C(2, 1);
  A << -1;
  B << 1, 1;
  C << 1, 1;
  EXPECT_EQ(transmission_zeros(make_state_space(A, B, C, MatrixXd::Zero(2, 2))).size(), 0);
}

TEST(TransmissionZeros, DiscreteMinimumPhase) {
  // (z - 0.5)/(z^2 - 0.25): zero 0.5 inside the unit circle; (z - 1.5)/...: outside.
  const StateSpace G = transfer_function({1, -0.5}, {1, 0, -0.25}, 0.01);
  expect_same_set(transmission_zeros(G), VectorXcd::Constant(1, 0.5), 64 * kEps * system_norm(G));
  EXPECT_TRUE(is_minimum_phase(G));
  EXPECT_FALSE(is_minimum_phase(transfer_function({1, -1.5}, {1, 0, -0.25}, 0.01)));
}

TEST(TransmissionZeros, RandomSquareWithInvertibleD) {
  // With D invertible the zeros are eig(A - B D^-1 C) (an independent computation).
  std::mt19937 gen(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + trial % 6, m = 1 + trial % 3;
    const StateSpace G = make_state_space(gaussian_matrix(n, n, gen), gaussian_matrix(n, m, gen), gaussian_matrix(m, n, gen),
                                          gaussian_matrix(m, m, gen) + 3 * MatrixXd::Identity(m, m));
    const MatrixXd Az = G.A - G.B * G.D.lu().solve(G.C);
    const VectorXcd want = Az.eigenvalues();
    // Random (possibly clustered) eigenvalues: condition up to ~1e4 here; 1e-9 relative.
    expect_same_set(transmission_zeros(G), want, 1e-9 * (1 + Az.norm()));
  }
}

TEST(TransmissionZeros, HoverModelZeroAtOriginPersistsUnderFeedback) {
  // n - sum r_i = 9 - 8 = 1 invariant zero (Dec nonsingular). It is s = 0: psi (state 9)
  // drives nothing and is not among the outputs [u v w r], an unobservable mode at 0.
  const StateSpace H = hover(hover_A());
  const VectorXcd z = transmission_zeros(H);
  ASSERT_EQ(z.size(), 1);
  EXPECT_LE(std::abs(z(0)), 64 * kEps * system_norm(H));
  EXPECT_FALSE(is_minimum_phase(H));  // a zero on the imaginary axis is not minimum phase
  // The Rosenbrock matrix loses rank there and only there (relative sigma_min ~ eps).
  EXPECT_LE(rosenbrock_sigma_min(H, z(0)), 64 * kEps);
  EXPECT_GT(rosenbrock_sigma_min(H, 0.1), 1e-6);
  // The minimal (8-state) realisation has 8 - 8 = 0 zeros: H_b^-1 is a polynomial matrix.
  EXPECT_EQ(transmission_zeros(minimal_realisation(H)).size(), 0);
  // Invariant zeros do not move under state feedback (D = 0). With psi fed back the zero at
  // 0 becomes a transmission zero of A_bc = A_b - B_b K, so C_b A_bc^-1 B_bc is singular for
  // every K that makes A_bc invertible (x = e_psi, w = K e_psi is a null vector of the
  // Rosenbrock matrix at 0): K_des of eq. (22) does not exist for outputs [u v w r].
  std::mt19937 gen(5);
  for (int trial = 0; trial < 3; ++trial) {
    const MatrixXd Abc = hover_A() - hover_B() * gaussian_matrix(4, 9, gen);
    const VectorXcd zc = transmission_zeros(hover(Abc));
    expect_same_set(zc, z, 64 * kEps * system_norm(hover(Abc)));
    const MatrixXd dc = hover_C() * Abc.lu().solve(hover_B());
    const VectorXd sv = Eigen::JacobiSVD<MatrixXd>(dc).singularValues();
    const double kappa = Abc.norm() * Abc.inverse().norm();  // accuracy of the solve
    EXPECT_LE(sv(3), 64 * kEps * kappa * sv(0));
  }
}

// ---------------- Laurent series ----------------

TEST(Laurent, ForwardSeriesIsMarkov) {
  const LaurentSeries L = laurent_series(chain3(), 5);
  EXPECT_EQ(L.top, 0);
  ASSERT_EQ(L.coeffs.size(), 5u);
  EXPECT_EQ(L.coeffs[3](0, 0), 1.0);
  EXPECT_EQ(row_degrees(L), std::vector<int>{-3});
}

TEST(Laurent, InverseOfChainIsCube) {
  const LaurentSeries L = inverse_laurent_series(chain3(), 6);
  EXPECT_EQ(L.top, 3);
  for (int t = 0; t < 6; ++t) EXPECT_EQ(L.coeffs[t](0, 0), t == 0 ? 1.0 : 0.0) << t;
  EXPECT_EQ(row_degrees(L), std::vector<int>{3});
}

TEST(Laurent, InverseClosedFormSiso) {
  // ((s+1)(s+3))/(s+2) = s + 2 - 1/(s+2) = s + 2 - s^-1 + 2 s^-2 - 4 s^-3 + 8 s^-4 - ...
  const LaurentSeries L = inverse_laurent_series(transfer_function({1, 2}, {1, 4, 3}), 7);
  EXPECT_EQ(L.top, 1);
  const double want[] = {1, 2, -1, 2, -4, 8, -16};
  // Each coefficient is a short recursion on integers of size <= 16: a few ulps of 16.
  for (int t = 0; t < 7; ++t) EXPECT_NEAR(L.coeffs[t](0, 0), want[t], 64 * kEps * 16) << t;
}

TEST(Laurent, MultiplyAndRowDegrees) {
  // (s + 1) * (s^-1 - s^-2) = 1 + 0 s^-1 - s^-2.
  LaurentSeries a{1, {MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, 1.0), MatrixXd::Zero(1, 1)}};
  LaurentSeries b{0, {MatrixXd::Zero(1, 1), MatrixXd::Constant(1, 1, 1.0), MatrixXd::Constant(1, 1, -1.0)}};
  const LaurentSeries c = multiply(a, b, 3);
  EXPECT_EQ(c.top, 1);
  EXPECT_EQ(c.coeffs[0](0, 0), 0.0);
  EXPECT_EQ(c.coeffs[1](0, 0), 1.0);
  EXPECT_EQ(c.coeffs[2](0, 0), 0.0);
  EXPECT_EQ(row_degrees(c), std::vector<int>{0});
  EXPECT_EQ(row_degrees(LaurentSeries{2, {MatrixXd::Zero(2, 1)}}), (std::vector<int>{INT_MIN, INT_MIN}));
  EXPECT_EQ(row_degrees(c, 2.0), std::vector<int>{INT_MIN});  // explicit absolute tolerance
  EXPECT_THROW(multiply(a, b, 4), std::invalid_argument);
  LaurentSeries wide{0, {MatrixXd::Zero(2, 2)}};
  EXPECT_THROW(multiply(a, wide, 1), std::invalid_argument);
}

TEST(Laurent, InverseTimesForwardIsIdentity) {
  // Property: for random square systems with random vector relative degree, in dense
  // coordinates, H^-1 H = H H^-1 = I as series: top = max r, coefficient of s^0 = I, the
  // others 0. Error model: the recursion is a sequence of solves with Dec and products, so
  // |error_t| <~ (terms * (n + m)) eps * kappa(Dec) * sum_{a+b=t} ||F_a|| ||M_b||.
  std::mt19937 gen(1234);
  std::uniform_int_distribution<int> rdist(0, 3), mdist(1, 4), n0dist(0, 3);
  for (int trial = 0; trial < 40; ++trial) {
    const int m = mdist(gen);
    std::vector<int> r(m);
    for (int& ri : r) ri = rdist(gen);
    const StateSpace H0 = normal_form(r, n0dist(gen), gen);
    const int n = static_cast<int>(H0.states());
    const StateSpace H = n > 0 ? rotate(H0, orthogonal_from_gaussian(n, gen)) : H0;
    ASSERT_EQ(relative_degrees(H), r) << "trial " << trial;
    const int rmax = *std::max_element(r.begin(), r.end());
    const int terms = rmax + n + 2;
    const LaurentSeries Hi = inverse_laurent_series(H, terms);
    const LaurentSeries Hs = laurent_series(H, terms);
    ASSERT_EQ(Hi.top, rmax);
    const MatrixXd dec = decoupling_matrix(H);
    const double kappa = dec.norm() * dec.inverse().norm();
    for (int order = 0; order < 2; ++order) {
      const LaurentSeries P = order == 0 ? multiply(Hi, Hs, terms) : multiply(Hs, Hi, terms);
      EXPECT_EQ(P.top, rmax);
      for (int t = 0; t < terms; ++t) {
        double scale = 0;
        for (int a = 0; a <= t; ++a)
          scale += order == 0 ? Hi.coeffs[a].norm() * Hs.coeffs[t - a].norm()
                              : Hs.coeffs[a].norm() * Hi.coeffs[t - a].norm();
        const MatrixXd want = t == rmax ? MatrixXd(MatrixXd::Identity(m, m)) : MatrixXd(MatrixXd::Zero(m, m));
        EXPECT_LE((P.coeffs[t] - want).norm(), terms * (n + m) * kEps * kappa * std::max(scale, 1.0))
            << "trial " << trial << " order " << order << " t " << t << " r[0] " << r[0];
      }
    }
  }
}

TEST(Laurent, InverseErrors) {
  // Dec = C B = [1 1; 1 1] is singular.
  MatrixXd B(2, 2);
  B << 1, 1, 1, 1;
  const StateSpace H = make_state_space(-MatrixXd::Identity(2, 2), B, MatrixXd::Identity(2, 2), MatrixXd::Zero(2, 2));
  try {
    inverse_laurent_series(H, 3);
    FAIL() << "expected domain_error";
  } catch (const std::domain_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("singular"), std::string::npos) << what;
    EXPECT_NE(what.find("r = [1, 1]"), std::string::npos) << what;
    EXPECT_NE(what.find("[1, 1; 1, 1]"), std::string::npos) << what;
  }
  EXPECT_THROW(inverse_laurent_series(subsystem(hover(hover_A()), {0, 1, 2}, {0, 1, 2, 3}), 3), std::domain_error);
  EXPECT_THROW(inverse_laurent_series(chain3(), -1), std::invalid_argument);
  MatrixXd D(2, 2);
  D << 1, 0, 0, 0;  // second output dead
  EXPECT_THROW(inverse_laurent_series(static_gain(D), 2), std::domain_error);
}

// ---------------- the properness decision of Sec. 3.2 ----------------

TEST(Properness, PaperFilterOnHoverInverseIsImproper) {
  // C(s) = 25/(s^2 + 6s + 25) I (paper_data.yaml adaptive.C_s): rho = 2 in every channel.
  // H_b^-1 grows like s^3 in every row (Dec^-1 couples every input to the degree-3 outputs
  // u, v), so C H_b^-1 grows like s^1: the paper's condition ||C H_b^-1||_L1 < eps_1 of (23)
  // cannot hold with this C(s).
  const StateSpace H = hover(hover_A());
  const StateSpace I4 = static_gain(MatrixXd::Identity(4, 4));
  const Properness p2 = filter_inverse_product_properness({2, 2, 2, 2}, H, I4, kInputs);
  EXPECT_FALSE(p2.proper);
  EXPECT_FALSE(p2.strictly_proper);
  EXPECT_EQ(p2.row_degree, (std::vector<int>{1, 1, 1, 1}));
  EXPECT_NE(p2.why.find("row 1 (alt): H^-1 W grows like s^3"), std::string::npos) << p2.why;
  EXPECT_NE(p2.why.find("improper (the product grows like s^1)"), std::string::npos) << p2.why;
  std::printf("%s\n", p2.why.c_str());
  // Third-order filters: C H_b^-1 is biproper (degree 0): proper, NOT strictly proper.
  const Properness p3 = filter_inverse_product_properness({3, 3, 3, 3}, H, I4);
  EXPECT_TRUE(p3.proper);
  EXPECT_FALSE(p3.strictly_proper);
  EXPECT_EQ(p3.row_degree, (std::vector<int>{0, 0, 0, 0}));
  const Properness p4 = filter_inverse_product_properness({4, 4, 4, 4}, H, I4);
  EXPECT_TRUE(p4.strictly_proper);
  EXPECT_EQ(p4.row_degree, (std::vector<int>{-1, -1, -1, -1}));
}

TEST(Properness, FilterTimesFOfThePaper) {
  // F(s) = H_b^-1(s) C_b (sI - A_bc)^-1 with A_bc = A_b - B_b K: W = (A_bc, I, C_b, 0).
  // Since H_b^-1 C_b (sI - A_bc)^-1 B_bc = I, F loses one power: degree max r - 1 = 2.
  std::mt19937 gen(99);
  const MatrixXd Abc = hover_A() - hover_B() * gaussian_matrix(4, 9, gen);
  const StateSpace H = hover(Abc);
  const StateSpace W = make_state_space(Abc, MatrixXd::Identity(9, 9), hover_C(), MatrixXd::Zero(4, 9));
  const Properness p2 = filter_inverse_product_properness({2, 2, 2, 2}, H, W, kInputs);
  EXPECT_TRUE(p2.proper);
  EXPECT_FALSE(p2.strictly_proper);
  EXPECT_EQ(p2.row_degree, (std::vector<int>{0, 0, 0, 0}));
  const Properness p3 = filter_inverse_product_properness({3, 3, 3, 3}, H, W, kInputs);
  EXPECT_TRUE(p3.strictly_proper);
  EXPECT_EQ(p3.row_degree, (std::vector<int>{-1, -1, -1, -1}));
  // Mixed filter orders: row degree = 2 - rho_i.
  const Properness pm = filter_inverse_product_properness({1, 2, 3, 4}, H, W);
  EXPECT_EQ(pm.row_degree, (std::vector<int>{1, 0, -1, -2}));
  EXPECT_FALSE(pm.proper);
}

TEST(Properness, CancellationToRoundOffIsRecognised) {
  // W = H: C H^-1 H = C, so row i has degree -rho_i although the leading coefficients of the
  // product are sums that cancel. In dense coordinates they cancel only to round-off; the
  // carried round-off bound must classify them as zero.
  std::mt19937 gen(42);
  const StateSpace H = hover(hover_A());
  for (int trial = 0; trial < 4; ++trial) {
    const StateSpace Hq = trial == 0 ? H : rotate(H, orthogonal_from_gaussian(9, gen));
    const Properness p = filter_inverse_product_properness({0, 1, 2, 3}, Hq, Hq);
    EXPECT_EQ(p.row_degree, (std::vector<int>{0, -1, -2, -3})) << p.why;
    EXPECT_TRUE(p.proper);
    EXPECT_FALSE(p.strictly_proper);
  }
  // Random normal-form systems: same identity.
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<int> r = {trial % 4, (trial + 1) % 3, 2};
    const StateSpace H0 = normal_form(r, 2, gen);
    const StateSpace Hr = rotate(H0, orthogonal_from_gaussian(static_cast<int>(H0.states()), gen));
    const Properness p = filter_inverse_product_properness({1, 1, 1}, Hr, Hr);
    EXPECT_EQ(p.row_degree, (std::vector<int>{-1, -1, -1})) << p.why;
  }
}

TEST(Properness, ZeroRowAndArgumentChecks) {
  // W with a zero column block: H^-1 W has a zero row when W kills it. Take H = I static
  // (H^-1 = I) and W = diag(1/(s+1), 0): row 2 is identically zero.
  const StateSpace H = static_gain(MatrixXd::Identity(2, 2));
  const StateSpace W = diagonal({transfer_function({1}, {1, 1}), static_gain(MatrixXd::Zero(1, 1))});
  const Properness p = filter_inverse_product_properness({0, 0}, H, W);
  EXPECT_EQ(p.row_degree, (std::vector<int>{-1, INT_MIN}));
  EXPECT_TRUE(p.strictly_proper);
  EXPECT_NE(p.why.find("row 2: H^-1 W is identically zero"), std::string::npos) << p.why;
  EXPECT_THROW(filter_inverse_product_properness({0}, H, W), std::invalid_argument);
  EXPECT_THROW(filter_inverse_product_properness({0, -1}, H, W), std::invalid_argument);
  EXPECT_THROW(filter_inverse_product_properness({0, 0}, H, W, {"a"}), std::invalid_argument);
  EXPECT_THROW(filter_inverse_product_properness({0, 0}, H, static_gain(MatrixXd::Identity(3, 3))),
               std::invalid_argument);
}

}  // namespace
}  // namespace amcgen
