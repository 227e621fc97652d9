#pragma once
// The bit-accurate model of a package (the Program with the package's arithmetic: interpret.h for double
// and float32, fixed_interpret.h for fixed32) run on a vector set exactly as the runner runs the compiled
// code: 'R' amc_init, 'S' the state converted from double, 'I' a step with the inputs converted.
#include <cstdint>
#include <vector>

#include "codegen/program.h"
#include "codegen/render.h"
#include "codegen/vectors.h"

namespace amcgen::codegen {

struct ModelRun {
  std::vector<std::vector<double>> outputs, states;  ///< per step, converted back to double
  std::vector<std::uint32_t> status;
};

ModelRun run_model(const Program& p, Numeric n, const VectorSet& v);

}  // namespace amcgen::codegen
