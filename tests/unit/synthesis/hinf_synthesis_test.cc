#include "amcgen/synthesis/hinf_synthesis.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "amcgen/model/spec.h"
#include "amcgen/numerics/disk_margin.h"
#include "amcgen/numerics/hinf_norm.h"
#include "amcgen/numerics/riccati.h"
#include "amcgen/synthesis/inner_loop.h"
#include "paper_hover_model.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cd = std::complex<double>;

const std::string kHinfSpec = std::string(AMCGEN_TEST_DATA) + "/../../design/specs/ducted_fan_am_hinf.yaml";

HinfProblem paper_problem() {
  HinfProblem p;
  p.A = test::hover_A();
  p.B = test::hover_B();
  p.C_b = MatrixXd::Zero(4, 9);
  p.C_b(0, 0) = p.C_b(1, 1) = p.C_b(2, 2) = p.C_b(3, 8) = 1.0;  // u, v, w, psi
  p.weights["W_S"] = {{0.5, 1.0}, {1.0, 0.1}};
  p.weights["W_T"] = {{1.0, 10.0}, {0.01, 20.0}};
  p.weights["W_u"] = {{0.25}, {1.0}};
  p.margins = {6.0, 45.0};
  p.spectral_abscissa_max = -0.1;
  return p;
}

MatrixXd unit_lqr(const HinfProblem& p) {
  return lqr(p.A, p.B, MatrixXd::Identity(9, 9), MatrixXd::Identity(4, 4)).K;
}

// J(K) = max_k ||w_k G_k||_inf, certified per weight by hinf_norm.
HinfNorm certified_objective(const HinfProblem& p, const MatrixXd& K) {
  HinfNorm best{0.0, 0.0, 0.0, 0.0, 0};
  for (const auto& [name, w] : p.weights) {
    (void)w;
    const HinfNorm h = hinf_norm(hinf_weighted_channel(p, K, name));
    if (h.lower > best.lower) best = h;
    best.upper = std::max(best.upper, h.upper);
  }
  return best;
}

TEST(HinfAlphaMin, ClosedForms) {
  // 45 deg binds at 6 dB: 2 tan(22.5 deg) = 2 (sqrt2 - 1); a few eps from tan and pow.
  EXPECT_NEAR(hinf_alpha_min({6.0, 45.0}), 2.0 * (std::sqrt(2.0) - 1.0), 8 * kEps);
  // 20 dB binds at 10 deg: g = 10, 2 (g - 1)/(g + 1) = 18/11.
  EXPECT_NEAR(hinf_alpha_min({20.0, 10.0}), 18.0 / 11.0, 8 * kEps);
  // Round trip through disk_from_alpha: the disk meets both, the binding one with equality
  // (to the rounding of pow/log10 and tan/atan: ~1e-13 dB and deg).
  for (const DiskMarginSpec m : {DiskMarginSpec{6.0, 45.0}, DiskMarginSpec{20.0, 10.0}, DiskMarginSpec{3.0, 60.0}}) {
    const DiskMargin d = disk_from_alpha(hinf_alpha_min(m), 0.0);
    EXPECT_GE(d.gain_db, m.gain_db - 1e-12);
    EXPECT_GE(d.phase_deg, m.phase_deg - 1e-12);
    EXPECT_LT(std::min(d.gain_db - m.gain_db, d.phase_deg - m.phase_deg), 1e-12);
  }
  EXPECT_THROW(hinf_alpha_min({0.0, 45.0}), std::invalid_argument);
  EXPECT_THROW(hinf_alpha_min({6.0, 90.0}), std::invalid_argument);
}

