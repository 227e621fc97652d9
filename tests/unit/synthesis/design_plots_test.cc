#include "amcgen/synthesis/design_plots.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "amcgen/model/spec.h"
#include "paper_hover_model.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

namespace fs = std::filesystem;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cplx = std::complex<double>;
constexpr double kDeg = 180.0 / M_PI;

const AdaptiveDesign& default_design() {
  static const AdaptiveDesign d =
      design_adaptive(load_spec(std::string(AMCGEN_SOURCE_DIR) + "/design/specs/ducted_fan_am.yaml"));
  return d;
}
const AdaptiveDesign& paper_design() {
  static const AdaptiveDesign d =
      design_adaptive(load_spec(std::string(AMCGEN_SOURCE_DIR) + "/design/specs/paper_as_published.yaml"));
  return d;
}

double norm2(const MatrixXcd& M) { return Eigen::JacobiSVD<MatrixXcd>(M).singularValues()(0); }

// sigma_max from the largest eigenvalue of the Gram matrix: an algorithm independent of the
// Jacobi SVD under test.
double gram_sigma_max(const MatrixXcd& G) {
  const MatrixXcd gram = G.adjoint() * G;
  return std::sqrt(Eigen::SelfAdjointEigenSolver<MatrixXcd>(gram, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff());
}

// G(jw) = C (jw I - A)^-1 B by a dense LU solve (not the Hessenberg evaluator under test).
MatrixXcd dense_response(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double w) {
  const MatrixXcd R = cplx(0.0, w) * MatrixXcd::Identity(A.rows(), A.rows()) - A.cast<cplx>();
  return C.cast<cplx>() * R.partialPivLu().solve(B.cast<cplx>());
}

std::vector<double> log_grid(double lo, double hi, int n) {
  std::vector<double> w;
  for (int k = 0; k < n; ++k) w.push_back(std::pow(10.0, std::log10(lo) + (std::log10(hi) - std::log10(lo)) * k / (n - 1)));
  return w;
}

TEST(DesignPlots, LoopSingularValuesEqualAnIndependentSvd) {
  const AdaptiveDesign& d = default_design();
  // The paper's A_b, not the A_bc + B_bc K the unit rebuilds, so the reconstruction is tested too.
  const MatrixXd A = test::hover_A(), B = test::hover_B();
  ASSERT_EQ(d.B_bc, B);
  std::mt19937 rng(20261212);
  std::uniform_real_distribution<double> logw(-2.0, 3.0);
  std::vector<double> w;
  for (int k = 0; k < 12; ++k) w.push_back(std::pow(10.0, logw(rng)));
  const FrequencyData L = loop_singular_values(d, w);
  ASSERT_EQ(L.names.size(), 4u);
  const MatrixXcd I = MatrixXcd::Identity(4, 4);
  for (std::size_t k = 0; k < w.size(); ++k) {
    const MatrixXcd G = dense_response(A, B, d.K, w[k]);
    const MatrixXcd Rinv = cplx(0.0, w[k]) * MatrixXcd::Identity(9, 9) - A.cast<cplx>();
    const double r = 1.0 / Eigen::JacobiSVD<MatrixXcd>(Rinv).singularValues()(8);  // ||(jwI - A)^-1||
    const double kappa = norm2(Rinv) * r;
    // Both evaluations are backward stable solves with error <~ n eps kappa ||K|| r ||B||; the
    // rebuilt A_b is off by <= eps |B| |K| per entry, which moves G by <= ||K|| r^2 ||B|| ||dA||.
    // Weyl's inequality then bounds each singular value's change by the matrix error.
    const double dA = 9.0 * kEps * norm2(B.cast<cplx>()) * norm2(d.K.cast<cplx>());
    const double tol_G = 100.0 * kEps * kappa * d.K.norm() * r * B.norm() + d.K.norm() * r * r * B.norm() * dA +
                         100.0 * kEps * norm2(G);
    EXPECT_NEAR(L.columns[0][k], gram_sigma_max(G), tol_G) << "w = " << w[k];
    EXPECT_NEAR(L.columns[1][k], 1.0 / gram_sigma_max(G.inverse()), tol_G) << "w = " << w[k];
    const MatrixXcd S = (I + G).inverse();
    // S moves by ||S||^2 ||dG|| to first order; T = I - S moves as much.
    const double s = norm2(S);
    const double tol_S = 4.0 * s * s * tol_G + 100.0 * kEps * s;
    EXPECT_NEAR(L.columns[2][k], gram_sigma_max(S), tol_S) << "w = " << w[k];
    EXPECT_NEAR(L.columns[3][k], gram_sigma_max(G * S), tol_S + 100.0 * kEps * s * norm2(G)) << "w = " << w[k];
  }

  // Closed loop at the same frequencies: every singular value, in descending order.
  const FrequencyData H = closed_loop_singular_values(d, w);
  ASSERT_EQ(H.names.size(), 4u);
  for (std::size_t k = 0; k < w.size(); ++k) {
    const MatrixXcd G = dense_response(d.A_bc, d.B_bc, d.C_b, w[k]);
    const MatrixXcd R = cplx(0.0, w[k]) * MatrixXcd::Identity(9, 9) - d.A_bc.cast<cplx>();
    const double r = 1.0 / Eigen::JacobiSVD<MatrixXcd>(R).singularValues()(8);
    const double tol = 100.0 * kEps * (norm2(R) * r * d.C_b.norm() * r * d.B_bc.norm() + norm2(G));
    const Eigen::VectorXd e =
        Eigen::SelfAdjointEigenSolver<MatrixXcd>(MatrixXcd(G.adjoint() * G), Eigen::EigenvaluesOnly).eigenvalues();
    for (int i = 0; i < 4; ++i) {
      // Gram eigenvalues carry absolute error ~ eps sigma_max^2, i.e. eps sigma_max^2 / (2 sigma_i) in sigma_i.
      const double sigma = std::sqrt(std::max(e(3 - i), 0.0));
      EXPECT_NEAR(H.columns[static_cast<std::size_t>(i)][k], sigma,
                  tol + 100.0 * kEps * norm2(G) * norm2(G) / std::max(sigma, 1e-300))
          << "w = " << w[k] << " i = " << i;
      if (i > 0) {
        EXPECT_LE(H.columns[static_cast<std::size_t>(i)][k], H.columns[static_cast<std::size_t>(i - 1)][k]);
      }
    }
  }
}

TEST(DesignPlots, ClosedLoopApproachesDcGain) {
  const AdaptiveDesign& d = default_design();
  const MatrixXd Ainv = d.A_bc.inverse();
  const MatrixXd H0 = -d.C_b * Ainv * d.B_bc;
  const Eigen::VectorXd s0 = Eigen::JacobiSVD<MatrixXd>(H0).singularValues();
  const double w = 1e-6;
  const FrequencyData H = closed_loop_singular_values(d, {0.0, w});
  // H(jw) - H(0) = -jw C A^-1 (jwI - A)^-1 B exactly, so |sigma_i(H(jw)) - sigma_i(H(0))| <=
  // w ||C|| ||A^-1|| ||(jwI - A)^-1|| ||B|| (Weyl); at w = 0 only rounding, <= 100 eps kappa(A) ||C|| ||A^-1|| ||B||.
  const MatrixXcd R = cplx(0.0, w) * MatrixXcd::Identity(9, 9) - d.A_bc.cast<cplx>();
  const double r = 1.0 / Eigen::JacobiSVD<MatrixXcd>(R).singularValues()(8);
  const double a_inv = Eigen::JacobiSVD<MatrixXd>(Ainv).singularValues()(0);
  const double a = Eigen::JacobiSVD<MatrixXd>(d.A_bc).singularValues()(0);
  const double cb = d.C_b.norm() * d.B_bc.norm();
  const double tol_round = 100.0 * kEps * a * a_inv * cb * a_inv;
  const double tol_w = w * cb * a_inv * r + tol_round;
  ASSERT_LT(tol_w, 1e-3 * s0(3)) << "the bound must be tight enough to mean something";
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(H.columns[static_cast<std::size_t>(i)][0], s0(i), tol_round) << i;
    EXPECT_NEAR(H.columns[static_cast<std::size_t>(i)][1], s0(i), tol_w) << i;
  }
}

