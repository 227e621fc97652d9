#include "amcgen/sim/sim_output.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = 180.0 / M_PI;

// A fresh folder per test, removed afterwards.
class SimOutput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           fmt::format("amcgen_sim_output_{}_{}", getpid(), ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

// A seeded log with values over many magnitudes and signs, so the formatting is exercised on
// small, large and negative numbers; rows from `diag_from` on carry `diag` diagnostics.
std::vector<LogRow> random_log(int rows, int diag, int diag_from, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0), E(-6.0, 4.0);
  auto x = [&]() { return U(rng) * std::pow(10.0, E(rng)); };
  auto v3 = [&]() { return Eigen::Vector3d(x(), x(), x()); };
  std::vector<LogRow> log;
  for (int k = 0; k < rows; ++k) {
    LogRow r;
    r.t = 0.0025 * k;
    r.p = v3();
    r.Phi = v3();
    r.v_b = v3();
    r.w_b = v3();
    r.p_d = v3();
    r.psi_d = x();
    r.u_b = Eigen::Vector4d(x(), x(), x(), x());
    for (int i = 0; i < kMaxArmDof; ++i) {
      r.q[static_cast<std::size_t>(i)] = x();
      r.q_d[static_cast<std::size_t>(i)] = x();
      r.tau[static_cast<std::size_t>(i)] = x();
    }
    r.p_e_n = v3();
    r.p_e_b = v3();
    r.p_e_d_b = v3();
    r.f_ext_n = v3();
    for (int i = 0; i < 9; ++i) r.mu_m(i) = x();
    if (k >= diag_from) {
      r.diagnostics.resize(diag);
      for (int i = 0; i < diag; ++i) r.diagnostics(i) = x();
    }
    log.push_back(r);
  }
  return log;
}

// The values of one log row in csv_columns order (angles in degrees), as write_csv should print them.
std::vector<double> expected_row(const LogRow& r, int dof, int diag) {
  std::vector<double> e = {r.t};
  for (int i = 0; i < 3; ++i) e.push_back(r.p(i));
  for (int i = 0; i < 3; ++i) e.push_back(r.Phi(i) * kDeg);
  for (int i = 0; i < 3; ++i) e.push_back(r.v_b(i));
  for (int i = 0; i < 3; ++i) e.push_back(r.w_b(i));
  for (int i = 0; i < 3; ++i) e.push_back(r.p_d(i));
  e.push_back(r.psi_d * kDeg);
  for (int i = 0; i < 4; ++i) e.push_back(r.u_b(i));
  for (int i = 0; i < dof; ++i) e.push_back(r.q[static_cast<std::size_t>(i)] * kDeg);
  for (int i = 0; i < dof; ++i) e.push_back(r.q_d[static_cast<std::size_t>(i)] * kDeg);
  for (int i = 0; i < dof; ++i) e.push_back(r.tau[static_cast<std::size_t>(i)]);
  for (const Eigen::Vector3d* v : {&r.p_e_n, &r.p_e_b, &r.p_e_d_b, &r.f_ext_n})
    for (int i = 0; i < 3; ++i) e.push_back((*v)(i));
  for (int i = 0; i < 9; ++i) e.push_back(r.mu_m(i));
  for (int i = 0; i < diag; ++i)
    e.push_back(i < r.diagnostics.size() ? r.diagnostics(i) : std::numeric_limits<double>::quiet_NaN());
  return e;
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool tmp_files_in(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".tmp") return true;
  return false;
}

bool gnuplot_present() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

TEST(CsvColumns, NamesEveryChannelInOrder) {
  const std::vector<std::string> c = csv_columns(3, 2);
  const std::vector<std::string> expected = {
      "t",      "x",      "y",      "z",         "phi_deg", "theta_deg", "psi_deg", "u",     "v",     "w",
      "p",      "q",      "r",      "x_d",       "y_d",     "z_d",       "psi_d_deg", "u_alt", "u_rol", "u_pit",
      "u_yaw",  "q1",     "q2",     "q3",        "q1_d",    "q2_d",      "q3_d",    "tau1",  "tau2",  "tau3",
      "xe",     "ye",     "ze",     "xe_b",      "ye_b",    "ze_b",      "xe_d_b",  "ye_d_b", "ze_d_b", "fx",
      "fy",     "fz",     "mu1",    "mu2",       "mu3",     "mu4",       "mu5",     "mu6",   "mu7",   "mu8",
      "mu9",    "diag1",  "diag2"};
  EXPECT_EQ(c, expected);
  EXPECT_EQ(csv_columns(0, 0).size(), expected.size() - 9 - 2);
  EXPECT_EQ(csv_columns(kMaxArmDof, 0).size(), expected.size() - 9 - 2 + 3 * kMaxArmDof);
  EXPECT_THROW(csv_columns(-1, 0), std::invalid_argument);
  EXPECT_THROW(csv_columns(kMaxArmDof + 1, 0), std::invalid_argument);
  EXPECT_THROW(csv_columns(3, -1), std::invalid_argument);
}