// The channels against their definitions at seeded random frequencies: S_i = (I + K (jwI - A)^-1 B)^-1
// computed from the open loop, S_i + T_i = I, and the weight entering as w(jw) I.
TEST(HinfWeightedChannel, MatchesDefinitions) {
  HinfProblem p = paper_problem();
  p.weights = {{"W_S", {{2.0, 1.0}, {1.0, 3.0}}}, {"W_T", {{1.0}, {1.0}}}, {"W_u", {{1.0}, {1.0}}},
               {"W_e", {{1.0}, {1.0}}}};
  const MatrixXd K = unit_lqr(p);
  const StateSpace S = hinf_weighted_channel(p, K, "W_S");
  const StateSpace T = hinf_weighted_channel(p, K, "W_T");
  const StateSpace U = hinf_weighted_channel(p, K, "W_u");
  const StateSpace E = hinf_weighted_channel(p, K, "W_e");
  ASSERT_EQ(U.outputs(), 4);
  ASSERT_EQ(U.inputs(), 9);
  ASSERT_EQ(E.outputs(), 4);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> logw(-2.0, 2.0);
  const MatrixXd Abc = p.A - p.B * K;
  for (int trial = 0; trial < 20; ++trial) {
    const double w = std::pow(10.0, logw(rng));
    const cd s(0.0, w);
    const MatrixXcd Phi = (s * MatrixXcd::Identity(9, 9) - p.A.cast<cd>()).inverse() * p.B.cast<cd>();
    const MatrixXcd Si = (MatrixXcd::Identity(4, 4) + K.cast<cd>() * Phi).inverse();
    const cd ws = (2.0 * s + 1.0) / (s + 3.0);
    const MatrixXcd Gs = freqresp(S, w), Gt = freqresp(T, w);
    // Both sides are products of a few 9 x 9 solves; the open-loop resolvent near the hover
    // model's integrators (|Phi| up to ~1e4 at w = 0.01) costs its condition number: 1e6 eps.
    const double tol = 1e6 * kEps;
    EXPECT_LT((Gs - ws * Si).norm(), tol * (1.0 + Si.norm())) << "w = " << w;
    EXPECT_LT((Gs / ws + Gt - MatrixXcd::Identity(4, 4)).norm(), tol) << "w = " << w;
    const MatrixXcd R = (s * MatrixXcd::Identity(9, 9) - Abc.cast<cd>()).inverse();
    EXPECT_LT((freqresp(U, w) - K.cast<cd>() * R).norm(), tol * (1.0 + (K.cast<cd>() * R).norm())) << "w = " << w;
    EXPECT_LT((freqresp(E, w) - p.C_b.cast<cd>() * R).norm(), tol * (1.0 + R.norm())) << "w = " << w;
  }
}

// The search objective samples the certified norm: on any grid it cannot exceed the bracket's
// upper end, and with the peak frequency in the grid it reaches the lower end.
TEST(HinfGridObjective, WithinTheCertifiedBracket) {
  const HinfProblem p = paper_problem();
  const MatrixXd K = unit_lqr(p);
  const HinfNorm J = certified_objective(p, K);
  ASSERT_LE(J.upper, J.lower * (1.0 + 1e-10));
  std::vector<double> grid = hinf_default_grid();
  // Both evaluate sigma_max(w G(jw)) by Hessenberg solves on different realisations (the grid
  // on A_bc with [B I], the norm on the balanced series connection): they agree to ~1e3 eps
  // (a few n eps times the resolvent's condition number, below 1e2 on the closed loop).
  const double tol = 1e3 * kEps;
  EXPECT_LE(hinf_grid_objective(p, K, grid), J.upper * (1.0 + tol));
  grid.push_back(J.omega);
  const double at_peak = hinf_grid_objective(p, K, grid);
  EXPECT_GE(at_peak, J.lower * (1.0 - tol));
  EXPECT_LE(at_peak, J.upper * (1.0 + tol));
  EXPECT_THROW(hinf_grid_objective(p, K, {-1.0}), std::invalid_argument);
}

TEST(HinfSynthesisErrors, RejectsBadProblems) {
  HinfProblem p = paper_problem();
  p.weights["W_x"] = {{1.0}, {1.0}};
  try {
    hinf_synthesis(p);
    ADD_FAILURE() << "unknown weight accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown weight 'W_x'; allowed: W_S, W_T, W_u, W_e"), std::string::npos)
        << e.what();
  }
  p = paper_problem();
  p.weights["W_S"] = {{1.0}, {1.0, 0.0}};  // 1/s: no H-infinity norm
  EXPECT_THROW(hinf_synthesis(p), std::invalid_argument);
  p = paper_problem();
  p.weights.clear();
  EXPECT_THROW(hinf_synthesis(p), std::invalid_argument);
  p = paper_problem();
  p.spectral_abscissa_max = 0.5;
  EXPECT_THROW(hinf_synthesis(p), std::invalid_argument);
  p = paper_problem();
  HinfOptions o;
  o.extra_starts.push_back(MatrixXd::Zero(4, 8));
  EXPECT_THROW(hinf_synthesis(p, o), std::invalid_argument);
}

// One synthesis of the shipped hinf spec, shared by the tests below.
class PaperHinf : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    spec_ = new Spec(load_spec(kHinfSpec));
    const auto t0 = std::chrono::steady_clock::now();
    result_ = new HinfSynthesis(hinf_synthesis(*spec_));
    seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("hinf synthesis: %.2f s, %d evaluations, J in [%.6g, %.6g] (%s), +-%.2f dB / %.1f deg, "
                "abscissa %.4f, start %s; LQR start J = %.6g\n",
                seconds_, result_->evaluations, result_->norm_lower, result_->norm_upper,
                result_->worst_weight.c_str(), result_->multiloop.gain_db, result_->multiloop.phase_deg,
                result_->spectral_abscissa, result_->start_name.c_str(), result_->starts[0].initial_norm);
  }
  static void TearDownTestSuite() {
    delete spec_;
    delete result_;
  }
  static Spec* spec_;
  static HinfSynthesis* result_;
  static double seconds_;
};
Spec* PaperHinf::spec_ = nullptr;
HinfSynthesis* PaperHinf::result_ = nullptr;
double PaperHinf::seconds_ = 0.0;