TEST(DesignPlots, FilterBodeClosedForms) {
  // 1/(s + 1) at w = 1: |1/(1 + j)| = 1/sqrt2 = -10 log10(2) dB, arg = -45 deg. Horner and the
  // root -1 are exact here; log10/atan2 are correct to a few ulps of their results.
  FilterChannels first{{{1.0}}, {{1.0, 1.0}}};
  const FrequencyData f = filter_bode(first, {1.0});
  ASSERT_EQ(f.names.size(), 2u);
  EXPECT_NEAR(f.columns[0][0], -10.0 * std::log10(2.0), 8.0 * kEps * 3.02);
  EXPECT_NEAR(f.columns[1][0], -45.0, 8.0 * kEps * 45.0);
  EXPECT_NEAR(f.columns[0][0], -3.0103, 5e-5);  // the familiar rounded value

  // The all-pass (1 - s)/(1 + s): 0 dB, phase -2 atan(w), continuous from 0 to -180 deg; the
  // right-half-plane zero and the negative leading coefficient exercise the branch choice.
  const std::vector<double> w = log_grid(1e-2, 1e3, 60);
  FilterChannels allpass{{{-1.0, 1.0}}, {{1.0, 1.0}}};
  const FrequencyData a = filter_bode(allpass, w);
  for (std::size_t k = 0; k < w.size(); ++k) {
    EXPECT_NEAR(a.columns[0][k], 0.0, 8.0 * kEps * 8.7) << w[k];
    EXPECT_NEAR(a.columns[1][k], -2.0 * std::atan(w[k]) * kDeg, 16.0 * kEps * 180.0) << w[k];
  }

  // The default third-order filter 1000/((s + 10)(s^2 + 14 s + 100)), two channels: its phase is
  // -atan(w/10) - atan2(14 w, 100 - w^2), continuous down to -270 deg. The roots come from the
  // companion matrix with backward error ~ eps ||comp||_F (~1e3); each factor's argument moves by
  // at most |dr| / |Re r| (Re r = -7 or -10), so 100 eps ||comp||_F / 7 bounds the phase error.
  const auto [num, den] = lowpass(3, 10.0, 0.7);
  const FrequencyData c = filter_bode(FilterChannels{{num, num}, {den, den}}, w);
  ASSERT_EQ(c.names.size(), 4u);
  const double tol_rad = 100.0 * kEps * 1005.0 / 7.0;
  for (std::size_t k = 0; k < w.size(); ++k) {
    const double phase = -std::atan(w[k] / 10.0) - std::atan2(14.0 * w[k], 100.0 - w[k] * w[k]);
    const double mag = 1000.0 / (std::hypot(10.0, w[k]) * std::hypot(100.0 - w[k] * w[k], 14.0 * w[k]));
    for (int ch = 0; ch < 2; ++ch) {
      EXPECT_NEAR(c.columns[2 * ch + 1][k], phase * kDeg, tol_rad * kDeg) << w[k];
      // Relative error of |num| / |den| ~ 8 eps (Horner with 4 coefficients), times 20/ln 10 in dB.
      EXPECT_NEAR(c.columns[2 * ch][k], 20.0 * std::log10(mag), 16.0 * kEps * 8.7 * (1.0 + std::abs(std::log10(mag))))
          << w[k];
    }
  }
  EXPECT_LT(c.columns[1].back(), -260.0);  // unwrapped, not folded back to +90

  EXPECT_THROW(filter_bode(FilterChannels{{{1.0}}, {}}, w), std::invalid_argument);
  EXPECT_THROW(filter_bode(FilterChannels{{{1.0}}, {{0.0}}}, w), std::invalid_argument);
  EXPECT_THROW(filter_bode(first, {-1.0}), std::invalid_argument);
}

