#pragma once
// The analytic range of every signal of a step (program.h), by interval propagation from the declared
// ranges of the inputs and states, one operation at a time in program order:
//   sum     bias + sum c_k [x_k] + sum s_k [a_k][b_k]   ([a][a] is a square: >= 0)
//   div     [a] / [b], b's range excluding the neighbourhood |b| < min_abs > 0 (the builder guards
//           every division: arm_program.cc det_safe and the det_S floor, controller_program.cc
//           proj_den and the mu_hat clip)
//   sqrt    [sqrt(max(lo, 0)), sqrt(max(hi, 0))];  sin, cos: [-1, 1];  wrap: [-pi, pi] (or [a] inside it)
//   min, max: [min(lo), min(hi)], [max(lo), max(hi)];  select: the hull;  flags: [0, 1]
// and, for a temporary the builder declared (Signal::declared: a bound proved from the equations, such
// as |R_ij| <= 1), the intersection with its declaration. Endpoints are rounded outward (an inexact
// double operation moves its endpoint by one ulp), so each range contains every value the exact
// (real-number) step can produce from inputs and states inside their ranges.
//
// The intervals ignore correlations (x - x is [-2X, 2X]), so a deep chain, such as the arm's
// Newton-Euler passes, gets ranges wider than any simulation shows; they are sound, and they are what
// the Q formats (formats.h) and the rounding bounds are derived from.
#include "codegen/program.h"

namespace amcgen::codegen {

/// Fills Signal::range (and min_abs) of every operation's result. Throws std::logic_error naming the
/// signal when an input or state has no finite declared range, when a division's denominator range
/// does not exclude 0 (min_abs == 0), or when a declared range is disjoint from the propagated one.
void compute_ranges(Program& p);

/// The range of one operation's result from its operands' ranges (the rules above, without the
/// declaration): for the tests.
Range op_range(const Program& p, const Op& op);

}  // namespace amcgen::codegen