TEST_F(PaperHinf, HinfSynthesisMeetsItsMarginConstraint) {
  const HinfSynthesis& r = *result_;
  ASSERT_TRUE(r.feasible) << r.why;
  EXPECT_TRUE(r.why.empty());
  ASSERT_EQ(r.K.rows(), 4);
  ASSERT_EQ(r.K.cols(), 9);
  const HinfProblem p = hinf_problem(*spec_);
  // The margin recomputed from the plant and K alone.
  const StateSpace P = make_state_space(p.A, p.B, MatrixXd::Identity(9, 9), MatrixXd::Zero(9, 4));
  const DiskMarginReport dm = disk_margins(P, r.K);
  EXPECT_GE(dm.multiloop.gain_db, spec_->requirements.disk_margin.gain_db);
  EXPECT_GE(dm.multiloop.phase_deg, spec_->requirements.disk_margin.phase_deg);
  EXPECT_GE(dm.multiloop.gain_db, spec_->inner_loop.margins.gain_db);
  EXPECT_GE(dm.multiloop.phase_deg, spec_->inner_loop.margins.phase_deg);
  EXPECT_EQ(dm.multiloop.alpha, r.multiloop.alpha);
  EXPECT_GE(dm.multiloop.alpha, r.alpha_min);
  // The spectral abscissa from an independent eigen-decomposition.
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(MatrixXd(p.A - p.B * r.K), false).eigenvalues();
  EXPECT_LE(lambda.real().maxCoeff(), *spec_->requirements.spectral_abscissa_max);
  // The certified norm recomputed, and no worse than the LQR start's (the search must improve on it:
  // every round's result is a candidate, and the start itself is one).
  const HinfNorm J = certified_objective(p, r.K);
  EXPECT_EQ(J.lower, r.norm_lower);
  EXPECT_EQ(J.upper, r.norm_upper);
  const MatrixXd K_lqr = unit_lqr(p);
  const StateSpace Pl = make_state_space(p.A, p.B, MatrixXd::Identity(9, 9), MatrixXd::Zero(9, 4));
  const DiskMargin lqr_margin = disk_margins(Pl, K_lqr).multiloop;
  ASSERT_GE(lqr_margin.phase_deg, 45.0);  // the LQR start is feasible, so the comparison is fair
  ASSERT_TRUE(r.starts[0].initial_feasible);
  const HinfNorm J_lqr = certified_objective(p, K_lqr);
  EXPECT_EQ(r.starts[0].initial_norm, J_lqr.lower);
  EXPECT_LE(r.norm_upper, J_lqr.lower);
  // The search does reduce the norm (measured: 0.702 against the LQR start's 0.987); 10% is far
  // above the run-to-run spread of the local searches (0.702 to 0.704 over the four starts).
  EXPECT_LT(r.norm_upper, 0.9 * J_lqr.lower);
  EXPECT_GT(r.evaluations, 0);
  std::printf("LQR(I, I) start: J = %.6g, +-%.2f dB / %.1f deg\n", J_lqr.lower, lqr_margin.gain_db,
              lqr_margin.phase_deg);
}

// inner_loop_gain of a hinf spec is the synthesis's K, bit for bit. (How long the cache hit takes is
// a timing, not a unit-test property; the synthesis time is printed above.)
TEST_F(PaperHinf, InnerLoopGainIsTheSynthesisGain) {
  const MatrixXd K = inner_loop_gain(*spec_);
  EXPECT_EQ(K, result_->K);
}

// alpha_min(60 dB) = 1.996, against the ceiling alpha < 2 that S_i(inf) = I imposes
// (mu(S_i - I/2) -> 1/2 as w -> inf): the disk would have to hold at every frequency to 0.2%.
// One synthesis serves both checks: the result's why, then inner_loop_gain's throw (a cache hit).
TEST(HinfSynthesis, ImpossibleMarginIsRefusedWithWhy) {
  Spec spec = load_spec(kHinfSpec);
  spec.inner_loop.margins.gain_db = 60.0;
  const HinfSynthesis r = hinf_synthesis(spec);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.why.find("no start met the constraints: multiloop disk margin >= 60 dB / 45 deg (best reached"),
            std::string::npos)
      << r.why;
  EXPECT_LT(r.multiloop.alpha, r.alpha_min);
  // The reported best is the certified margin of the returned gain.
  const HinfProblem p = hinf_problem(spec);
  const StateSpace P = make_state_space(p.A, p.B, MatrixXd::Identity(9, 9), MatrixXd::Zero(9, 4));
  EXPECT_EQ(disk_margins(P, r.K).multiloop.alpha, r.multiloop.alpha);
  try {
    inner_loop_gain(spec);
    ADD_FAILURE() << "an impossible margin was accepted";
  } catch (const std::domain_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("inner_loop.method hinf: hinf_synthesis: no start met the constraints: multiloop disk "
                        "margin >= 60 dB"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find(kHinfSpec), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace amcgen
