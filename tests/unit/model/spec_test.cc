// The design-spec loader: the default spec holds the paper's numbers, and every validation rule
// rejects a bad spec with an InputError that names the right line and key.
#include "amcgen/model/spec.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "amcgen/model/yaml_read.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

const std::string kData = AMCGEN_TEST_DATA;
const std::string kDefaultSpec = kData + "/../../design/specs/ducted_fan_am.yaml";
const std::string kSmallSpec = kData + "/spec/small.yaml";

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Writes text to a file named after the running test, so parallel test binaries never collide.
std::string write_temp(const std::string& text) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string path = ::testing::TempDir() + "amcgen_spec_test_" + info->name() + ".yaml";
  std::ofstream(path) << text;
  return path;
}

struct Edit {
  std::string from;
  std::string to;
};

// The small spec with each `from` (which must occur exactly once) replaced by `to`.
std::string edited_small_spec(const std::vector<Edit>& edits) {
  std::string text = read_text(kSmallSpec);
  for (const auto& e : edits) {
    const auto pos = text.find(e.from);
    EXPECT_NE(pos, std::string::npos) << "edit target not found: " << e.from;
    if (pos == std::string::npos) continue;
    EXPECT_EQ(text.find(e.from, pos + 1), std::string::npos) << "edit target not unique: " << e.from;
    text.replace(pos, e.from.size(), e.to);
  }
  return text;
}

// Loads path expecting an InputError at (line, key) whose message contains `message`.
void expect_input_error(const std::string& path, int line, const std::string& key, const std::string& message) {
  try {
    load_spec(path);
    ADD_FAILURE() << "no InputError; expected " << line << ": " << key << ": ..." << message;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what() << "\n  lacks: " << message;
  }
}

void expect_edit_error(const std::vector<Edit>& edits, int line, const std::string& key, const std::string& message) {
  expect_input_error(write_temp(edited_small_spec(edits)), line, key, message);
}

Spec load_edited(const std::vector<Edit>& edits) { return load_spec(write_temp(edited_small_spec(edits))); }

// ---------------------------------------------------------------------------------------------
// The default spec: the paper's numbers. The loader converts decimal text with strtod (correctly
// rounded), as the compiler converts the same literal, so published entries compare exactly.

class DefaultSpec : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { spec_ = new Spec(load_spec(kDefaultSpec)); }
  static void TearDownTestSuite() {
    delete spec_;
    spec_ = nullptr;
  }
  static const Spec& spec() { return *spec_; }
  static Spec* spec_;
};
Spec* DefaultSpec::spec_ = nullptr;

TEST_F(DefaultSpec, HoverModelIsEquation5) {
  const HoverModel& h = spec().hover_model;
  ASSERT_EQ(h.A.rows(), 9);
  ASSERT_EQ(h.A.cols(), 9);
  ASSERT_EQ(h.B.rows(), 9);
  ASSERT_EQ(h.B.cols(), 4);
  EXPECT_EQ(h.states, (std::vector<std::string>{"u", "v", "w", "p", "q", "r", "phi", "theta", "psi"}));
  EXPECT_EQ(h.inputs, (std::vector<std::string>{"alt", "rol", "pit", "yaw"}));
  EXPECT_EQ(h.outputs, (std::vector<std::string>{"u", "v", "w", "psi"}));
  EXPECT_EQ(h.A(0, 0), -0.0876);
  EXPECT_EQ(h.A(0, 7), -9.8010);
  EXPECT_EQ(h.A(1, 6), 9.8010);
  EXPECT_EQ(h.A(2, 0), -0.1178);
  EXPECT_EQ(h.A(2, 2), -1.0415);
  EXPECT_EQ(h.A(2, 5), -0.0509);
  EXPECT_EQ(h.A(3, 1), -0.6801);
  EXPECT_EQ(h.A(4, 0), 0.0940);
  EXPECT_EQ(h.A(4, 4), -1.0699);
  EXPECT_EQ(h.A(4, 5), 0.0132);
  EXPECT_EQ(h.A(5, 4), -0.0122);
  // The kinematic rows phi' = p, theta' = q, psi' = r (hover linearisation of eq. (1)).
  Eigen::MatrixXd kin = Eigen::MatrixXd::Zero(3, 9);
  kin.block(0, 3, 3, 3).setIdentity();
  EXPECT_EQ(h.A.bottomRows(3), kin);
  // 18 nonzeros in eq. (5)'s A_b (2 + 2 + 6 + 1 + 3 + 1 + 3 by rows).
  EXPECT_EQ((h.A.array() != 0.0).count(), 18);

  EXPECT_EQ(h.B(2, 0), -20.9312);
  EXPECT_EQ(h.B(2, 2), 0.0547);
  EXPECT_EQ(h.B(2, 3), -0.0015);
  EXPECT_EQ(h.B(3, 1), 8.3494);
  EXPECT_EQ(h.B(3, 3), 0.0260);
  EXPECT_EQ(h.B(4, 1), -0.0025);
  EXPECT_EQ(h.B(4, 2), 10.0876);
  EXPECT_EQ(h.B(4, 3), -0.0281);
  EXPECT_EQ(h.B(5, 1), 0.0016);
  EXPECT_EQ(h.B(5, 2), 0.1337);
  EXPECT_EQ(h.B(5, 3), 3.3981);
  EXPECT_EQ((h.B.array() != 0.0).count(), 11);
  // Inputs act only through forces and moments: rows u, v, phi, theta, psi are zero.
  for (int i : {0, 1, 6, 7, 8}) EXPECT_EQ(h.B.row(i).norm(), 0.0) << "row " << i;
}

TEST_F(DefaultSpec, OutputIndicesAndMatrix) {
  EXPECT_EQ(output_indices(spec().hover_model), (std::vector<int>{0, 1, 2, 8}));
  const Eigen::MatrixXd C = output_matrix(spec().hover_model);
  ASSERT_EQ(C.rows(), 4);
  ASSERT_EQ(C.cols(), 9);
  Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(4, 9);
  expected(0, 0) = expected(1, 1) = expected(2, 2) = expected(3, 8) = 1.0;  // psi
  EXPECT_EQ(C, expected);
}

TEST_F(DefaultSpec, VehicleIsTable1) {
  const VehicleParams& v = spec().vehicle;
  EXPECT_EQ(v.m_total, 5.5);
  EXPECT_EQ(v.m_b, 4.6);
  EXPECT_EQ(v.I_b, Eigen::Vector3d(0.092, 0.283, 0.245).asDiagonal().toDenseMatrix());
  EXPECT_EQ(v.p_cd, 0.32);
  EXPECT_EQ(v.duct_radius, 0.165);
  EXPECT_EQ(v.blades_per_disc, 4);
  EXPECT_EQ(v.blade_chord, 0.027);
  // Degrees to radians: one rounding in the loader's product, one here, so 2 eps relative.
  EXPECT_NEAR(v.blade_root_attack, 35.0 * kPi / 180.0, 2 * kEps * 35.0 * kPi / 180.0);
  EXPECT_EQ(v.max_grasp_mass, 0.5);
}

