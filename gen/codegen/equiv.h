#pragma once
// `amcgen equiv PKG`: back-to-back equivalence of a built package (issue 10, item 7). For every vector
// set of PKG/test/vectors/, each build (host natively, armhf under qemu-arm) runs the compiled step, and
//   - against the bit-accurate model (interpret.h, fixed_interpret.h: the Program executed with the
//     package's arithmetic): outputs, status and states must be bit-identical;
//   - against the double reference (reference.h, control/): every output within the package's
//     tolerance (manifest.json "tolerances", derived at generation by error_bound.h and never changed);
//   - the host and armhf builds must agree bit for bit (a difference is a portability bug).
// The reference takes the recorded inputs in double; their conversion to the package's type is one of
// the roundings the tolerance bounds. With the host build, the closed loop too (closed_loop.h): the
// package flies the flight and contact scenarios in place of the reference, every figure within 1 %.
// Results go to PKG/equivalence.json.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "codegen/build.h"
#include "codegen/closed_loop.h"

namespace amcgen::codegen {

struct SignalResult {
  std::string name;
  double max_abs_error = 0.0;  ///< against the reference
  double tolerance = 0.0;
};

struct BuildResult {
  std::string build;  ///< host | armhf-qemu
  bool pass = false;
  long steps = 0;
  std::vector<SignalResult> signals;
  long model_mismatches = 0;      ///< steps whose outputs, status or state differ from the model's in any bit
  long status_mismatches = 0;     ///< steps whose non-finite status bits differ from the reference's
  std::vector<std::string> why;   ///< what failed
  struct Set {
    std::string name;
    long steps = 0;
    std::vector<double> max_abs_error;  ///< per output
    long worst_step = -1;               ///< the step of the largest error relative to its tolerance
  };
  std::vector<Set> sets;
};

struct EquivalenceReport {
  std::vector<BuildResult> builds;
  std::vector<ClosedLoopResult> closed_loop;  ///< with the host build: flight and contact
  bool host_target_identical = true;
  bool pass = false;
};

/// Runs the builds given (they must exist: `amcgen build`), writes PKG/equivalence.json, returns the report.
/// Throws std::runtime_error when the package is not what this amcgen generates from its design.json
/// (a changed file, or another generator version).
EquivalenceReport check_equivalence(const std::string& pkg, const std::vector<BuildFor>& builds);

nlohmann::json to_json(const EquivalenceReport& r);

}  // namespace amcgen::codegen