TEST(DesignPlots, FilterTimesInverseOfHb) {
  const AdaptiveDesign& d = default_design();
  const std::vector<double> w = {0.05, 1.0, 30.0};
  const FrequencyData f = filter_hb_inverse_singular_values(d, w);
  for (std::size_t k = 0; k < w.size(); ++k) {
    const MatrixXcd H = dense_response(d.A_bc, d.B_bc, d.C_b, w[k]);
    MatrixXcd C = MatrixXcd::Zero(4, 4);
    for (int i = 0; i < 4; ++i) {
      cplx n = 0.0, q = 0.0;
      for (double x : d.filter.num[static_cast<std::size_t>(i)]) n = n * cplx(0.0, w[k]) + x;
      for (double x : d.filter.den[static_cast<std::size_t>(i)]) q = q * cplx(0.0, w[k]) + x;
      C(i, i) = n / q;
    }
    const MatrixXcd X = C * H.inverse();
    const Eigen::VectorXd s = Eigen::JacobiSVD<MatrixXcd>(X).singularValues();
    // Inverting H costs kappa(H) eps in relative terms; the unit never inverts, so the oracle's
    // error dominates: 1000 kappa(H) eps relative.
    const Eigen::VectorXd sh = Eigen::JacobiSVD<MatrixXcd>(H).singularValues();
    const double rel = 1000.0 * kEps * sh(0) / sh(3);
    EXPECT_NEAR(f.columns[0][k], s(0), rel * s(0)) << w[k];
    EXPECT_NEAR(f.columns[1][k], s(3), rel * s(0)) << w[k];
  }
}