TEST_F(DefaultSpec, ArmIsTable2) {
  const ArmModel& arm = spec().arm;
  ASSERT_EQ(arm.dof(), 3);
  const double tol = 4 * kEps;  // a few roundings of deg * pi / 180 for angles up to 150 deg (~2.6 rad)
  EXPECT_NEAR(arm.base_rotation_z, kPi / 2, tol);
  EXPECT_EQ(arm.base_offset, Eigen::Vector3d::Zero());
  const double a[] = {0.0, 0.15, 0.16}, alpha[] = {90, 0, 0}, d[] = {0.08, 0.0, 0.0};
  const double qmin[] = {-90, 0, -150}, qmax[] = {90, 150, 0};
  for (int i = 0; i < 3; ++i) {
    const ArmLink& l = arm.links[static_cast<std::size_t>(i)];
    EXPECT_EQ(l.a, a[i]) << "link " << i + 1;
    EXPECT_NEAR(l.alpha, alpha[i] * kPi / 180, tol) << "link " << i + 1;
    EXPECT_EQ(l.d, d[i]) << "link " << i + 1;
    EXPECT_EQ(l.theta_offset, 0.0) << "link " << i + 1;
    EXPECT_NEAR(l.q_min, qmin[i] * kPi / 180, tol) << "link " << i + 1;
    EXPECT_NEAR(l.q_max, qmax[i] * kPi / 180, tol) << "link " << i + 1;
    EXPECT_GT(l.tau_max, 0.0);
    EXPECT_GT(l.qd_max, 0.0);
    EXPECT_GT(l.qdd_max, 0.0);
  }
  // The paper's initial pose q0 = [0, 90, 0] deg (Sec. 3.4.1) lies inside the joint ranges.
  const double q0[] = {0.0, kPi / 2, 0.0};
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(arm.links[static_cast<std::size_t>(i)].q_min, q0[i]);
    EXPECT_GE(arm.links[static_cast<std::size_t>(i)].q_max, q0[i]);
  }
}

TEST_F(DefaultSpec, ArmMassesSumToTotalMinusPlatform) {
  double sum = 0.0;
  for (const auto& l : spec().arm.links) sum += l.mass;
  // Three additions and one subtraction of numbers <= 5.5: a few eps * 5.5.
  EXPECT_NEAR(sum, spec().vehicle.m_total - spec().vehicle.m_b, 4 * kEps * spec().vehicle.m_total);
}

TEST_F(DefaultSpec, AdaptiveIsEquation36) {
  const AdaptiveSpec& a = spec().adaptive;
  EXPECT_EQ(a.gamma, 1000.0);
  EXPECT_EQ(a.bound_relaxation, 1.2);
  EXPECT_GT(a.epsilon_mu, 0.0);
  EXPECT_FALSE(a.filter_auto);
  ASSERT_EQ(a.filter_num.size(), 4u);  // C(s) = c(s) I_4: one channel per input
  ASSERT_EQ(a.filter_den.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    // The default replaces eq. (36)'s filter by a third-order one (relative degree 3, see the spec).
    EXPECT_EQ(a.filter_num[i], (std::vector<double>{1000.0}));
    EXPECT_EQ(a.filter_den[i], (std::vector<double>{1.0, 24.0, 240.0, 1000.0}));
  }
}

TEST_F(DefaultSpec, ImpedanceEnvironmentRequirementsImplementation) {
  EXPECT_TRUE(spec().impedance.has_gains);  // the tuning's start
  ASSERT_TRUE(spec().impedance.tune.has_value());
  EXPECT_EQ(spec().impedance.tune->F_max, 5.0);
  EXPECT_EQ(spec().impedance.K_P, 100.0 * Eigen::Matrix3d::Identity());
  EXPECT_EQ(spec().impedance.K_D, 85.0 * Eigen::Matrix3d::Identity());
  EXPECT_EQ(spec().environment.k_wall, 10000.0);
  EXPECT_EQ(spec().environment.wall_damping, 0.0);
  EXPECT_EQ(spec().requirements.disk_margin.gain_db, 6.0);
  EXPECT_EQ(spec().requirements.disk_margin.phase_deg, 45.0);
  ASSERT_TRUE(spec().requirements.time_delay_margin_s.has_value());
  ASSERT_TRUE(spec().requirements.spectral_abscissa_max.has_value());
  EXPECT_LT(*spec().requirements.spectral_abscissa_max, 0.0);
  EXPECT_EQ(spec().implementation.rate_hz, 400.0);
  EXPECT_EQ(spec().implementation.input_delay_s, 0.0);
  EXPECT_GE(spec().implementation.plant_rate_hz, spec().implementation.rate_hz);
  EXPECT_EQ(spec().frames.earth, "NED");
  EXPECT_EQ(spec().frames.body, "FRD");
  EXPECT_EQ(spec().frames.gravity, 9.81);
  EXPECT_EQ(spec().file, kDefaultSpec);
}

TEST_F(DefaultSpec, InnerLoopIsBrysonLqr) {
  const InnerLoopSpec& il = spec().inner_loop;
  EXPECT_EQ(il.method, InnerLoopMethod::lqr);
  Eigen::VectorXd q(9);
  q << 4, 4, 4, 4, 4, 4, 100, 100, 25;  // 1/x_max^2 for 0.5 m/s, 0.5 rad/s, 0.1 rad, 0.2 rad
  EXPECT_EQ(il.Q, q.asDiagonal().toDenseMatrix());
  EXPECT_EQ(il.R, 16.0 * Eigen::MatrixXd::Identity(4, 4));  // 1/0.25^2
}

// Every inline number in a shipped spec (design/specs/*.yaml) says where it comes from.
TEST(ShippedSpecFiles, EveryInlineNumberIsMarkedPaperOrAssumption) {
  const std::regex numeric_leaf(R"(^\s*(- )?[A-Za-z_][A-Za-z_0-9]*:\s+[-0-9.\[{])");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kData + "/../../design/specs")) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    std::istringstream in(read_text(entry.path().string()));
    std::string line;
    int lineno = 0, checked = 0;
    while (std::getline(in, line)) {
      ++lineno;
      if (!std::regex_search(line, numeric_leaf)) continue;
      ++checked;
      EXPECT_TRUE(line.find("# paper:") != std::string::npos || line.find("# assumption:") != std::string::npos)
          << entry.path().filename() << " line " << lineno << " lacks '# paper:' or '# assumption:': " << line;
    }
    EXPECT_GT(checked, 40) << entry.path().filename();  // the regex does find the leaves
  }
  EXPECT_GE(files, 3);  // the default, the hinf and the paper-as-published specs
}