TEST_F(SimOutput, CsvRoundTripsTheLog) {
  // Rows 0-4 without diagnostics, the rest with 4: the early rows' diag cells are empty.
  const std::vector<LogRow> log = random_log(40, 4, 5, 7);
  const std::string p = path("run.csv");
  write_csv(p, log, 3);
  const CsvTable t = read_csv(p);
  EXPECT_EQ(t.columns, csv_columns(3, 4));
  ASSERT_EQ(t.rows.size(), log.size());
  for (std::size_t k = 0; k < log.size(); ++k) {
    const std::vector<double> e = expected_row(log[k], 3, 4);
    ASSERT_EQ(t.rows[k].size(), e.size());
    for (std::size_t i = 0; i < e.size(); ++i) {
      if (std::isnan(e[i])) {
        EXPECT_TRUE(std::isnan(t.rows[k][i])) << "row " << k << " " << t.columns[i];
        continue;
      }
      // {:.9g} keeps 9 significant digits: the printed decimal is within half a unit of the 9th
      // digit, <= 5e-9 |x|; strtod's correct rounding adds eps/2 |x|.
      EXPECT_LE(std::abs(t.rows[k][i] - e[i]), (5e-9 + kEps) * std::abs(e[i]))
          << "row " << k << " " << t.columns[i] << " " << e[i];
    }
  }
  EXPECT_EQ(t.column("fy"), 40);
  EXPECT_EQ(t.column("nope"), -1);
  EXPECT_FALSE(tmp_files_in(dir_));
}

TEST_F(SimOutput, CsvIsDeterministicAndHeaderOnlyForAnEmptyLog) {
  const std::vector<LogRow> log = random_log(25, 0, 0, 11);
  write_csv(path("a.csv"), log);
  write_csv(path("b.csv"), log);
  EXPECT_EQ(slurp(path("a.csv")), slurp(path("b.csv")));
  // Rewriting over an existing file replaces it whole.
  write_csv(path("a.csv"), random_log(3, 0, 0, 12));
  EXPECT_EQ(read_csv(path("a.csv")).rows.size(), 3u);
  write_csv(path("empty.csv"), {});
  std::string header;
  for (const auto& c : csv_columns(3, 0)) header += (header.empty() ? "" : ",") + c;
  EXPECT_EQ(slurp(path("empty.csv")), header + "\n");
  EXPECT_FALSE(tmp_files_in(dir_));
}

TEST_F(SimOutput, FailedWritesLeaveNothingBehind) {
  const std::vector<LogRow> log = random_log(5, 0, 0, 3);
  // The folder does not exist: the .tmp cannot be opened.
  EXPECT_THROW(write_csv(path("missing/run.csv"), log), std::runtime_error);
  // The target is a folder: writing the .tmp works, the rename fails and the .tmp goes.
  fs::create_directories(dir_ / "occupied.csv" / "inside");
  try {
    write_csv(path("occupied.csv"), log);
    ADD_FAILURE() << "renaming over a folder should throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("occupied.csv"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_directory(dir_ / "occupied.csv" / "inside"));
  EXPECT_FALSE(tmp_files_in(dir_));
  EXPECT_THROW(write_csv(path("x.csv"), log, -1), std::invalid_argument);
  EXPECT_FALSE(fs::exists(path("x.csv")));
}

TEST_F(SimOutput, ReadCsvNamesTheBadLine) {
  write_file_atomic(path("bad.csv"), "t,x\n0,1\n0.5\n");
  try {
    read_csv(path("bad.csv"));
    ADD_FAILURE() << "a short line should throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
  }
  write_file_atomic(path("word.csv"), "t,x\n0,abc\n");
  EXPECT_THROW(read_csv(path("word.csv")), std::runtime_error);
  EXPECT_THROW(read_csv(path("absent.csv")), std::runtime_error);
}

TEST(RmseTable, HasThePaperLayout) {
  // Table 3's numbers: the layout must reproduce them digit for digit.
  ErrorMetrics bc, ac;
  bc.rmse = {0.0320, 0.1305, 0.0272, 1.6484, 0.7839, 2.8236};
  ac.rmse = {0.0176, 0.0252, 0.0126, 1.0476, 0.6448, 0.6304};
  ac.max_abs_dev = {9, 9, 9, 9, 9, 9};  // not part of the table
  const std::string md = rmse_table_markdown({{"Basic Controller", bc}, {"Adaptive Controller", ac}});
  EXPECT_EQ(md,
            "| State Variables | x_b (m) | y_b (m) | z_b (m) | phi (deg) | theta (deg) | psi (deg) |\n"
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n"
            "| Basic Controller | 0.0320 | 0.1305 | 0.0272 | 1.6484 | 0.7839 | 2.8236 |\n"
            "| Adaptive Controller | 0.0176 | 0.0252 | 0.0126 | 1.0476 | 0.6448 | 0.6304 |\n");
  EXPECT_EQ(rmse_table_markdown({{"a|b", bc}}, 1).substr(md.find('\n', md.find('\n') + 1) + 1),
            "| a\\|b | 0.0 | 0.1 | 0.0 | 1.6 | 0.8 | 2.8 |\n");
  EXPECT_EQ(rmse_table_markdown({}).size(), md.find('\n', md.find('\n') + 1) + 1);  // header only
  EXPECT_THROW(rmse_table_markdown({}, -1), std::invalid_argument);
  EXPECT_THROW(rmse_table_markdown({}, 18), std::invalid_argument);
}

TEST(PlotKinds, FollowTheScenario) {
  Scenario sc;
  EXPECT_EQ(plot_kinds_for(sc, false), std::vector<std::string>{"flight"});
  sc.noise.position_sd = 0.01;
  EXPECT_EQ(plot_kinds_for(sc, true), (std::vector<std::string>{"response", "disturbance"}));
  sc.wall = WallSpec{};
  EXPECT_EQ(plot_kinds_for(sc, false), std::vector<std::string>{"contact"});
  sc.approach = Approach{};
  EXPECT_EQ(plot_kinds_for(sc, false), std::vector<std::string>{"approach"});
}

bool is_png(const std::string& p) {
  const std::string b = slurp(p);
  return b.size() > 8 && b.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) == 0;
}

