#pragma once
// The design pipeline of `amcgen design`, shared by `verify`, `generate` and `all`: both halves of the
// design (adaptive flight controller, impedance arm controller with its contact confirmation), the
// verdict, and the report files.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "amcgen/model/spec.h"
#include "amcgen/synthesis/adaptive_design.h"
#include "amcgen/synthesis/impedance_design.h"

namespace amcgen::cli {

struct DesignRun {
  AdaptiveDesign adaptive;
  ImpedanceDesign impedance;
  std::optional<AdaptiveDesign> proposal;
  std::string proposal_what;
  nlohmann::json json;  ///< design.json
  bool pass = false;
  std::vector<Condition> checks() const;
};

DesignRun run_design(const Spec& spec);

/// Writes DIR/design.json and DIR/design.md (with the plots). Returns the plots' warnings.
std::vector<std::string> write_design(const DesignRun& r, const std::string& dir);

void print_checks(const std::vector<Condition>& checks, bool pass);

}  // namespace amcgen::cli
