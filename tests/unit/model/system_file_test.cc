// The system-file loader: YAML and JSON give the same system; defaults; every rule's error
// names the right line and key.
#include "amcgen/model/system_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace amcgen {
namespace {

const std::string kSystemData = std::string(AMCGEN_TEST_DATA) + "/system";

std::string write_system_temp(const std::string& text, const std::string& ext = ".yaml") {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string path = ::testing::TempDir() + "amcgen_system_file_test_" + info->name() + ext;
  std::ofstream(path) << text;
  return path;
}

void expect_system_input_error(const std::string& path, int line, const std::string& key, const std::string& message) {
  try {
    load_system_file(path);
    ADD_FAILURE() << "no InputError; expected " << line << ": " << key << ": ..." << message;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what() << "\n  lacks: " << message;
  }
}

void expect_text_error(const std::string& text, int line, const std::string& key, const std::string& message) {
  expect_system_input_error(write_system_temp(text), line, key, message);
}

TEST(SystemFile, YamlLoads) {
  const SystemFile f = load_system_file(kSystemData + "/small.yaml");
  EXPECT_EQ(f.file, kSystemData + "/small.yaml");
  EXPECT_EQ(f.sys.A, (Eigen::MatrixXd(2, 2) << 0, 1, -4, -0.4).finished());
  EXPECT_EQ(f.sys.B, (Eigen::MatrixXd(2, 1) << 0, 1).finished());
  EXPECT_EQ(f.sys.C, (Eigen::MatrixXd(1, 2) << 1, 0).finished());
  EXPECT_EQ(f.sys.D, Eigen::MatrixXd::Zero(1, 1));  // omitted: zeros of p x m
  EXPECT_EQ(f.sys.Ts, 0.0);
  ASSERT_TRUE(f.K.has_value());
  EXPECT_EQ(*f.K, (Eigen::MatrixXd(1, 1) << 2.5).finished());
  ASSERT_TRUE(f.Q.has_value());
  EXPECT_EQ(*f.Q, (Eigen::MatrixXd(2, 2) << 2, 0.5, 0.5, 1).finished());
}

TEST(SystemFile, JsonLoadsTheSameSystem) {
  const SystemFile y = load_system_file(kSystemData + "/small.yaml");
  const SystemFile j = load_system_file(kSystemData + "/small.json");
  // Same decimal text, same correctly rounded doubles: exact equality.
  EXPECT_EQ(j.sys.A, y.sys.A);
  EXPECT_EQ(j.sys.B, y.sys.B);
  EXPECT_EQ(j.sys.C, y.sys.C);
  EXPECT_EQ(j.sys.D, y.sys.D);
  EXPECT_EQ(j.sys.Ts, y.sys.Ts);
  EXPECT_EQ(*j.K, *y.K);
  EXPECT_EQ(*j.Q, *y.Q);
}

TEST(SystemFile, Defaults) {
  const SystemFile f = load_system_file(kSystemData + "/minimal.yaml");
  EXPECT_EQ(f.sys.C, Eigen::MatrixXd::Identity(1, 1));  // all states measured
  EXPECT_EQ(f.sys.D, Eigen::MatrixXd::Zero(1, 2));
  EXPECT_EQ(f.sys.Ts, 0.0);
  EXPECT_FALSE(f.K.has_value());
  ASSERT_TRUE(f.Q.has_value());
  EXPECT_EQ(*f.Q, Eigen::MatrixXd::Identity(1, 1));
}

TEST(SystemFile, WithoutBHasNoInputs) {
  const SystemFile f = load_system_file(write_system_temp("A: [[1, 2], [-3, -4]]\nQ: [[3, 1], [1, 1]]\n"));
  EXPECT_EQ(f.sys.B.rows(), 2);
  EXPECT_EQ(f.sys.B.cols(), 0);
  EXPECT_EQ(f.sys.D.rows(), 2);
  EXPECT_EQ(f.sys.D.cols(), 0);
}

TEST(SystemFile, DiscreteAndFeedthrough) {
  const SystemFile f = load_system_file(write_system_temp("A: [[0.5]]\nB: [[1]]\nC: [[2], [3]]\nD: [[0], [1]]\nTs: 0.01\n"));
  EXPECT_TRUE(f.sys.discrete());
  EXPECT_EQ(f.sys.Ts, 0.01);
  EXPECT_EQ(f.sys.D, (Eigen::MatrixXd(2, 1) << 0, 1).finished());
}

TEST(SystemFileErrors, MissingFile) { expect_system_input_error(kSystemData + "/absent.yaml", 0, "<document>", "does not exist"); }

TEST(SystemFileErrors, JsonSyntaxError) {
  // The flow sequence "[[1]" on line 3 is still open when the map's '}' arrives on line 4.
  expect_system_input_error(kSystemData + "/syntax_error.json", 4, "<document>", "YAML syntax error");
}

TEST(SystemFileErrors, JsonUnknownKey) {
  expect_system_input_error(kSystemData + "/unknown_key.json", 4, "E", "unknown key 'E'; allowed: A, B, C, D, Ts, K, Q");
}

TEST(SystemFileErrors, MissingA) { expect_text_error("B: [[1]]\n", 1, "A", "missing required key"); }

TEST(SystemFileErrors, ANotSquare) {
  expect_text_error("# comment\nA: [[1, 2]]\nB: [[1]]\n", 2, "A", "must be square, got 1 x 2");
}

TEST(SystemFileErrors, BRows) {
  expect_text_error("A: [[1, 0], [0, 1]]\nB: [[1], [2], [3]]\n", 2, "B", "expected 2 x any (rows = states), got 3 x 1");
}

TEST(SystemFileErrors, RaggedRowNamesTheRowLine) {
  expect_text_error("A:\n  - [1, 0]\n  - [0]\nB: [[1], [2]]\n", 3, "A[1]", "row 1 has 1 entries, row 0 has 2");
}

TEST(SystemFileErrors, CColumns) {
  expect_text_error("A: [[1, 0], [0, 1]]\nB: [[1], [2]]\nC: [[1, 0, 0]]\n", 3, "C", "expected any x 2 (columns = states)");
}

TEST(SystemFileErrors, DDimensions) {
  expect_text_error("A: [[1, 0], [0, 1]]\nB: [[1], [2]]\nC: [[1, 0]]\nD: [[0, 0]]\n", 4, "D",
                    "expected 1 x 1 (rows = outputs, columns = inputs), got 1 x 2");
}

TEST(SystemFileErrors, KDimensionsAreInputsByOutputs) {
  // m = 1 input, p = 2 outputs (C defaults to I_2): K must be 1 x 2.
  expect_text_error("A: [[1, 0], [0, 1]]\nB: [[1], [2]]\nK: [[1], [2]]\n", 3, "K",
                    "expected 1 x 2 (rows = inputs, columns = outputs; u = -K y), got 2 x 1");
}

TEST(SystemFileErrors, QNotSymmetric) {
  expect_text_error("A: [[1, 0], [0, 1]]\nQ: [[1, 2], [3, 1]]\n", 2, "Q", "must be symmetric");
}

TEST(SystemFileErrors, QDimensions) { expect_text_error("A: [[1, 0], [0, 1]]\nQ: [[1]]\n", 2, "Q", "expected 2 x 2"); }

TEST(SystemFileErrors, NegativeSampleTime) {
  expect_text_error("A: [[1]]\nB: [[1]]\nTs: -0.1\n", 3, "Ts", "must be >= 0");
}

TEST(SystemFileErrors, NonFiniteEntry) {
  expect_text_error("A: [[1, .nan]]\n", 1, "A[0][1]", "must be finite");
}

TEST(SystemFileErrors, JsonStringEntry) {
  expect_system_input_error(write_system_temp("{\"A\": [[\"1\"]]}", ".json"), 1, "A[0][0]", "the string \"1\"");
}

TEST(SystemFileErrors, RepeatedKey) {
  expect_text_error("A: [[1]]\nB: [[1]]\nA: [[2]]\n", 3, "A", "more than once");
}

}  // namespace
}  // namespace amcgen
