#pragma once
// The controller step as a straight-line program: the one representation the code generator renders
// (templates/), the design tool interprets (double, float32 and the bit-accurate fixed32 model:
// interpret.h), analyses for ranges and Q formats (ranges.h) and bounds for rounding (error_bound.h).
//
// A program is a list of signals and a list of operations, each writing one signal exactly once, in
// order (SSA). Signals are inputs (set by the caller each step), states (the value at the start of the
// step; each has a `next` signal committed at the end of the step), temporaries and outputs. There are
// no loops and no branches: a choice is a `select` with both sides computed, so the step runs in
// bounded time. Constants are folded into the operations' coefficients, and only the nonzero terms of a
// matrix appear (structural zeros are skipped).
//
// Arithmetic, per numeric type (the semantics the renderer and the interpreter share):
//   sum    y = bias + sum_k c_k x_k + sum_k s_k a_k b_k  (s_k = +-1), evaluated left to right in the
//          order of the terms. float/double: one IEEE operation at a time, no contraction (-ffp-contract=off).
//          fixed32: every product exact in 64 bits, shifted to the accumulator's format, summed exactly,
//          rounded once (half up) and saturated into y's 32-bit word, symmetrically to +-(2^31 - 1): the
//          raw value INT32_MIN is reserved for "not a number" (what a non-finite input converts to).
//   div, sqrt, sin, cos, atan2-free: see OpKind. min/max/select/less: exact comparisons.
#include <cstdint>
#include <string>
#include <vector>

namespace amcgen::codegen {

/// A closed interval of values a signal can take, and a lower bound on its magnitude (> 0 when the
/// interval is known to exclude a neighbourhood of zero, e.g. a guarded denominator).
struct Range {
  double lo = 0.0, hi = 0.0;
  double min_abs = 0.0;
  double max_abs() const { return lo < 0.0 ? (hi > -lo ? hi : -lo) : hi; }
};

/// [-r, r].
inline Range sym(double r) { return Range{-r, r, 0.0}; }

enum class SignalKind { input, state, temp, output };
enum class SignalType { real, flag };  ///< a number, or a 0/1 condition

struct Signal {
  std::string name;  ///< a C identifier, unique in the program
  SignalKind kind = SignalKind::temp;
  SignalType type = SignalType::real;
  Range range;        ///< analytic range (ranges.h); for inputs and states, the declared one
  /// A temporary whose `range` the builder proved from the equations (|R_ij| <= 1 of a rotation,
  /// |mu_hat_i| <= M after the radial clip): compute_ranges() intersects its interval with it.
  bool declared = false;
  int frac = 0;       ///< fixed32: fraction bits of the Q format (value = raw * 2^-frac; formats.h)
  double init = 0.0;  ///< states: value after amc_init()
  int next = -1;      ///< states: the signal holding the value committed at the end of the step
};

struct Term {
  double coef = 1.0;  ///< a constant; for a product term (b >= 0) only +1 or -1
  int a = -1;
  int b = -1;         ///< -1: a linear term coef * x_a
};

enum class OpKind {
  sum,     ///< y = bias + sum terms
  div,     ///< y = a / b (b's range must exclude zero: Range::min_abs > 0)
  sqrt,    ///< y = sqrt(max(a, 0))
  sin,     ///< y = sin(a)
  cos,     ///< y = cos(a)
  wrap,    ///< y = a wrapped to (-pi, pi]
  min,     ///< y = min(a, b)
  max,     ///< y = max(a, b)
  select,  ///< y = c ? a : b   (c a flag)
  less,    ///< flag y = a < b
  finite,  ///< flag y = a is finite (false for NaN and +-Inf; fixed32: false for the reserved raw INT32_MIN)
  all,     ///< flag y = args[0] && args[1] && ...
  any,     ///< flag y = args[0] || args[1] || ...
};

struct Op {
  OpKind kind = OpKind::sum;
  int y = -1;
  std::vector<Term> terms;  ///< sum
  double bias = 0.0;        ///< sum
  int a = -1, b = -1, c = -1;
  std::vector<int> args;    ///< all, any: the flags
  std::string section;      ///< when not empty: a comment heading the code from here (cites the equation)
};

struct Program {
  std::vector<Signal> signals;
  std::vector<Op> ops;
  /// Input, state and output signals in the order of the C structs' fields.
  std::vector<int> inputs, states, outputs;
  /// The status word: bit `bit` is set when flag signal `flag` is true.
  struct StatusBit {
    int bit = 0;
    int flag = -1;
    std::string name;  ///< e.g. non_finite_input
  };
  std::vector<StatusBit> status;

  const Signal& operator[](int i) const { return signals[static_cast<std::size_t>(i)]; }
  Signal& operator[](int i) { return signals[static_cast<std::size_t>(i)]; }
};

/// Multiply-adds and other operations of one step: the floor the generated code is measured against.
struct OpCount {
  long multiply_adds = 0;  ///< nonzero terms of every sum
  long divisions = 0, square_roots = 0, trigonometric = 0, comparisons = 0;
};
OpCount count_ops(const Program& p);

/// Throws std::logic_error naming the op when the program breaks its rules: an operand written later
/// than it is read, a signal written twice, a product term with a coefficient other than +-1, a state
/// without its next signal, a flag used as a number or the reverse.
void check_program(const Program& p);

}  // namespace amcgen::codegen
