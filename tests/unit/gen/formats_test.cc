// Q formats and the per-operation fixed32 constants (formats.h), on small cases and on every operation
// of the composite controller: the guard bit, the accumulators' no-overflow bound, the coefficients'
// precision.
#include "codegen/formats.h"

#include <gtest/gtest.h>

#include <cmath>

#include "gen_fixture.h"

namespace amcgen::codegen {
namespace {

TEST(Formats, FracKeepsOneGuardBitAboveTheRange) {
  EXPECT_EQ(frac_for(1.0), 30);          // |x| <= 1 in Q1.30: up to 2
  EXPECT_EQ(frac_for(1.0000001), 29);
  EXPECT_EQ(frac_for(0.5), 31);
  EXPECT_EQ(frac_for(M_PI), 28);
  EXPECT_EQ(frac_for(16.0), 26);
  EXPECT_EQ(frac_for(0.0), kFracMax);
  EXPECT_EQ(frac_for(1e30), kFracMin);
  EXPECT_EQ(frac_for(1e-30), kFracMax);
}

TEST(Formats, ConstantsUseAllThirtyOneBits) {
  EXPECT_EQ(constant_frac(1.0), 0);   // the raw +-1
  EXPECT_EQ(constant_frac(-0.25), 2);
  EXPECT_EQ(constant_frac(0.1), 34);  // 0.1 2^34 = 1.7e9 < 2^31 - 1 < 0.1 2^35
  EXPECT_EQ(constant_frac(-3.0), 29);
  EXPECT_EQ(constant_frac(0.99999999999), 30);  // 2^31 would round to 2^31
  EXPECT_EQ(round_half_up(-2.5), -2);
  EXPECT_EQ(round_half_up(2.5), 3);
  EXPECT_EQ(round_half_up(-0.4999999999999999), 0);
}

TEST(Formats, EverySignalsFormatHoldsTwiceItsRange) {
  const Program& p = test::fixture_program();
  std::vector<bool> next(p.signals.size(), false), constant(p.signals.size(), false);
  for (int s : p.states) next[static_cast<std::size_t>(p[s].next)] = true;
  for (const Op& op : p.ops)
    if (op.kind == OpKind::sum && op.terms.empty()) constant[static_cast<std::size_t>(op.y)] = true;
  for (std::size_t i = 0; i < p.signals.size(); ++i) {
    const Signal& s = p.signals[i];
    if (s.type == SignalType::flag) {
      EXPECT_EQ(s.frac, 0) << s.name;
      continue;
    }
    const double m = s.range.max_abs(), cap = std::ldexp(1.0, 31 - s.frac);  // |raw| < 2^31
    if (constant[i]) {
      EXPECT_LT(m, cap) << s.name;
      continue;
    }
    if (next[i]) continue;  // a state's format: checked with the state
    if (s.frac > kFracMin) {
      EXPECT_GE(cap, 2 * m) << s.name;
    }
    if (s.frac < kFracMax) {
      EXPECT_LT(cap, 4 * m) << s.name;  // and not more than the one bit
    }
  }
}

TEST(Formats, NoAccumulatorCanOverflowAndEachIsAsFineAsThatAllows) {
  const Program& p = test::fixture_program();
  const std::vector<FixedOp> plan = fixed_plan(p);
  int sums = 0;
  for (std::size_t k = 0; k < p.ops.size(); ++k) {
    const Op& op = p.ops[k];
    if (op.kind != OpKind::sum || plan[k].constant) continue;
    ++sums;
    const FixedOp& f = plan[k];
    // Sum of the terms' largest magnitudes in the accumulator, over every raw operand (|raw| <= 2^31).
    long double bound = std::fabs(static_cast<long double>(f.bias)) + 0.5L;
    for (std::size_t j = 0; j < op.terms.size(); ++j) {
      const FixedTerm& t = f.terms[j];
      const long double prod = std::fabs(static_cast<long double>(t.coef)) * std::ldexp(1.0L, t.product ? 62 : 31);
      bound += std::ldexp(prod, -t.shift) + 1.0L;  // the floor moves a term by less than 1
      const int want = t.coef_frac + p[op.terms[j].a].frac + (t.product ? p[op.terms[j].b].frac : 0) - f.acc_frac;
      EXPECT_EQ(t.shift, want);
      EXPECT_GE(t.shift, -31);
    }
    EXPECT_LT(bound, std::ldexp(1.0L, 62)) << p[op.y].name;
    EXPECT_GE(bound, std::ldexp(1.0L, 59)) << p[op.y].name << ": the accumulator could be finer";
    EXPECT_EQ(f.round_shift, f.acc_frac - p[op.y].frac);
  }
  EXPECT_GT(sums, 500);
}

TEST(Formats, CoefficientsAreRoundedToThirtyTwoBitsAndTheirErrorRecorded) {
  const Program& p = test::fixture_program();
  const std::vector<FixedOp> plan = fixed_plan(p);
  for (std::size_t k = 0; k < p.ops.size(); ++k) {
    const Op& op = p.ops[k];
    if (op.kind != OpKind::sum || plan[k].constant) continue;
    for (std::size_t j = 0; j < op.terms.size(); ++j) {
      const FixedTerm& t = plan[k].terms[j];
      const double c = op.terms[j].coef;
      if (t.product) {
        EXPECT_EQ(t.coef, c < 0 ? -1 : 1);
        continue;
      }
      EXPECT_LE(std::abs(static_cast<long>(t.coef)), 2147483647L);
      EXPECT_EQ(t.coef_error, std::fabs(c - std::ldexp(static_cast<double>(t.coef), -t.coef_frac)));
      EXPECT_LE(t.coef_error, std::ldexp(0.5, -t.coef_frac));
      EXPECT_LE(t.coef_error, std::fabs(c) * std::ldexp(1.0, -30));  // relative: 2^-31 of at least 2^30
    }
  }
}

TEST(Formats, StatesCommitInTheirOwnFormat) {
  const Program& p = test::fixture_program();
  for (int s : p.states) EXPECT_EQ(p[p[s].next].frac, p[s].frac) << p[s].name;
}

}  // namespace
}  // namespace amcgen::codegen