TEST(DesignPlots, CrossoversAreZeroDbPoints) {
  const AdaptiveDesign& d = default_design();
  const std::vector<double> w = log_grid(1e-2, 1e3, 400);
  const LoopCrossovers c = loop_crossovers(d, w);
  ASSERT_FALSE(c.sigma_max.empty());
  ASSERT_FALSE(c.sigma_min.empty());
  std::vector<double> at = c.sigma_max;
  at.insert(at.end(), c.sigma_min.begin(), c.sigma_min.end());
  const FrequencyData L = loop_singular_values(d, at);
  for (std::size_t k = 0; k < at.size(); ++k) {
    const bool is_max = k < c.sigma_max.size();
    // Bisection leaves w within 4 eps (relative): sigma moves by |d log sigma / d log w| * 4 eps,
    // with the slope <= 3 for this loop (a third-order roll-off at most); the evaluation rounds at
    // ~100 eps kappa(jwI - A_b) with kappa < 1e3 on this model.
    EXPECT_NEAR(L.columns[is_max ? 0 : 1][k], 1.0, 12.0 * kEps + 1e5 * kEps) << at[k];
  }
  // The grid carries the crossovers and the multiloop margin's critical frequency.
  const std::vector<double> g = design_frequency_grid(d);
  EXPECT_GE(g.size(), 400u + at.size());
  for (double x : at) EXPECT_NE(std::find(g.begin(), g.end(), x), g.end());
  const double wc = d.margins["multiloop"]["omega"].get<double>();
  EXPECT_NE(std::find(g.begin(), g.end(), wc), g.end());
  EXPECT_TRUE(std::is_sorted(g.begin(), g.end()));
  EXPECT_EQ(g.front(), 1e-2);
  EXPECT_EQ(g.back(), 1e3);
  EXPECT_THROW(loop_crossovers(d, {1.0, 0.5}), std::invalid_argument);
  EXPECT_THROW(design_frequency_grid(d, 1.0, 0.5), std::invalid_argument);
}

