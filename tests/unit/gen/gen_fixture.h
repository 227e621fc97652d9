#pragma once
// The design the generator tests run on: tests/data/golden/design.json, written by
// `amcgen design design/specs/ducted_fan_am.yaml` (regenerate it when design.json's format changes),
// and the step built from it for the navio2 target's input ranges, pruned as `amcgen generate` emits it.
#include <random>
#include <string>
#include <vector>

#include "codegen/controller_program.h"
#include "codegen/design_data.h"
#include "codegen/render.h"
#include "codegen/target.h"

namespace amcgen::codegen::test {

inline const DesignData& fixture_design() {
  static const DesignData d = read_design(AMCGEN_TEST_DATA "/golden/design.json");
  return d;
}

inline const Target& fixture_target() {
  static const Target t = load_target("navio2");
  return t;
}

inline const Program& fixture_program() {
  static const Program p = prune_program(controller_program(fixture_design(), fixture_target().ranges));
  return p;
}

/// Whether input signal `s` is one of the mode flags (adaptive, impedance, arm_earth).
inline bool is_mode_flag(const Program& p, int s) {
  const std::string& n = p[s].name;
  return n == "adaptive" || n == "impedance" || n == "arm_earth";
}

/// Inputs drawn uniformly from their declared ranges; the mode flags 0 or 1 as given.
inline std::vector<double> random_inputs(const Program& p, std::mt19937_64& rng, bool adaptive, bool impedance,
                                         bool arm_earth) {
  std::vector<double> x;
  for (int s : p.inputs) {
    const std::string& n = p[s].name;
    if (n == "adaptive") x.push_back(adaptive ? 1.0 : 0.0);
    else if (n == "impedance") x.push_back(impedance ? 1.0 : 0.0);
    else if (n == "arm_earth") x.push_back(arm_earth ? 1.0 : 0.0);
    else x.push_back(std::uniform_real_distribution<double>(p[s].range.lo, p[s].range.hi)(rng));
  }
  return x;
}

}  // namespace amcgen::codegen::test
