#pragma once
// The bit-accurate model of a generated fixed32 step: the Program (program.h) executed over int32 raw
// values with the formats and constants of formats.h and the primitives the generated code calls
// (amc::fx in templates/partials/primitives.hpp, included here too). The compiled fixed32 package must
// agree with it bit for bit: outputs, status and states.
#include <cstdint>
#include <vector>

#include "codegen/formats.h"
#include "codegen/program.h"

namespace amcgen::codegen {

class FixedInterpreter {
 public:
  /// `p` must have its formats (assign_formats) and must outlive the interpreter.
  explicit FixedInterpreter(const Program& p);
  /// The states to their raw values after amc_init() (from_f64 of Signal::init in the state's format).
  void init();
  /// One step with raw `inputs` (program.inputs order), then the commit of the states.
  void step(const std::vector<std::int32_t>& inputs);
  std::vector<std::int32_t> outputs() const;
  std::uint32_t status() const;
  std::vector<std::int32_t> states() const;
  void set_states(const std::vector<std::int32_t>& x);
  /// Every signal's raw value in the last step (flags 0 or 1).
  const std::vector<std::int32_t>& values() const { return v_; }
  const std::vector<FixedOp>& plan() const { return plan_; }

 private:
  const Program& p_;
  std::vector<FixedOp> plan_;
  std::vector<std::int32_t> v_;
};

/// Physical values of `signals` (e.g. program.inputs) to raw ones in their formats (amc::fx::from_f64:
/// round half up, saturated, non-finite to the reserved NaN), and raw ones back to doubles (exact).
std::vector<std::int32_t> to_raw(const Program& p, const std::vector<int>& signals, const std::vector<double>& x);
std::vector<double> to_double(const Program& p, const std::vector<int>& signals, const std::vector<std::int32_t>& raw);

}  // namespace amcgen::codegen