TEST_F(SimOutput, PlotsEveryKindAsPng) {
  if (!gnuplot_present()) GTEST_SKIP() << "gnuplot is not installed";
  write_csv(path("bc.csv"), random_log(60, 0, 0, 1));
  write_csv(path("ac.csv"), random_log(60, 9, 0, 2));
  for (const std::string kind : {"flight", "contact", "response", "approach"}) {
    const std::string png = path(kind + ".png");
    EXPECT_EQ(plot(kind, {{"BC", path("bc.csv")}, {"AC it's", path("ac.csv")}}, png), "") << kind;
    EXPECT_TRUE(is_png(png)) << kind;
    EXPECT_TRUE(fs::exists(path(kind + ".gp"))) << kind;
  }
  EXPECT_EQ(plot("fig8", {{"AC", path("ac.csv")}}, path("fig8.png")), "");
  EXPECT_TRUE(is_png(path("fig8.png")));
  EXPECT_FALSE(tmp_files_in(dir_));
}

TEST_F(SimOutput, PlotProblemsAreWarningsAndLeaveNoPng) {
  write_csv(path("bc.csv"), random_log(10, 0, 0, 1));
  // No diagnostics: nothing to compare mu_hat with.
  std::string w = plot("disturbance", {{"BC", path("bc.csv")}}, path("d.png"));
  EXPECT_NE(w.find("diagnostics"), std::string::npos) << w;
  EXPECT_FALSE(fs::exists(path("d.png")));
  // gnuplot missing.
  w = plot("flight", {{"BC", path("bc.csv")}}, path("f.png"), (dir_ / "no-such-gnuplot").string());
  EXPECT_NE(w.find("cannot run"), std::string::npos) << w;
  EXPECT_FALSE(fs::exists(path("f.png")));
  // A CSV without the columns the figure needs.
  write_file_atomic(path("thin.csv"), "t,x\n0,1\n");
  w = plot("flight", {{"BC", path("thin.csv")}}, path("g.png"));
  EXPECT_NE(w.find("no column 'x_d'"), std::string::npos) << w;
  w = plot("flight", {{"BC", path("absent.csv")}}, path("g.png"));
  EXPECT_NE(w.find("absent.csv"), std::string::npos) << w;
  EXPECT_FALSE(fs::exists(path("g.png")));
  // gnuplot fails (here: a program that exits 1): its status is reported.
  w = plot("flight", {{"BC", path("bc.csv")}}, path("h.png"), "false");
  EXPECT_NE(w.find("status 1"), std::string::npos) << w;
  EXPECT_FALSE(fs::exists(path("h.png")));
  EXPECT_THROW(plot("fig99", {{"BC", path("bc.csv")}}, path("i.png")), std::invalid_argument);
  EXPECT_THROW(plot("flight", {}, path("i.png")), std::invalid_argument);
  EXPECT_FALSE(tmp_files_in(dir_));
}

}  // namespace
}  // namespace amcgen
