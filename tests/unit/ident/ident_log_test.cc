#include "amcgen/ident/ident_log.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace amcgen {
namespace {

namespace fs = std::filesystem;

HoverModel two_state_model() {
  HoverModel h;
  h.states = {"u", "phi"};
  h.inputs = {"alt"};
  h.A = Eigen::MatrixXd::Zero(2, 2);
  h.B = Eigen::MatrixXd::Zero(2, 1);
  return h;
}

// A CSV of 20 rows, row k at t = k dt (row bad_row followed by 1.5 dt), with u = k, phi_deg = 30 k wrapped
// into [-180, 180), u_alt = (-1)^k.
std::string write_log(const std::string& name, const std::string& header, double dt, int bad_row = -1) {
  const fs::path p = fs::temp_directory_path() / ("amcgen_ident_log_test_" + name + ".csv");
  std::ofstream f(p);
  f << header << "\n";
  double t = 0.0;
  for (int k = 0; k < 20; ++k) {
    f << t << "," << k << "," << std::fmod(10.0 * k * 3 + 180.0, 360.0) - 180.0 << "," << (k % 2 ? -1 : 1) << "\n";
    t += (k == bad_row) ? 1.5 * dt : dt;
  }
  return p.string();
}

void expect_refusal(const std::string& path, int line, const std::string& key, const std::string& why) {
  try {
    read_ident_log(path, two_state_model());
    ADD_FAILURE() << "no InputError for " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
  }
}

TEST(IdentLog, ReadsTheSimulatorsColumnsInSiAndUnwrapsAngles) {
  const IdentLog l = read_ident_log(write_log("sim", "t,u,phi_deg,u_alt", 0.01), two_state_model());
  EXPECT_EQ(l.rows(), 20);
  EXPECT_DOUBLE_EQ(l.dt, 0.01);
  EXPECT_EQ(l.x(5, 0), 5.0);
  // phi rises 30 deg a row, through the wraps at 180 deg: unwrapped, row k is 30 k deg.
  EXPECT_NEAR(l.x(19, 1), 30.0 * 19 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(l.u(1, 0), -1.0);
  EXPECT_EQ(l.mu.cols(), 0);
}

TEST(IdentLog, ReadsTheFlightLogsNames) {
  const IdentLog l = read_ident_log(write_log("rt", "t_s,v_b_0,Phi_0,u_b_0", 0.0025), two_state_model());
  EXPECT_DOUBLE_EQ(l.dt, 0.0025);
  EXPECT_EQ(l.x(3, 0), 3.0);
  // Phi_0 is in rad already: read as it stands, 30 after 0 unwrapped by 2 pi.
  EXPECT_EQ(l.x(0, 1), 0.0);
  EXPECT_NEAR(l.x(1, 1), 30.0 - 2.0 * M_PI, 1e-12);
}

TEST(IdentLog, RefusesAMissingColumnAGapAndTooFewRows) {
  expect_refusal(write_log("missing", "t,u,theta_deg,u_alt", 0.01), 1, "phi", "missing column");
  expect_refusal(write_log("noinput", "t,u,phi_deg,u_rol", 0.01), 1, "u_alt", "missing column");
  // Row 7 is followed by a 1.5 dt step: the row after it (line 2 + 8) is named.
  expect_refusal(write_log("gap", "t,u,phi_deg,u_alt", 0.01, 7), 10, "t", "a gap or unequal sampling");
  const fs::path p = fs::temp_directory_path() / "amcgen_ident_log_test_short.csv";
  std::ofstream(p) << "t,u,phi_deg,u_alt\n0,0,0,0\n0.01,0,0,0\n";
  expect_refusal(p.string(), 0, "t", "too few");
}

TEST(IdentLog, RefusesAnInputThatNeverMoves) {
  IdentLog l;
  l.file = "a.csv";
  l.u = Eigen::MatrixXd::Constant(100, 1, 0.3);
  try {
    check_excitation({l}, two_state_model(), 1e-3);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "u_alt");
    EXPECT_NE(std::string(e.what()).find("never excited"), std::string::npos) << e.what();
  }
  l.u(50, 0) = 1.0;  // RMS 0.07
  EXPECT_NO_THROW(check_excitation({l}, two_state_model(), 1e-3));
}

}  // namespace
}  // namespace amcgen