TEST(DesignPlots, DiskMarginCurveMinimumIsTheDesignMargin) {
  const AdaptiveDesign& d = default_design();
  const double alpha = d.margins["multiloop"]["alpha"].get<double>();
  const double wc = d.margins["multiloop"]["omega"].get<double>();
  // mu's D-scaling bound is solved to ~1e-6 relative at worst (BOBYQA's stall, disk_margin.h), so
  // two evaluations of 1/mu at the same w agree to that.
  const double rel = 1e-6;

  // Plain grid: the true minimum lies within a grid step of the grid's minimum, where a smooth
  // curve changes by less than its larger step to a neighbour.
  const std::vector<double> w = log_grid(1e-2, 1e3, 400);
  const FrequencyData M = disk_margin_vs_frequency(d, w);
  ASSERT_EQ(M.names.size(), 3u + 8u);
  std::size_t k = 0;
  for (std::size_t j = 1; j < w.size(); ++j)
    if (M.columns[0][j] < M.columns[0][k]) k = j;
  ASSERT_GT(k, 0u);
  ASSERT_LT(k, w.size() - 1);
  const double step = std::max(std::abs(M.columns[0][k + 1] - M.columns[0][k]), std::abs(M.columns[0][k - 1] - M.columns[0][k]));
  EXPECT_GE(M.columns[0][k], alpha * (1.0 - rel));  // the design's margin is the infimum
  EXPECT_LE(M.columns[0][k], alpha + step);
  EXPECT_LT(step, 0.01 * alpha) << "the grid resolves the minimum";
  EXPECT_GE(wc, w[k - 1]);
  EXPECT_LE(wc, w[k + 1]);

  // The design grid holds the critical frequency: there the curve equals the design's margin.
  const std::vector<double> g = design_frequency_grid(d);
  const FrequencyData Mg = disk_margin_vs_frequency(d, g);
  const std::size_t kc = static_cast<std::size_t>(std::find(g.begin(), g.end(), wc) - g.begin());
  ASSERT_LT(kc, g.size());
  EXPECT_NEAR(Mg.columns[0][kc], alpha, rel * alpha);
  double lowest = Mg.columns[0][0];
  for (double x : Mg.columns[0]) lowest = std::min(lowest, x);
  EXPECT_NEAR(lowest, alpha, rel * alpha);
  EXPECT_NEAR(Mg.columns[1][kc], d.margins["multiloop"]["gain_db"].get<double>(), 1e-4);  // d gain / d alpha ~ 10 dB here
  EXPECT_NEAR(Mg.columns[2][kc], d.margins["multiloop"]["phase_deg"].get<double>(), 1e-4);

  // mu(M) >= max_i |M_ii| (a diagonal similarity keeps the diagonal, and sigma_max >= any entry),
  // so the multiloop margin never exceeds a loop-at-a-time one. Phase = 2 atan(alpha / 2) has slope
  // <= 1 rad per unit alpha, so rounding (100 eps relative in alpha, alpha < 2) moves it < 200 eps rad.
  for (std::size_t j = 0; j < g.size(); ++j)
    for (std::size_t i = 0; i < 4; ++i)
      EXPECT_LE(Mg.columns[2][j], Mg.columns[7 + i][j] + 200.0 * kEps * kDeg) << g[j] << " loop " << i;
}

// A fresh folder per test, removed afterwards.
class DesignPlotsFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           fmt::format("amcgen_design_plots_{}_{}", getpid(), ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Rows of a .dat file, each checked to have `cols` numbers.
std::size_t dat_rows(const fs::path& p, std::size_t cols) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  std::string line;
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string cell;
    std::size_t n = 0;
    while (ls >> cell) {
      char* end = nullptr;
      std::strtod(cell.c_str(), &end);
      EXPECT_EQ(*end, '\0') << p << ": " << cell;
      ++n;
    }
    EXPECT_EQ(n, cols) << p << ": " << line;
    ++rows;
  }
  return rows;
}

bool gnuplot_present() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

const std::vector<std::pair<std::string, std::size_t>> kDat = {{"loop_singular_values", 5},
                                                               {"closed_loop_singular_values", 5},
                                                               {"filter_bode", 9},
                                                               {"filter_hb_inverse_singular_values", 3},
                                                               {"disk_margin", 12}};
const std::vector<std::string> kPng = {"loop_singular_values", "closed_loop_singular_values", "filter_bode",
                                       "disk_margin"};

