#pragma once
// The fixed32 Q formats of a step (program.h) and the constants of each operation in them: what the
// bit-accurate model (fixed_interpret.h) executes and the renderer writes, from one computation.
//
// Signal formats (Signal::frac, value = raw * 2^-frac):
//   a number    frac = 30 - ceil(log2(max |range|)), clipped to [kFracMin, kFracMax]. A raw value holds
//               |x| < 2^(31 - frac), at least twice the range: one guard bit, so that a range bound that
//               is a power of two (the saturation limits +-1) is representable, the rounding errors of
//               a value at its analytic bound cannot saturate it, and an input up to twice beyond its
//               declared range is still read (and flagged) instead of clipped.
//   a constant  (a sum of no terms) the largest frac whose raw value fits 32 bits: its own format.
//   a flag      frac 0 (raw 0 or 1).
//   a state's next value: the state's format (the commit is a copy).
// A sum's accumulator has the fraction F (acc_frac) chosen per sum as the largest for which
//     2^F (|bias| + sum_k B_k) <= 2^61,   B_k = |c_k| 2^(31 - f_x)  or  2^(31 - f_a) 2^(31 - f_b)
// (B_k bounds the term's magnitude over every raw operand, |raw| <= 2^31, the reserved NaN included;
// each shifted term adds less than 1 by the floor, the rounded bias at most 1/2). So every term and
// every partial sum is below 2^61 + n + 1 < 2^62 in magnitude for any raw inputs, and adding the
// rounding constant 2^(r-1) (r <= 63) cannot overflow int64: the generated code has no overflow,
// whatever its inputs. A left shift of a term is then below 31 bits. Coefficients are rounded to 32
// bits at their own fraction (a power of two is the raw +-1, exact); the rounding of each is recorded
// for the error bound.
#include <cstdint>
#include <vector>

#include "codegen/program.h"

namespace amcgen::codegen {

constexpr int kFracMin = -30, kFracMax = 60;

/// 30 - ceil(log2(max_abs)) clipped to [kFracMin, kFracMax] (kFracMax for 0).
int frac_for(double max_abs);
/// The largest fraction f with |round(c 2^f)| <= 2^31 - 1 (30 for c = 0); for a power of two, the f
/// with c 2^f = +-1.
int constant_frac(double c);
/// round(x) half up (floor(x + 1/2)), exactly, for |x| < 2^63.
std::int64_t round_half_up(double x);

/// Sets Signal::frac of every signal (the rules above). Needs the ranges (ranges.h).
void assign_formats(Program& p);

struct FixedTerm {
  std::int32_t coef = 1;    ///< the coefficient's raw value (signed); a product term: +1 or -1, the sign
  int coef_frac = 0;        ///< its fraction
  bool product = false;     ///< a_k b_k (else c_k x_k)
  int shift = 0;            ///< right shift of the exact product to the accumulator (< 0: left, exact)
  double coef_error = 0.0;  ///< |c_k - coef 2^-coef_frac|
};

/// One operation's fixed32 constants (the fields its kind uses).
struct FixedOp {
  // sum
  int acc_frac = 0;            ///< F
  std::int64_t bias = 0;       ///< round(bias 2^F)
  double bias_error = 0.0;     ///< |bias - this 2^-F|
  std::vector<FixedTerm> terms;
  int round_shift = 0;         ///< F - frac_y
  bool constant = false;       ///< a sum of no terms: y is the raw `value`
  std::int32_t value = 0;
  // the other kinds: operand and result fractions, and the shift of div (fy + fb - fa) and sqrt (2 fy - fa)
  int fa = 0, fb = 0, fy = 0, shift = 0;
};

/// The plan of every operation (program order). Throws std::logic_error naming the signal when a
/// format falls outside what a primitive supports (div: |a| 2^shift < 2^63, |a| < 2^31 or a constant
/// numerator's raw value; sqrt: shift <= 33; sin, cos: -31 <= fa <= 60, fy <= 50; wrap: -31 <= fa <= 59).
std::vector<FixedOp> fixed_plan(const Program& p);

}  // namespace amcgen::codegen