// ---------------------------------------------------------------------------------------------
// The small spec (tests/data/spec/small.yaml) and its variants.

TEST(SmallSpec, LoadsWithDefaults) {
  const Spec s = load_spec(kSmallSpec);
  EXPECT_EQ(s.hover_model.states, (std::vector<std::string>{"x", "xd"}));
  EXPECT_EQ(output_indices(s.hover_model), (std::vector<int>{1}));
  EXPECT_EQ(s.inner_loop.method, InnerLoopMethod::import);
  EXPECT_EQ(s.inner_loop.K, (Eigen::MatrixXd(1, 2) << 1, 2).finished());
  EXPECT_EQ(s.adaptive.bound_relaxation, 1.2);  // default: the paper's relaxation factor
  EXPECT_EQ(s.adaptive.predictor_gain, 7.0);    // default: the predictor's error feedback (spec.h)
  EXPECT_EQ(s.adaptive.filter_num, (std::vector<std::vector<double>>{{4.0}}));
  EXPECT_EQ(s.adaptive.filter_den, (std::vector<std::vector<double>>{{1.0, 4.0}}));
  EXPECT_EQ(s.environment.wall_damping, 0.0);
  EXPECT_EQ(s.vehicle.p_cd, 0.0);
  EXPECT_FALSE(s.requirements.time_delay_margin_s.has_value());
  EXPECT_EQ(s.implementation.input_delay_s, 0.0);
  EXPECT_EQ(s.frames.earth, "NED");
  EXPECT_EQ(s.arm.links[0].com, Eigen::Vector3d(-0.05, 0, 0));
}

TEST(SmallSpec, FilterAutoAndChannels) {
  EXPECT_TRUE(load_edited({{"filter: {num: [4], den: [1, 4]}", "filter: auto"}}).adaptive.filter_auto);
  const Spec s = load_edited({{"filter: {num: [4], den: [1, 4]}", "filter: {channels: [{num: [0, 3], den: [2, 3]}]}"}});
  EXPECT_FALSE(s.adaptive.filter_auto);
  EXPECT_EQ(s.adaptive.filter_num, (std::vector<std::vector<double>>{{0.0, 3.0}}));
  EXPECT_EQ(s.adaptive.filter_den, (std::vector<std::vector<double>>{{2.0, 3.0}}));
}

TEST(SmallSpec, LqrAcceptsSingularPsdQ) {
  const Spec s = load_edited({{"  method: import\n  K: [[1, 2]]", "  method: lqr\n  Q: [[1, 0], [0, 0]]\n  R: [[2]]"}});
  EXPECT_EQ(s.inner_loop.method, InnerLoopMethod::lqr);
  EXPECT_EQ(s.inner_loop.Q, (Eigen::MatrixXd(2, 2) << 1, 0, 0, 0).finished());
  EXPECT_EQ(s.inner_loop.R, (Eigen::MatrixXd(1, 1) << 2).finished());
}

TEST(SmallSpec, HinfWeightsAndMargins) {
  const Spec s = load_edited({{"  method: import\n  K: [[1, 2]]",
                               "  method: hinf\n  weights: {W_u: 0.5, W_e: {num: [1, 1], den: [0.01, 1]}}\n"
                               "  margins: {gain_db: 6, phase_deg: 45}"}});
  EXPECT_EQ(s.inner_loop.method, InnerLoopMethod::hinf);
  ASSERT_EQ(s.inner_loop.weights.size(), 2u);
  EXPECT_EQ(s.inner_loop.weights.at("W_u").num, (std::vector<double>{0.5}));
  EXPECT_EQ(s.inner_loop.weights.at("W_u").den, (std::vector<double>{1.0}));
  EXPECT_EQ(s.inner_loop.weights.at("W_e").den, (std::vector<double>{0.01, 1.0}));
  EXPECT_EQ(s.inner_loop.margins.gain_db, 6.0);
  EXPECT_EQ(s.inner_loop.margins.phase_deg, 45.0);
}

TEST(SmallSpec, ImpedanceMatrixGainsAndTune) {
  const Spec m = load_edited({{"impedance: {K_P: 100, K_D: 20}",
                               "impedance: {K_P: [[100, 0, 0], [0, 200, 10], [0, 10, 300]], K_D: 20}"}});
  EXPECT_EQ(m.impedance.K_P(1, 2), 10.0);
  EXPECT_EQ(m.impedance.K_P(2, 2), 300.0);
  const Spec t = load_edited({{"impedance: {K_P: 100, K_D: 20}",
                               "impedance: {tune: {F_max: 5, zeta_min: 0.7, approach_speed: 0.05}}"}});
  EXPECT_FALSE(t.impedance.has_gains);
  ASSERT_TRUE(t.impedance.tune.has_value());
  EXPECT_EQ(t.impedance.tune->F_max, 5.0);
  EXPECT_EQ(t.impedance.tune->zeta_min, 0.7);
  EXPECT_EQ(t.impedance.tune->approach_speed, 0.05);
  EXPECT_FALSE(t.impedance.tune->K_P_max.has_value());
}

