#include "amcgen/ident/hover_fit.h"

#include <gtest/gtest.h>

#include "paper_hover_model.h"

namespace amcgen {
namespace {

HoverModel paper_model() {
  HoverModel h;
  h.A = test::hover_A();
  h.B = test::hover_B();
  h.states = {"u", "v", "w", "p", "q", "r", "phi", "theta", "psi"};
  h.inputs = {"alt", "rol", "pit", "yaw"};
  h.outputs = {"u", "v", "w", "psi"};
  return h;
}

// The exact response of a model on 0.1-15 rad/s, with coherence 0.99 wherever it is not zero.
FrequencyResponse exact_response(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  FrequencyResponse fr;
  fr.dt = 0.0025;
  for (int k = 0; k < 45; ++k) fr.omega.push_back(0.1 * std::pow(150.0, k / 44.0));
  for (std::size_t k = 0; k < fr.omega.size(); ++k) {
    fr.H.push_back(model_response(A, B, fr, k));
    fr.H_mu.push_back(Eigen::MatrixXcd::Zero(9, 4));
    fr.coherence.push_back((fr.H.back().array().abs() > 0.0).cast<double>() * 0.99);
  }
  return fr;
}

// Every free entry scaled by 1.2 or 0.85 in turn: a start well away from the truth.
HoverModel perturbed(HoverModel h) {
  int k = 0;
  for (Eigen::Index i = 0; i < 6; ++i) {
    for (Eigen::Index j = 0; j < 9; ++j)
      if (h.A(i, j) != 0.0) h.A(i, j) *= (k++ % 2) ? 0.85 : 1.2;
    for (Eigen::Index j = 0; j < 4; ++j)
      if (h.B(i, j) != 0.0) h.B(i, j) *= (k++ % 2) ? 0.85 : 1.2;
  }
  return h;
}

TEST(HoverFit, RecoversTheModelFromItsExactResponseAndKeepsTheKinematicRows) {
  const HoverModel truth = paper_model(), start = perturbed(truth);
  const HoverFit fit = fit_hover_model(start, exact_response(truth.A, truth.B), FitOptions{}, "test");
  EXPECT_EQ(fit.parameters.size(), 26u);  // the nonzeros of rows u..r of A (15) and of B (11)
  EXPECT_TRUE(fit.excluded.empty());
  EXPECT_LT(fit.cost, 1e-6);
  EXPECT_GT(fit.cost_start, 10.0);
  for (const FitParameter& p : fit.parameters) {
    const double truth_value = (p.in_B ? truth.B : truth.A)(p.row, p.col);
    // The data are exact: the minimum is the truth, reached to the optimiser's tolerance amplified by
    // the conditioning of the weakest entries (1e-4 of -0.0012).
    EXPECT_NEAR(p.value, truth_value, 1e-4 * std::abs(truth_value) + 1e-7) << p.name;
  }
  EXPECT_EQ(fit.A.bottomRows(3), truth.A.bottomRows(3));  // phi' = p, theta' = q, psi' = r: fixed
  EXPECT_EQ(fit.B.bottomRows(3), truth.B.bottomRows(3));
}

TEST(HoverFit, DropsAPairItsStructureCannotFollow) {
  const HoverModel truth = paper_model();
  FrequencyResponse fr = exact_response(truth.A, truth.B);
  for (auto& H : fr.H) H(0, 3) = 1.0;  // u from yaw: a flat response no entry of the model produces
  for (auto& g : fr.coherence) g(0, 3) = 0.99;
  const HoverFit fit = fit_hover_model(perturbed(truth), fr, FitOptions{}, "test");
  ASSERT_EQ(fit.excluded.size(), 1u);
  EXPECT_EQ(fit.excluded[0].state, 0);
  EXPECT_EQ(fit.excluded[0].input, 3);
  EXPECT_GT(fit.excluded[0].cost, FitOptions{}.max_channel_cost);
  EXPECT_NEAR(fit.B(3, 1), truth.B(3, 1), 1e-4 * std::abs(truth.B(3, 1)));
}

TEST(HoverFit, RefusesAnInputWithNoCoherentResponse) {
  const HoverModel truth = paper_model();
  FrequencyResponse fr = exact_response(truth.A, truth.B);
  for (auto& g : fr.coherence) g.col(1).setConstant(0.3);  // nothing heard from rol
  try {
    fit_hover_model(truth, fr, FitOptions{}, "a.csv");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "a.csv");
    EXPECT_NE(std::string(e.what()).find("input 'rol'"), std::string::npos) << e.what();
  }
}

TEST(HoverFit, FlagsAParameterTheDataDoNotDetermine) {
  // Without the response of w to yaw, B(w,yaw) = -0.0015 shows in no fitted pair: the cost does not
  // depend on it (insensitivity infinite), while the others are determined by the exact data.
  const HoverModel truth = paper_model();
  FrequencyResponse fr = exact_response(truth.A, truth.B);
  for (auto& g : fr.coherence) g(2, 3) = 0.0;
  const HoverFit fit = fit_hover_model(truth, fr, FitOptions{}, "test");
  for (const FitParameter& p : fit.parameters)
    if (p.name == "B(w,yaw)") {
      EXPECT_TRUE(p.insensitive);
      EXPECT_TRUE(std::isinf(p.insensitivity_percent));
    } else if (p.name == "B(p,rol)") {
      EXPECT_FALSE(p.insensitive);
      EXPECT_FALSE(p.correlated);
    }
}

}  // namespace
}  // namespace amcgen
