#pragma once
// The design tool's model of a generated step: the Program (program.h) executed with the semantics the
// renderer emits, for Real = double or float (and fixed32 in fixed_interpret.h). Same operation order,
// same constants rounded to Real, the same primitives (templates/partials/primitives.hpp): the
// compiled generated code must agree with it bit for bit on any IEEE machine.
#include <cstdint>
#include <vector>

#include "codegen/program.h"

namespace amcgen::codegen {

template <class Real>
class Interpreter {
 public:
  explicit Interpreter(const Program& p);
  /// The states to their values after amc_init().
  void init();
  /// One step with `inputs` (program.inputs order): evaluates every operation, then commits the states.
  void step(const std::vector<Real>& inputs);
  /// Outputs of the last step (program.outputs order) and its status word.
  std::vector<Real> outputs() const;
  std::uint32_t status() const;
  /// The states (program.states order), readable and writable (equivalence windows re-synchronise them).
  std::vector<Real> states() const;
  void set_states(const std::vector<Real>& x);
  /// Every signal's value in the last step (for range recording).
  const std::vector<Real>& values() const { return v_; }

 private:
  const Program& p_;
  std::vector<Real> v_;
};

extern template class Interpreter<double>;
extern template class Interpreter<float>;

/// A constant as the generated code spells it for Real: rounded to Real once.
template <class Real>
Real constant_as(double c) {
  return static_cast<Real>(c);
}

}  // namespace amcgen::codegen
