// Scenarios: where a name is looked up, the copies compiled into the binary, and the check of a
// scenario's initial arm pose against the spec's arm (issue 14, "bad inputs to handle").
#include "amcgen/sim/scenario.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "amcgen/model/spec.h"
#include "default_spec.h"

namespace amcgen {
namespace {

namespace fs = std::filesystem;

const std::string kSource = AMCGEN_SOURCE_DIR;

using test::spec;  // design/specs/ducted_fan_am.yaml

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh folder named after the running test, removed afterwards.
struct TempDir {
  fs::path path;
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path = fs::path(::testing::TempDir()) / (std::string("amcgen_scenario_test_") + info->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

// Runs in another working directory and returns to the old one (tests run one at a time).
struct InDirectory {
  fs::path old = fs::current_path();
  explicit InDirectory(const fs::path& p) { fs::current_path(p); }
  ~InDirectory() { fs::current_path(old); }
};

void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// A scenario file with the given initial.q_deg line (the key on line 3).
std::string scenario_text(const std::string& q_deg) {
  return "name: pose\nduration: 1\ninitial: {position: [0, 0, -1],\n  q_deg: " + q_deg + "}\n";
}

void expect_pose_error(const std::string& q_deg, int line, const std::string& key, const std::string& message) {
  TempDir d;
  const fs::path file = d.path / "pose.yaml";
  write(file, scenario_text(q_deg));
  const Scenario sc = load_scenario(file.string());
  try {
    check_scenario_arm(sc, spec().arm);
    ADD_FAILURE() << "no InputError for q_deg " << q_deg;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what() << "\n  lacks: " << message;
  }
}

TEST(ScenarioArm, JointOutsideItsRangeNamesTheAngle) {
  expect_pose_error("[0, 400, 0]", 4, "initial.q_deg[1]", "400 deg is outside joint 2's range");
}

TEST(ScenarioArm, TooFewAnglesAreRefused) {
  expect_pose_error("[0, 90]", 4, "initial.q_deg", "gives 2 joint angle(s), the spec's arm has 3 joint(s)");
}

TEST(ScenarioArm, TooManyAnglesAreRefused) {
  expect_pose_error("[0, 90, 0, 0]", 4, "initial.q_deg", "gives 4 joint angle(s)");
}

TEST(ScenarioArm, AngleOnItsLineInABlockList) {
  expect_pose_error("\n    [0,\n     90,\n     -200]", 7, "initial.q_deg[2]", "-200 deg is outside joint 3's range");
}

TEST(ScenarioArm, PoseAtAJointLimitIsAccepted) {
  // The hanging arm of every shipped scenario has q3 = 0 at joint 3's upper limit, converted from
  // degrees by the spec and by the scenario each its own way.
  for (const auto& [file, text] : embedded_scenarios()) {
    (void)text;
    const Scenario sc = load_scenario(file.substr(0, file.size() - 5));
    EXPECT_NO_THROW(check_scenario_arm(sc, spec().arm)) << file;
  }
}

TEST(ScenarioArm, MissingPoseMustHaveZeroInsideTheRanges) {
  TempDir d;
  write(d.path / "s.yaml", "name: s\nduration: 1\n");
  const Scenario sc = load_scenario((d.path / "s.yaml").string());
  EXPECT_NO_THROW(check_scenario_arm(sc, spec().arm));  // 0 is inside each shipped joint range
  ArmModel arm = spec().arm;
  arm.links[1].q_min = 0.1;
  try {
    check_scenario_arm(sc, arm);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "initial.q_deg") << e.what();
    EXPECT_NE(std::string(e.what()).find("not given, and the default pose q = 0 is outside joint 2's range"),
              std::string::npos)
        << e.what();
  }
}

TEST(ScenarioArm, PlannerConfigChecksThePose) {
  Scenario sc = load_scenario("hover-swing");
  sc.q0[1] = 7.0;  // rad, beyond joint 2's range
  EXPECT_THROW(planner_config(sc, spec().arm), InputError);
}

TEST(ScenarioLookup, EmbeddedCopiesAreTheShippedFiles) {
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(kSource + "/design/scenarios")) {
    ++files;
    const std::string name = e.path().filename().string();
    ASSERT_EQ(embedded_scenarios().count(name), 1u) << name;
    EXPECT_EQ(embedded_scenarios().at(name), read_text(e.path())) << name;
  }
  EXPECT_EQ(embedded_scenarios().size(), files);
  EXPECT_GE(files, 6u);
}

TEST(ScenarioLookup, ShippedScenarioFoundWithoutASourceTree) {
  TempDir d;
  InDirectory in(d.path);
  const Scenario sc = load_scenario("contact", (d.path / "specs" / "x.yaml").string());
  EXPECT_EQ(sc.file, "<shipped>/contact.yaml");
  EXPECT_EQ(sc.name, "contact");
  ASSERT_TRUE(sc.wall.has_value());
}

TEST(ScenarioLookup, BesideTheSpecComesFirstThenTheWorkingTree) {
  TempDir d;
  write(d.path / "project" / "scenarios" / "contact.yaml", "name: beside\nduration: 2\n");
  write(d.path / "work" / "design" / "scenarios" / "contact.yaml", "name: tree\nduration: 3\n");
  InDirectory in(d.path / "work");
  const std::string spec_file = (d.path / "project" / "specs" / "x.yaml").string();
  EXPECT_EQ(load_scenario("contact", spec_file).name, "beside");
  EXPECT_EQ(load_scenario("contact").name, "tree");  // no spec: the working tree, then the shipped ones
  EXPECT_EQ(load_scenario("contact", (d.path / "other" / "x.yaml").string()).name, "tree");
  fs::remove(d.path / "work" / "design" / "scenarios" / "contact.yaml");
  EXPECT_EQ(load_scenario("contact", (d.path / "other" / "x.yaml").string()).file, "<shipped>/contact.yaml");
}

TEST(ScenarioLookup, PathEndingInYamlIsUsedAsGiven) {
  TempDir d;
  write(d.path / "odd name.yaml", "name: odd\nduration: 1\n");
  EXPECT_EQ(load_scenario((d.path / "odd name.yaml").string()).name, "odd");
  EXPECT_THROW(load_scenario((d.path / "missing.yaml").string()), InputError);
}

TEST(ScenarioLookup, UnknownNameListsTheKnownNames) {
  TempDir d;
  write(d.path / "design" / "scenarios" / "mine.yaml", "name: mine\nduration: 1\n");
  InDirectory in(d.path);
  try {
    load_scenario("no-such-scenario");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.key(), "scenario");
    EXPECT_NE(what.find("no scenario no-such-scenario.yaml in design/scenarios, or the shipped scenarios"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("known names: approach-contact, approach-contact-paper, contact, flight, hover-random, hover-swing, mine, sweep, tracking"),
              std::string::npos)
        << what;
  }
}

TEST(ScenarioLookup, NameWithPathCharactersIsRefused) {
  try {
    load_scenario("../specs/ducted_fan_am");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "scenario");
    EXPECT_NE(std::string(e.what()).find("'/'"), std::string::npos) << e.what();
  }
}

TEST(ScenarioLoad, NameMustBeSafe) {
  TempDir d;
  write(d.path / "s.yaml", "duration: 1\nname: a/b\n");
  try {
    load_scenario((d.path / "s.yaml").string());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "name");
    EXPECT_EQ(e.line(), 2);
  }
}

