#pragma once
// Closed-loop equivalence (issue 10, item 7): a package's host build (loaded through its C ABI,
// loaded_controller.h) flies a scenario in the simulator in place of the reference controller, and
// the scenario's figures are compared with the reference's own flight: the RMSE of the six platform
// channels (error_metrics) and, where the arm touches the wall, the first-impact and peak contact forces.
#include <array>
#include <string>
#include <vector>

#include "codegen/design_data.h"
#include "codegen/program.h"

namespace amcgen::codegen {

/// Agreement required of every figure: 1 % of the largest reference figure in its unit (normwise: the
/// three position RMSEs together, the three attitude RMSEs, the two contact forces, the impact count).
constexpr double kClosedLoopRelTol = 0.01;
/// Below this a whole group is at the noise floor and compared absolutely (m, deg or N: a micrometre, a
/// micro-degree, a micro-newton, far below what the scenarios resolve).
constexpr double kClosedLoopAbsFloor = 1e-6;

struct ClosedLoopFigure {
  std::string name;  ///< e.g. rmse_y_b, first_impact_N
  double reference = 0.0, package = 0.0;
  bool pass = false;
};

struct ClosedLoopResult {
  std::string scenario;
  bool reference_diverged = false, package_diverged = false;
  std::vector<ClosedLoopFigure> figures;
  bool pass = false;
};

/// Flies `scenario` (a name of design/scenarios/ or a path) with the adaptive loop and the impedance arm,
/// once with the reference (control/) and once with PKG's host build; `p` is PKG's program (for the
/// reference's input and output order). Throws std::runtime_error when the host build is missing.
ClosedLoopResult fly_closed_loop(const std::string& pkg, const DesignData& d, const Program& p, const std::string& scenario);

}  // namespace amcgen::codegen