TEST_F(DesignPlotsFiles, WritesDataFiguresAndSection) {
  const AdaptiveDesign& d = default_design();
  std::vector<std::string> warnings;
  const std::string md = write_design_plots(d, dir_.string(), "gnuplot", &warnings);
  const std::size_t n = design_frequency_grid(d).size();
  for (const auto& [name, cols] : kDat) EXPECT_EQ(dat_rows(dir_ / "plots" / (name + ".dat"), cols), n) << name;
  EXPECT_EQ(md.rfind("\n## Plots\n", 0), 0u) << md;
  EXPECT_NE(md.find("levels off"), std::string::npos) << "C H_b^-1 is proper for the default filter:\n" << md;
  for (const char* what : {"Crossover", "Peak input sensitivity", "Minimum margin", "DC gain", "bandwidths"})
    EXPECT_NE(md.find(what), std::string::npos) << what << " in\n" << md;
  if (gnuplot_present()) {
    EXPECT_TRUE(warnings.empty()) << warnings.front();
    for (const auto& name : kPng) {
      EXPECT_GT(fs::file_size(dir_ / (name + ".png")), 1000u) << name;
      EXPECT_NE(md.find("![](" + name + ".png)"), std::string::npos) << name;
    }
  }
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();

  // Deterministic: a second run writes byte-identical data.
  const std::string first = slurp(dir_ / "plots" / "disk_margin.dat");
  write_design_plots(d, dir_.string(), "no-such-gnuplot-here");
  EXPECT_EQ(slurp(dir_ / "plots" / "disk_margin.dat"), first);
}

TEST_F(DesignPlotsFiles, WithoutGnuplotTheDataAndTheSectionRemain) {
  std::vector<std::string> warnings;
  const std::string md = write_design_plots(default_design(), dir_.string(), (dir_ / "no-such-gnuplot").string(), &warnings);
  EXPECT_EQ(warnings.size(), kPng.size());
  for (const auto& wmsg : warnings) EXPECT_NE(wmsg.find("cannot run"), std::string::npos) << wmsg;
  for (const auto& name : kPng) {
    EXPECT_FALSE(fs::exists(dir_ / (name + ".png"))) << name;
    EXPECT_FALSE(fs::exists(dir_ / (name + ".png.tmp"))) << name;
    EXPECT_TRUE(fs::exists(dir_ / "plots" / (name + ".gp"))) << name;
    EXPECT_EQ(md.find("![](" + name + ".png)"), std::string::npos) << name;
  }
  for (const auto& [name, cols] : kDat) EXPECT_GT(dat_rows(dir_ / "plots" / (name + ".dat"), cols), 400u) << name;
  EXPECT_NE(md.find("not drawn"), std::string::npos);
}

TEST_F(DesignPlotsFiles, AFailingDesignGetsItsPlots) {
  // The paper as published: H_b(0) is singular (r has no DC gain), C H_b^-1 improper.
  const AdaptiveDesign& d = paper_design();
  ASSERT_FALSE(d.pass);
  const std::string md = write_design_plots(d, dir_.string(), "no-such-gnuplot-here");
  for (const auto& [name, cols] : kDat) EXPECT_GT(dat_rows(dir_ / "plots" / (name + ".dat"), cols), 400u) << name;
  EXPECT_NE(md.find("still rises by 20 dB a decade"), std::string::npos) << md;
  const FrequencyData H = closed_loop_singular_values(d, {1e-6, 1e-3});
  EXPECT_LT(H.columns[3][0], 1e-2 * H.columns[3][1]) << "sigma_min(H_b) falls with w: H_b(0) singular";
}

TEST(DesignPlots, RejectsBadInput) {
  AdaptiveDesign empty;
  EXPECT_THROW(loop_singular_values(empty, {1.0}), std::invalid_argument);
  EXPECT_THROW(write_design_plots(empty, "/nonexistent"), std::invalid_argument);
  EXPECT_THROW(loop_singular_values(default_design(), {std::nan("")}), std::invalid_argument);
  EXPECT_THROW(disk_margin_vs_frequency(default_design(), {-1.0}), std::invalid_argument);
  FrequencyData f{{1.0, 2.0}, {{1.0}}, {"x"}};
  EXPECT_THROW(dat_text(f, "t"), std::invalid_argument);
  f.columns[0].push_back(std::numeric_limits<double>::infinity());
  EXPECT_EQ(dat_text(f, "t"), "# t\n# w x\n1 1\n2 inf\n");
  f.names.push_back("y");
  EXPECT_THROW(dat_text(f, "t"), std::invalid_argument);
}

}  // namespace
}  // namespace amcgen