// sweep.amplitude: one for every channel, or one per channel in the channels' order (sweep.h).
const std::string kSweepHead = "name: s\nduration: 40\nsweep: {channels: [rol, yaw], omega_rad_s: [1, 15],\n";

TEST(ScenarioSweep, AmplitudePerChannelScalesEachChannelsChirp) {
  TempDir d;
  write(d.path / "s.yaml", kSweepHead + "  duration: 15, amplitude: [0.1, 0.3], start: 2, gap: 1}\n");
  const Scenario sc = load_scenario((d.path / "s.yaml").string());
  ASSERT_TRUE(sc.sweep.has_value());
  // The first lead period at 1 rad/s: sin(phi) = 1 a quarter period after each sweep starts.
  const double quarter = 0.5 * M_PI;
  EXPECT_NEAR(sweep_input(*sc.sweep, 2.0 + quarter)(1), 0.1, 1e-12);
  EXPECT_NEAR(sweep_input(*sc.sweep, 2.0 + 16.0 + quarter)(3), 0.3, 1e-12);
  EXPECT_EQ(sweep_input(*sc.sweep, 2.0 + 16.0 + quarter)(1), 0.0);
}

TEST(ScenarioSweep, OneAmplitudeServesEveryChannel) {
  TempDir d;
  write(d.path / "s.yaml", kSweepHead + "  duration: 15, amplitude: 0.2, start: 2, gap: 1}\n");
  const Scenario sc = load_scenario((d.path / "s.yaml").string());
  ASSERT_TRUE(sc.sweep.has_value());
  EXPECT_EQ(sc.sweep->amplitude, (std::vector<double>{0.2, 0.2}));
}

TEST(ScenarioSweep, AmplitudeListOfAnotherLengthOrAboveOneIsRefused) {
  for (const auto& [amplitude, message] :
       {std::pair<std::string, std::string>{"[0.1, 0.2, 0.3]", "3 given for 2 channels"},
        {"[0.1, 1.5]", "at most 1"}}) {
    TempDir d;
    write(d.path / "s.yaml", kSweepHead + "  duration: 15, amplitude: " + amplitude + "}\n");
    try {
      load_scenario((d.path / "s.yaml").string());
      ADD_FAILURE() << "no InputError for amplitude " << amplitude;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), 4) << e.what();
      EXPECT_NE(e.key().find("sweep.amplitude"), std::string::npos) << e.key();
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace amcgen
