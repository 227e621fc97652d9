#include "amcgen/ident/hover_model_yaml.h"

#include <gtest/gtest.h>

#include <fstream>

namespace amcgen {
namespace {

const char* kSpec =
    "# a spec\nname: s\n\nhover_model:   # the old one\n  states: [x, y]\n  inputs: [f]\n  outputs: [y]\n"
    "  A: [[0, 1], [-2, -3]]\n  B:\n    - [0]\n    - [1]\n  identified_on: 2024-05-01\n\n# the loop\ninner_loop:\n"
    "  method: import\n";

TEST(HoverModelYaml, WritesTheSectionWithTheSpecsOtherKeysAndReadsBack) {
  const YamlField spec = yaml_load_text(kSpec, "spec");
  HoverModel h;
  h.states = {"x", "y"};
  h.inputs = {"f"};
  h.outputs = {"y"};
  const Eigen::MatrixXd A = (Eigen::MatrixXd(2, 2) << 0, 1, -2.00000012, -3.1).finished();
  const Eigen::MatrixXd B = (Eigen::MatrixXd(2, 1) << 0, 1.25).finished();
  const std::string text = hover_model_yaml(h, A, B, yaml_get(spec, "hover_model"), "identified");
  const YamlField back = yaml_get(yaml_load_text(text, "out"), "hover_model");
  EXPECT_EQ(yaml_matrix(yaml_get(back, "A")), A);  // nine significant digits: these read back exactly
  EXPECT_EQ(yaml_matrix(yaml_get(back, "B")), B);
  EXPECT_EQ(yaml_name_list(yaml_get(back, "states")), h.states);
  EXPECT_EQ(yaml_string(yaml_get(back, "identified_on")), "2024-05-01");
  EXPECT_EQ(text.rfind("# identified\n", 0), 0u);
}

TEST(HoverModelYaml, ReplacesOnlyTheHoverModelBlock) {
  const std::string section = "# new\nhover_model:\n  states: [x, y]\n  A: [[0, 1], [-5, -6]]\n";
  const std::string out = replace_hover_model(kSpec, "spec", section, "new");
  EXPECT_EQ(out,
            "# a spec\nname: s\n\n# new\nhover_model:\n  states: [x, y]\n  A: [[0, 1], [-5, -6]]\n\n# the loop\n"
            "inner_loop:\n  method: import\n");
  EXPECT_THROW(replace_hover_model("name: s\n", "spec", section, "new"), InputError);
  EXPECT_THROW(replace_hover_model(kSpec, "spec", "A: 1\n", "new"), InputError);
}

TEST(HoverModelYaml, SelfContainedTextPutsAnIncludedSectionInPlace) {
  const std::string dir = ::testing::TempDir();
  const std::string spec = dir + "amcgen_hmy_spec.yaml", hm = dir + "amcgen_hmy_hover_model.yaml";
  std::ofstream(spec) << "name: s\nhover_model: amcgen_hmy_hover_model.yaml\n# the loop\ninner_loop:\n  method: import\n";
  std::ofstream(hm) << "# identified\nhover_model:\n  A: [[0]]\n";
  Spec s;
  s.file = spec;
  EXPECT_EQ(self_contained_spec_text(s), "name: s\nhover_model: amcgen_hmy_hover_model.yaml\n# the loop\ninner_loop:\n"
                                         "  method: import\n");  // inline: the file's bytes
  s.hover_model_file = hm;
  EXPECT_EQ(self_contained_spec_text(s), "name: s\n# identified\nhover_model:\n  A: [[0]]\n# the loop\ninner_loop:\n"
                                         "  method: import\n");
  s.hover_model_file = dir + "amcgen_hmy_missing.yaml";
  EXPECT_THROW(self_contained_spec_text(s), InputError);
}

}  // namespace
}  // namespace amcgen