TEST(SmallSpec, OutputIndicesRejectsUnknownName) {
  HoverModel h;
  h.states = {"a", "b"};
  h.outputs = {"b", "c"};
  EXPECT_THROW(output_indices(h), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// File-level errors.

TEST(SpecErrors, MissingFile) {
  expect_input_error(kData + "/spec/no_such_file.yaml", 0, "<document>", "does not exist");
}

TEST(SpecErrors, DirectoryIsNotAFile) { expect_input_error(kData + "/spec", 0, "<document>", "not a regular file"); }

TEST(SpecErrors, SyntaxErrorNamesTheParserLine) {
  // The unclosed "[u, v" on line 3 is detected at the next line's ':' (yaml-cpp's mark).
  expect_input_error(kData + "/spec/syntax_error.yaml", 4, "<document>", "YAML syntax error");
}

TEST(SpecErrors, EmptyDocument) { expect_input_error(kData + "/spec/empty.yaml", 0, "<document>", "empty"); }

TEST(SpecErrors, DocumentNotAMap) {
  expect_input_error(kData + "/spec/not_a_map.yaml", 1, "<document>", "expected a map, got a sequence");
}

// ---------------------------------------------------------------------------------------------
// Structural errors: keys and types. Line numbers refer to the edited small spec.

TEST(SpecErrors, UnknownTopLevelKey) {
  expect_edit_error({{"implementation: {rate_hz: 100, plant_rate_hz: 1000}\n",
                      "implementation: {rate_hz: 100, plant_rate_hz: 1000}\nbogus: 1\n"}},
                    39, "bogus", "unknown key 'bogus'; allowed: name, hover_model, inner_loop, arm");
}

TEST(SpecErrors, UnknownNestedKeyListsAllowedKeys) {
  expect_edit_error({{"      qdd_max: 10\n", "      qdd_max: 10\n      colour: red\n"}}, 29, "arm.links[0].colour",
                    "allowed: a, alpha_deg, d, theta_offset_deg, q_min_deg, q_max_deg, mass, com, inertia, tau_max, "
                    "qd_max, qdd_max");
}

TEST(SpecErrors, UnknownKeyInFlowMap) {
  expect_edit_error({{"environment: {k_wall: 1000}", "environment: {k_wall: 1000, kwall: 5}"}}, 34,
                    "environment.kwall", "unknown key 'kwall'");
}

TEST(SpecErrors, RepeatedKey) {
  expect_edit_error({{"  gamma: 100\n", "  gamma: 100\n  gamma: 200\n"}}, 31, "adaptive.gamma", "more than once");
}

TEST(SpecErrors, MissingRequiredKeyNamesTheEnclosingMapLine) {
  expect_edit_error({{"  epsilon_mu: 0.1\n", ""}}, 29, "adaptive.epsilon_mu", "missing required key");
}

TEST(SpecErrors, MissingSection) {
  expect_edit_error({{"environment: {k_wall: 1000}\n", ""}}, 1, "environment", "missing required key");
}

TEST(SpecErrors, MissingKeyInListElement) {
  expect_edit_error({{"      tau_max: 1\n", ""}}, 17, "arm.links[0].tau_max", "missing required key");
}

TEST(SpecErrors, WrongTypeText) {
  expect_edit_error({{"  gamma: 100", "  gamma: fast"}}, 30, "adaptive.gamma", "expected a number, got 'fast'");
}

TEST(SpecErrors, WrongTypeQuotedNumber) {
  expect_edit_error({{"  gamma: 100", "  gamma: \"100\""}}, 30, "adaptive.gamma", "the string \"100\"");
}

TEST(SpecErrors, WrongTypeNull) {
  expect_edit_error({{"  gamma: 100", "  gamma:"}}, 30, "adaptive.gamma", "expected a number, got nothing (null)");
}

TEST(SpecErrors, WrongTypeSequenceForMap) {
  expect_edit_error({{"environment: {k_wall: 1000}", "environment: [1000]"}}, 34, "environment",
                    "expected a map, got a sequence");
}

TEST(SpecErrors, WrongTypeMatrixForNames) {
  expect_edit_error({{"  states: [x, xd]", "  states: [x, [xd]]"}}, 4, "hover_model.states[1]",
                    "expected a string, got a sequence");
}

TEST(SpecErrors, NotFinite) {
  expect_edit_error({{"  gamma: 100", "  gamma: .inf"}}, 30, "adaptive.gamma", "must be finite");
}

TEST(SpecErrors, NotFiniteMatrixEntryNamesTheEntry) {
  expect_edit_error({{"    - [1]", "    - [.nan]"}}, 10, "hover_model.B[1][0]", "must be finite");
}

TEST(SpecErrors, NonIntegerCount) {
  expect_edit_error({{"vehicle: {m_total: 1.5,", "vehicle: {blades_per_disc: 2.5, m_total: 1.5,"}}, 35,
                    "vehicle.blades_per_disc", "expected an integer");
}

// ---------------------------------------------------------------------------------------------
// hover_model

// hover_model.identified_on: the reading of eq. (5) is a stated choice, vehicle unless the spec says so.
TEST(SmallSpec, HoverModelIsIdentifiedOnTheVehicleUnlessTheSpecSaysPlatform) {
  EXPECT_EQ(load_spec(kSmallSpec).hover_model.identified_on, HoverReading::vehicle);
  EXPECT_EQ(load_edited({{"  states: [x, xd]", "  identified_on: platform\n  states: [x, xd]"}}).hover_model.identified_on,
            HoverReading::platform);
  EXPECT_EQ(load_edited({{"  states: [x, xd]", "  identified_on: vehicle\n  states: [x, xd]"}}).hover_model.identified_on,
            HoverReading::vehicle);
}

TEST(SpecErrors, IdentifiedOnIsVehicleOrPlatform) {
  expect_edit_error({{"  states: [x, xd]", "  identified_on: arm\n  states: [x, xd]"}}, 4, "hover_model.identified_on",
                    "must be vehicle or platform");
}

TEST(SpecErrors, ADimensionsFollowStates) {
  expect_edit_error({{"  A: [[0, 1], [0, -1]]", "  A: [[0, 1, 0], [0, -1, 0]]"}}, 7, "hover_model.A",
                    "expected 2 x 2 (rows and columns = states), got 2 x 3");
}

TEST(SpecErrors, BRowsFollowStates) {
  // B is a block list: its key is on line 8, the rows below.
  expect_edit_error({{"    - [1]\n", "    - [1]\n    - [2]\n"}}, 8, "hover_model.B",
                    "expected 2 x 1 (rows = states, columns = inputs), got 3 x 1");
}

TEST(SpecErrors, BColumnsFollowInputs) {
  expect_edit_error({{"  inputs: [f]", "  inputs: [f, g]"}, {"  outputs: [xd]", "  outputs: [xd, x]"}}, 8,
                    "hover_model.B", "expected 2 x 2 (rows = states, columns = inputs), got 2 x 1");
}

TEST(SpecErrors, RaggedMatrixRowNamesTheRow) {
  expect_edit_error({{"    - [1]", "    - [1, 2]"}}, 10, "hover_model.B[1]", "row 1 has 2 entries, row 0 has 1");
}

TEST(SpecErrors, DuplicateStateName) {
  expect_edit_error({{"  states: [x, xd]", "  states: [x, x]"}}, 4, "hover_model.states[1]", "duplicate name 'x'");
}

TEST(SpecErrors, DuplicateInputName) {
  expect_edit_error({{"  inputs: [f]", "  inputs: [f, f]"}}, 5, "hover_model.inputs[1]", "duplicate name 'f'");
}

TEST(SpecErrors, OutputNotAState) {
  expect_edit_error({{"  outputs: [xd]", "  outputs: [y]"}}, 6, "hover_model.outputs[0]", "'y' is not a state");
}

TEST(SpecErrors, DuplicateOutput) {
  expect_edit_error({{"  outputs: [xd]", "  outputs: [xd, xd]"}}, 6, "hover_model.outputs[1]", "duplicate");
}

TEST(SpecErrors, OutputCountMustMatchInputs) {
  expect_edit_error({{"  outputs: [xd]", "  outputs: [x, xd]"}}, 6, "hover_model.outputs",
                    "needs as many outputs as inputs (1)");
}

// ---------------------------------------------------------------------------------------------
// inner_loop

const std::string kImport = "  method: import\n  K: [[1, 2]]";

TEST(SpecErrors, KDimensions) {
  expect_edit_error({{"  K: [[1, 2]]", "  K: [[1, 2], [3, 4]]"}}, 13, "inner_loop.K",
                    "expected 1 x 2 (rows = inputs, columns = states), got 2 x 2");
}

TEST(SpecErrors, KEntryNotANumber) {
  expect_edit_error({{"  K: [[1, 2]]", "  K: [[1, x]]"}}, 13, "inner_loop.K[0][1]", "expected a number, got 'x'");
}

TEST(SpecErrors, UnknownMethod) {
  expect_edit_error({{"  method: import", "  method: pid"}}, 12, "inner_loop.method",
                    "unknown method 'pid'; allowed: import, lqr, hinf");
}

TEST(SpecErrors, KeyOfAnotherMethod) {
  expect_edit_error({{kImport, "  method: lqr\n  K: [[1, 2]]"}}, 13, "inner_loop.K", "allowed: method, Q, R");
}

TEST(SpecErrors, QDimensions) {
  expect_edit_error({{kImport, "  method: lqr\n  Q: [[1]]\n  R: [[1]]"}}, 13, "inner_loop.Q", "expected 2 x 2");
}

TEST(SpecErrors, QNotSymmetric) {
  expect_edit_error({{kImport, "  method: lqr\n  Q: [[1, 2], [0, 1]]\n  R: [[1]]"}}, 13, "inner_loop.Q",
                    "must be symmetric");
}

TEST(SpecErrors, QNotPositiveSemidefinite) {
  expect_edit_error({{kImport, "  method: lqr\n  Q: [[1, 0], [0, -1]]\n  R: [[1]]"}}, 13, "inner_loop.Q",
                    "positive semidefinite; smallest eigenvalue -1");
}

TEST(SpecErrors, RNotPositiveDefinite) {
  expect_edit_error({{kImport, "  method: lqr\n  Q: [[1, 0], [0, 0]]\n  R: [[0]]"}}, 14, "inner_loop.R",
                    "positive definite");
}

TEST(SpecErrors, RNotSymmetric) {
  expect_edit_error({{"  inputs: [f]", "  inputs: [f, g]"},
                     {"  outputs: [xd]", "  outputs: [xd, x]"},
                     {"    - [0]\n    - [1]", "    - [0, 0]\n    - [1, 0]"},
                     {"filter: {num: [4], den: [1, 4]}", "filter: auto"},
                     {kImport, "  method: lqr\n  Q: [[1, 0], [0, 1]]\n  R: [[1, 1e-3], [0, 1]]"}},
                    14, "inner_loop.R", "must be symmetric");
}

TEST(SpecErrors, HinfImproperWeight) {
  expect_edit_error({{kImport, "  method: hinf\n  weights:\n    W_e: {num: [1, 0, 0], den: [1, 1]}\n"
                               "  margins: {gain_db: 6, phase_deg: 45}"}},
                    14, "inner_loop.weights.W_e.num", "improper: deg num = 2 > deg den = 1");
}

TEST(SpecErrors, HinfMarginPhase) {
  expect_edit_error({{kImport, "  method: hinf\n  weights: {W_u: 1}\n  margins: {gain_db: 6, phase_deg: 95}"}}, 14,
                    "inner_loop.margins.phase_deg", "below 90 deg");
}

TEST(SpecErrors, HinfUnknownWeightName) {
  expect_edit_error({{kImport, "  method: hinf\n  weights: {W_u: 1, W_x: 2}\n  margins: {gain_db: 6, phase_deg: 45}"}},
                    13, "inner_loop.weights.W_x", "allowed: W_S, W_T, W_u, W_e");
}

TEST(SpecErrors, HinfUnstableWeight) {
  expect_edit_error({{kImport, "  method: hinf\n  weights:\n    W_S: {num: [1], den: [1, -2]}\n"
                               "  margins: {gain_db: 6, phase_deg: 45}"}},
                    14, "inner_loop.weights.W_S", "must be stable (den Hurwitz), has a pole with Re = 2");
}

// The shipped hinf spec: same vehicle, inner_loop.method hinf (its numbers: ShippedSpecFiles).
TEST(HinfSpecFile, LoadsWithWeights) {
  const std::string path = kData + "/../../design/specs/ducted_fan_am_hinf.yaml";
  const Spec s = load_spec(path);
  EXPECT_EQ(s.inner_loop.method, InnerLoopMethod::hinf);
  EXPECT_EQ(s.inner_loop.weights.size(), 3u);
  EXPECT_EQ(s.inner_loop.margins.gain_db, 6.0);
  EXPECT_EQ(s.hover_model.A, load_spec(kDefaultSpec).hover_model.A);
}

TEST(SpecErrors, HinfNeedsMargins) {
  expect_edit_error({{kImport, "  method: hinf\n  weights: {W_u: 1}"}}, 11, "inner_loop.margins",
                    "missing required key");
}

// ---------------------------------------------------------------------------------------------
// arm

TEST(SpecErrors, NonPositiveMass) {
  expect_edit_error({{"      mass: 0.5", "      mass: -0.5"}}, 23, "arm.links[0].mass", "must be positive, got -0.5");
}

TEST(SpecErrors, InertiaNotSymmetric) {
  expect_edit_error({{"[[1e-4, 0, 0], [0, 4e-4, 0]", "[[1e-4, 1e-5, 0], [0, 4e-4, 0]"}}, 25,
                    "arm.links[0].inertia", "must be symmetric");
}

TEST(SpecErrors, InertiaNotPositiveDefinite) {
  expect_edit_error({{"[0, 0, 4e-4]]", "[0, 0, -4e-4]]"}}, 25, "arm.links[0].inertia",
                    "positive definite (Cholesky fails)");
}

TEST(SpecErrors, InertiaViolatesTriangleInequality) {
  expect_edit_error({{"[[1e-4, 0, 0], [0, 4e-4, 0]", "[[1e-4, 0, 0], [0, 1e-4, 0]"}}, 25, "arm.links[0].inertia",
                    "triangle inequality");
}

TEST(SpecErrors, InertiaDimensions) {
  expect_edit_error({{"[[1e-4, 0, 0], [0, 4e-4, 0], [0, 0, 4e-4]]", "[[1e-4, 0], [0, 4e-4]]"}}, 25,
                    "arm.links[0].inertia", "expected 3 x 3, got 2 x 2");
}

TEST(SpecErrors, ComDimensions) {
  expect_edit_error({{"      com: [-0.05, 0, 0]", "      com: [-0.05, 0]"}}, 24, "arm.links[0].com",
                    "expected 3 numbers, got 2");
}

TEST(SpecErrors, JointRangeEmpty) {
  expect_edit_error({{"      q_max_deg: 90", "      q_max_deg: -90"}}, 22, "arm.links[0].q_max_deg",
                    "q_max_deg = -90 must exceed q_min_deg = -90");
}

TEST(SpecErrors, NonPositiveTorqueLimit) {
  expect_edit_error({{"      tau_max: 1", "      tau_max: 0"}}, 26, "arm.links[0].tau_max", "must be positive");
}

TEST(SpecErrors, NoLinks) {
  std::string text = edited_small_spec({});
  const auto from = text.find("  links:\n");
  const auto to = text.find("adaptive:\n");
  text.replace(from, to - from, "  links: []\n");
  expect_input_error(write_temp(text), 16, "arm.links", "needs at least one link");
}

TEST(SpecErrors, ArmMassMustBeTotalMinusPlatform) {
  expect_edit_error({{"      mass: 0.5", "      mass: 0.4"}}, 16, "arm.links",
                    "link masses sum to 0.4 kg but vehicle.m_total - vehicle.m_b = 0.5 kg");
}

// ---------------------------------------------------------------------------------------------
// adaptive, impedance, environment, vehicle, requirements, implementation, frames

TEST(SpecErrors, GammaPositive) {
  expect_edit_error({{"  gamma: 100", "  gamma: 0"}}, 30, "adaptive.gamma", "must be positive, got 0");
}

TEST(SpecErrors, BoundRelaxationAtLeastOne) {
  expect_edit_error({{"  gamma: 100\n", "  gamma: 100\n  bound_relaxation: 0.5\n"}}, 31, "adaptive.bound_relaxation",
                    "at least 1");
}

TEST(SpecErrors, PredictorGainNonnegativeAndFinite) {
  expect_edit_error({{"  gamma: 100\n", "  gamma: 100\n  predictor_gain: -0.5\n"}}, 31, "adaptive.predictor_gain",
                    "must be nonnegative, got -0.5");
  expect_edit_error({{"  gamma: 100\n", "  gamma: 100\n  predictor_gain: .inf\n"}}, 31, "adaptive.predictor_gain",
                    "must be finite");
  EXPECT_EQ(load_edited({{"  gamma: 100\n", "  gamma: 100\n  predictor_gain: 0\n"}}).adaptive.predictor_gain, 0.0);
}

TEST(SpecErrors, FilterDenominatorLeadingZero) {
  expect_edit_error({{"den: [1, 4]", "den: [0, 1, 4]"}}, 32, "adaptive.filter.den", "leading denominator coefficient");
}

TEST(SpecErrors, FilterImproper) {
  expect_edit_error({{"num: [4]", "num: [1, 0, 4]"}}, 32, "adaptive.filter.num", "improper: deg num = 2 > deg den = 1");
}

TEST(SpecErrors, FilterLeadingNumeratorZerosDoNotCount) {
  // [0, 0, 4] / [1, 4] is 4 / (s + 4): proper.
  EXPECT_EQ(load_edited({{"num: [4]", "num: [0, 0, 4]"}}).adaptive.filter_num[0], (std::vector<double>{0, 0, 4}));
}

TEST(SpecErrors, FilterChannelCount) {
  expect_edit_error({{"filter: {num: [4], den: [1, 4]}",
                      "filter:\n    channels:\n      - {num: [4], den: [1, 4]}\n      - {num: [4], den: [1, 4]}"}},
                    33, "adaptive.filter.channels", "needs one channel per input (1), got 2");
}

TEST(SpecErrors, FilterChannelImproperNamesTheChannel) {
  expect_edit_error({{"filter: {num: [4], den: [1, 4]}", "filter:\n    channels:\n      - {num: [4, 1], den: [4]}"}},
                    34, "adaptive.filter.channels[0].num", "improper");
}

TEST(SpecErrors, FilterBadWord) {
  expect_edit_error({{"filter: {num: [4], den: [1, 4]}", "filter: automatic"}}, 32, "adaptive.filter",
                    "expected {num, den}, {channels: [...]} or auto, got 'automatic'");
}

TEST(SpecErrors, FilterUnknownKey) {
  expect_edit_error({{"filter: {num: [4], den: [1, 4]}", "filter: {num: [4], den: [1, 4], gain: 2}"}}, 32,
                    "adaptive.filter.gain", "allowed: num, den");
}

TEST(SpecErrors, ImpedanceStiffnessNotPositiveDefinite) {
  expect_edit_error({{"impedance: {K_P: 100, K_D: 20}", "impedance: {K_P: [[1, 0, 0], [0, 1, 0], [0, 0, -1]], K_D: 20}"}},
                    33, "impedance.K_P", "positive definite");
}

TEST(SpecErrors, ImpedanceScalarGainPositive) {
  expect_edit_error({{"impedance: {K_P: 100, K_D: 20}", "impedance: {K_P: 100, K_D: -20}"}}, 33, "impedance.K_D",
                    "must be positive");
}

TEST(SpecErrors, ImpedanceNeedsBothGains) {
  expect_edit_error({{"impedance: {K_P: 100, K_D: 20}", "impedance: {K_P: 100}"}}, 33, "impedance.K_D",
                    "missing required key");
}

TEST(SpecErrors, ImpedanceTuneUnknownLimit) {
  expect_edit_error({{"impedance: {K_P: 100, K_D: 20}", "impedance: {tune: {F_max: 5, colour: 1}}"}}, 33,
                    "impedance.tune.colour", "allowed: F_max, zeta_min");
}

TEST(SpecErrors, ImpedanceTuneLimitPositive) {
  expect_edit_error({{"impedance: {K_P: 100, K_D: 20}", "impedance:\n  tune:\n    F_max: -5"}}, 35,
                    "impedance.tune.F_max", "must be positive");
}

TEST(SpecErrors, WallStiffnessPositive) {
  expect_edit_error({{"environment: {k_wall: 1000}", "environment: {k_wall: 0}"}}, 34, "environment.k_wall",
                    "must be positive");
}

TEST(SpecErrors, WallDampingNonnegative) {
  expect_edit_error({{"environment: {k_wall: 1000}", "environment: {k_wall: 1000, wall_damping: -1}"}}, 34,
                    "environment.wall_damping", "must be nonnegative");
}

TEST(SpecErrors, PlatformLighterThanTotal) {
  expect_edit_error({{"m_b: 1.0", "m_b: 2.0"}}, 35, "vehicle.m_b", "must be below m_total");
}

TEST(SpecErrors, PlatformInertiaPositiveDefinite) {
  expect_edit_error({{"[0, 0, 0.02]]", "[0, 0, 0]]"}}, 35, "vehicle.I_b", "positive definite");
}

TEST(SpecErrors, DiskMarginPositive) {
  expect_edit_error({{"gain_db: 6, phase_deg: 45", "gain_db: -6, phase_deg: 45"}}, 37,
                    "requirements.disk_margin.gain_db", "must be positive");
}

TEST(SpecErrors, SpectralAbscissaBoundNegative) {
  expect_edit_error({{"  disk_margin: {gain_db: 6, phase_deg: 45}\n",
                      "  disk_margin: {gain_db: 6, phase_deg: 45}\n  spectral_abscissa_max: 0.5\n"}},
                    38, "requirements.spectral_abscissa_max", "must be negative");
}

TEST(SpecErrors, RatePositive) {
  expect_edit_error({{"{rate_hz: 100", "{rate_hz: 0"}}, 38, "implementation.rate_hz", "must be positive, got 0");
}

TEST(SpecErrors, PlantRateAtLeastControllerRate) {
  expect_edit_error({{"plant_rate_hz: 1000", "plant_rate_hz: 50"}}, 38, "implementation.plant_rate_hz",
                    "below the controller's rate_hz = 100");
}

TEST(SpecErrors, InputDelayNonnegative) {
  expect_edit_error({{"{rate_hz: 100,", "{input_delay_s: -0.01, rate_hz: 100,"}}, 38, "implementation.input_delay_s",
                    "must be nonnegative");
}

TEST(SpecErrors, FramesOnlyNedFrd) {
  expect_edit_error({{"implementation: {rate_hz: 100, plant_rate_hz: 1000}\n",
                      "implementation: {rate_hz: 100, plant_rate_hz: 1000}\nframes:\n  earth: NED\n  body: FLU\n"}},
                    41, "frames.body", "only FRD is supported, got 'FLU'");
}

// ---------------------------------------------------------------------------------------------
// Bad input refused well (issue 12 item 4): models no inner loop can stabilise, names that become
// file names and C identifiers, files that are not text or far too large, arms the flight code
// cannot hold, contact poses out of reach.

TEST(SpecStabilisable, UnstableModeThatBDoesNotReachIsRefusedOnB) {
  // x' = x is unstable and B = [0; 1] does not touch x: rank [A - I, B] = 1 < 2.
  expect_edit_error({{"A: [[0, 1], [0, -1]]", "A: [[1, 0], [0, -1]]"}}, 8, "hover_model.B",
                    "not stabilisable: the eigenvalue 1+0i of A (Re >= 0) is not reachable");
}

TEST(SpecStabilisable, MarginalModeCountsAsUnstable) {
  // B = 0 leaves the eigenvalue 0 of x' = xd, which no feedback can move; its left eigenvector
  // w^T A = 0 is w = [1, 1] / sqrt(2), so both states are named.
  expect_edit_error({{"    - [1]\n", "    - [0]\n"}}, 8, "hover_model.B",
                    "eigenvalue 0+0i of A (Re >= 0) is not reachable from the inputs "
                    "(PBH: sigma_min([A - lambda I, B]) = 0 <=");
  expect_edit_error({{"    - [1]\n", "    - [0]\n"}}, 8, "hover_model.B", "mode in states [x, xd])");
}

TEST(SpecStabilisable, UnreachableStableModeIsAccepted) {
  // x' = -x is stable on its own: stabilisable although x is not controllable.
  const Spec s = load_edited({{"A: [[0, 1], [0, -1]]", "A: [[-1, 0], [0, -1]]"}});
  EXPECT_EQ(s.hover_model.A(0, 0), -1.0);
}

TEST(SpecStabilisable, WeaklyCoupledUnstableModeIsAccepted) {
  // The unstable x' = x reached through a 1e-3 coupling (an identified model's small entries) is
  // stabilisable: sigma_min([A - I, B]) ~ 1e-3, far above sqrt(eps) ||[A B]||_F ~ 3e-8.
  const Spec s = load_edited({{"A: [[0, 1], [0, -1]]", "A: [[1, 0], [0, -1]]"}, {"    - [0]\n", "    - [1e-3]\n"}});
  EXPECT_EQ(s.hover_model.B(0, 0), 1e-3);
}

TEST(SpecStabilisable, ShippedSpecsAreStabilisable) {
  for (const char* name : {"ducted_fan_am", "ducted_fan_am_hinf", "paper_as_published"})
    EXPECT_NO_THROW(load_spec(kData + "/../../design/specs/" + name + ".yaml")) << name;
}

TEST(SpecNames, PathInNameIsRefusedWithTheOffendingCharacters) {
  expect_input_error(write_temp("name: ../../etc/x\n" + read_text(kSmallSpec)), 1, "name",
                     "name '../../etc/x' has characters outside letters, digits, '_', '-' and '.': '/'");
}

TEST(SpecNames, CodeInNameIsRefusedWithEachOffendingCharacterOnce) {
  expect_input_error(write_temp("name: \"x\\\"; system(\\\"rm\\\");//\"\n" + read_text(kSmallSpec)), 1, "name",
                     "'\"; ()/'");
}

TEST(SpecNames, LeadingDotOrDashIsRefused) {
  expect_input_error(write_temp("name: .hidden\n" + read_text(kSmallSpec)), 1, "name",
                     "must not start with '.' or '-'");
  expect_input_error(write_temp("name: -rf\n" + read_text(kSmallSpec)), 1, "name", "must not start with '.' or '-'");
}

TEST(SpecNames, LengthLimitIs64) {
  const Spec s = load_spec(write_temp("name: " + std::string(64, 'a') + "\n" + read_text(kSmallSpec)));
  EXPECT_EQ(s.name.size(), 64u);
  expect_input_error(write_temp("name: " + std::string(65, 'a') + "\n" + read_text(kSmallSpec)), 1, "name",
                     "65 characters long, at most 64");
}

TEST(SpecNames, SafeCharactersAreAccepted) {
  EXPECT_EQ(load_spec(write_temp("name: Ducted_fan-2.v1\n" + read_text(kSmallSpec))).name, "Ducted_fan-2.v1");
}

TEST(SpecNames, NonAsciiLetterIsRefused) {
  expect_input_error(write_temp("name: caf\xc3\xa9\n" + read_text(kSmallSpec)), 1, "name", "outside letters");
}

TEST(SpecNames, StateNamesFollowTheSameRule) {
  expect_edit_error({{"states: [x, xd]", "states: [x, \"xd); abort(); //\"]"}}, 4, "hover_model.states[1]",
                    "characters outside letters");
}

TEST(SpecFiles, OversizedFileIsRefusedByItsSizeAlone) {
  // One byte over the limit, all of it a YAML comment: valid YAML, refused without being parsed.
  std::string text = read_text(kSmallSpec);
  text += "#" + std::string(kMaxInputFileBytes - text.size() - 1, 'x') + "\n";
  ASSERT_EQ(text.size(), kMaxInputFileBytes + 1);
  expect_input_error(write_temp(text), 0, "<document>", "4194305 bytes, over the 4 MiB limit");
}

TEST(SpecFiles, NulByteIsNotText) {
  std::string text = read_text(kSmallSpec);
  text.insert(text.find("  states"), std::string("\0", 1));
  expect_input_error(write_temp(text), 4, "<document>", "not a text file: byte 0x00");
}

TEST(SpecFiles, MalformedUtf8IsNotText) {
  std::string text = read_text(kSmallSpec);
  text.insert(text.find("hover_model"), "# \xff\n");
  expect_input_error(write_temp(text), 3, "<document>", "not a text file: byte 0xff");
}

TEST(SpecFiles, TruncatedUtf8SequenceIsNotText) {
  expect_input_error(write_temp(read_text(kSmallSpec) + "# \xc3"), 39, "<document>", "byte 0xc3");
}

TEST(SpecFiles, Utf8TextIsAccepted) {
  std::string text = read_text(kSmallSpec);
  text.insert(text.find("hover_model"),
              "# \xc2\xb5 = 10^-6, \xe2\x89\xa4 and \xf0\x9f\x9a\x81\n");  // mu, <=, a helicopter
  EXPECT_NO_THROW(load_spec(write_temp(text)));
}

TEST(SpecErrors, AtMostSixLinks) {
  std::string links = "  links:\n";
  for (int i = 0; i < 7; ++i)
    links +=
        "    - {a: 0.1, alpha_deg: 0, d: 0, theta_offset_deg: 0, q_min_deg: -90, q_max_deg: 90, mass: 0.5, "
        "com: [0, 0, 0], inertia: [[1e-4, 0, 0], [0, 4e-4, 0], [0, 0, 4e-4]], tau_max: 1, qd_max: 5, qdd_max: 10}\n";
  std::string text = read_text(kSmallSpec);
  const auto from = text.find("  links:\n"), to = text.find("adaptive:");
  text.replace(from, to - from, links);
  expect_input_error(write_temp(text), 16, "arm.links", "at most 6 links");
}

TEST(SpecErrors, ContactPoseBeyondTheArmsReach) {
  // The one link has a = 0.1, d = 0: nothing beyond 0.1 m of the base is reachable.
  expect_edit_error({{"impedance: {K_P: 100, K_D: 20}", "impedance: {K_P: 100, K_D: 20, contact_b: [0, 0.3, 0.4]}"}},
                    33, "impedance.contact_b",
                    "0.5 m from the arm's base (arm.base_offset), and the arm reaches at most 0.1 m");
}

TEST(SpecErrors, ContactPoseWithinReachIsKeptWithItsLine) {
  const Spec s =
      load_edited({{"impedance: {K_P: 100, K_D: 20}", "impedance: {K_P: 100, K_D: 20, contact_b: [0, 0.1, 0]}"}});
  EXPECT_EQ(s.impedance.contact_b, Eigen::Vector3d(0, 0.1, 0));
  EXPECT_EQ(s.impedance.contact_b_line, 33);
  EXPECT_EQ(load_spec(kSmallSpec).impedance.contact_b_line, 0);  // not given: the default
}

// hover_model may name a file holding the section under its own key (what amcgen identify writes),
// relative to the spec's folder.
const std::string kSmallHoverBlock =
    "hover_model:\n  states: [x, xd]\n  inputs: [f]\n  outputs: [xd]\n  A: [[0, 1], [0, -1]]\n  B:\n"
    "    - [0]\n    - [1]\n";

// The small spec with its hover_model block replaced by one line naming `file`, and `section` written
// to that file beside the spec; returns the spec's path.
std::string spec_including(const std::string& file, const std::string& section) {
  std::string text = read_text(kSmallSpec);
  const auto pos = text.find(kSmallHoverBlock);
  EXPECT_NE(pos, std::string::npos) << "the small spec's hover_model block changed";
  text.replace(pos, kSmallHoverBlock.size(), "hover_model: " + file + "\n");
  const std::string path = write_temp(text);
  std::ofstream(std::filesystem::path(path).parent_path() / file) << section;
  return path;
}

TEST(SpecInclude, AHoverModelFileLoadsAsTheSectionInPlace) {
  const std::string path = spec_including("small_hover_model.yaml", "# identified\n" + kSmallHoverBlock);
  const Spec inc = load_spec(path), inline_spec = load_spec(kSmallSpec);
  EXPECT_EQ(inc.hover_model.A, inline_spec.hover_model.A);
  EXPECT_EQ(inc.hover_model.B, inline_spec.hover_model.B);
  EXPECT_EQ(inc.hover_model.states, inline_spec.hover_model.states);
  EXPECT_EQ(inc.hover_model_file, (std::filesystem::path(path).parent_path() / "small_hover_model.yaml").string());
  EXPECT_TRUE(inline_spec.hover_model_file.empty());
}

TEST(SpecInclude, AnErrorInTheFileIsReportedAtTheSpecsLineWithTheFilesOwn) {
  std::string bad = kSmallHoverBlock;
  bad.replace(bad.find("[[0, 1], [0, -1]]"), 17, "[[0, 1], [0, nan]]");
  const std::string path = spec_including("small_bad_hover_model.yaml", bad);
  expect_input_error(path, 3, "hover_model", "small_bad_hover_model.yaml:5: hover_model.A");
}

TEST(SpecInclude, AMissingFileOrOneNamingAnotherIsRefused) {
  const std::string missing = spec_including("small_written_elsewhere.yaml", kSmallHoverBlock);
  std::filesystem::remove(std::filesystem::path(missing).parent_path() / "small_written_elsewhere.yaml");
  expect_input_error(missing, 3, "hover_model", "in the included file");
  expect_input_error(spec_including("small_chained.yaml", "hover_model: other.yaml\n"), 3, "hover_model",
                     "must hold the section itself");
  expect_input_error(spec_including("small_extra_key.yaml", kSmallHoverBlock + "arm: {}\n"), 3, "hover_model",
                     "arm");
}

}  // namespace
}  // namespace amcgen
