// Interval propagation (ranges.h): each rule on a small program, and the soundness of the result on
// the composite controller (every value of random steps inside its signal's range).
#include "codegen/ranges.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "codegen/builder.h"
#include "codegen/interpret.h"
#include "gen_fixture.h"

namespace amcgen::codegen {
namespace {

Range rng_of(const Program& p, Val v) { return p[v.sig].range; }

TEST(Ranges, SumsScaleAndAddTheOperandIntervals) {
  Builder b;
  const Val x = b.input("x", Range{-1.0, 2.0, 0.0}), z = b.input("z", Range{0.0, 1.0, 0.0});
  const Val y = b.lin({{2.0, x}, {-3.0, z}}, 1.0, "y");
  const Val sq = b.mul(x, x, "sq");
  const Val pr = b.dot({{x, z, -1.0}}, {}, "pr");
  b.output("o1", y);
  b.output("o2", sq);
  b.output("o3", pr);
  Program p = b.take();
  compute_ranges(p);
  EXPECT_EQ(rng_of(p, y).lo, -4.0);
  EXPECT_EQ(rng_of(p, y).hi, 5.0);
  EXPECT_EQ(rng_of(p, sq).lo, 0.0);  // a square, not [-2, 4]
  EXPECT_EQ(rng_of(p, sq).hi, 4.0);
  EXPECT_EQ(rng_of(p, pr).lo, -2.0);
  EXPECT_EQ(rng_of(p, pr).hi, 1.0);
}

TEST(Ranges, InexactEndpointsAreRoundedOutward) {
  Builder b;
  const Val x = b.input("x", Range{0.1, 0.1, 0.0});
  const Val y = b.lin({{1.0, x}}, 0.2, "y");
  b.output("o", y);
  Program p = b.take();
  compute_ranges(p);
  const long double exact = static_cast<long double>(0.1) + static_cast<long double>(0.2);
  EXPECT_LE(static_cast<long double>(rng_of(p, y).lo), exact);
  EXPECT_GE(static_cast<long double>(rng_of(p, y).hi), exact);
  EXPECT_LT(rng_of(p, y).lo, rng_of(p, y).hi);
}

TEST(Ranges, GuardedDivisionUsesTheDenominatorsMinimumMagnitude) {
  // det_safe = sign(d) max(|d|, w0) (arm_program.cc): [-8, 8] but |det_safe| >= w0.
  Builder b;
  const double w0 = 1e-3;
  const Val d = b.input("d", Range{-8.0, 8.0, 0.0});
  const Val sgn = b.select(b.less(d, Builder::constant(0.0)), Builder::constant(-1.0), Builder::constant(1.0));
  const Val safe = b.mul(sgn, b.max(b.abs(d), Builder::constant(w0)), "safe");
  const Val inv = b.div(Builder::constant(2.0), safe, "inv");
  b.output("o", inv);
  Program p = b.take();
  compute_ranges(p);
  EXPECT_EQ(rng_of(p, safe).min_abs, w0);
  EXPECT_LE(rng_of(p, inv).lo, -2.0 / w0);
  EXPECT_GE(rng_of(p, inv).hi, 2.0 / w0);
  EXPECT_LE(rng_of(p, inv).hi, 2.0 / w0 * (1 + 1e-15));
}

TEST(Ranges, DivisionByARangeThroughZeroIsRefused) {
  Builder b;
  const Val d = b.input("d", Range{-1.0, 1.0, 0.0});
  b.output("o", b.div(Builder::constant(1.0), d));
  Program p = b.take();
  EXPECT_THROW(compute_ranges(p), std::logic_error);
}

TEST(Ranges, NonlinearOpsAndFlags) {
  Builder b;
  const Val x = b.input("x", Range{-9.0, 4.0, 0.0}), a = b.input("a", Range{-1.0, 2.0, 0.0});
  const Val r = b.sqrt(x, "r"), s = b.sin(x, "s"), w_in = b.wrap(a, "w_in"), w_out = b.wrap(x, "w_out");
  const Val mn = b.min(x, a, "mn"), mx = b.max(x, a, "mx");
  const Val c = b.less(x, a, "c");
  const Val sel = b.select(c, x, Builder::constant(7.0), "sel");
  for (const Val v : {r, s, w_in, w_out, mn, mx, sel}) b.output("o" + std::to_string(v.sig), v);
  b.status_bit(0, "c", c);
  Program p = b.take();
  compute_ranges(p);
  EXPECT_EQ(rng_of(p, r).lo, 0.0);
  EXPECT_EQ(rng_of(p, r).hi, 2.0);
  EXPECT_EQ(rng_of(p, s).hi, 1.0);
  EXPECT_EQ(rng_of(p, w_in).lo, -1.0);  // inside (-pi, pi]: wrap is the identity
  EXPECT_GE(rng_of(p, w_out).hi, M_PI);
  EXPECT_EQ(rng_of(p, mn).lo, -9.0);
  EXPECT_EQ(rng_of(p, mn).hi, 2.0);
  EXPECT_EQ(rng_of(p, mx).lo, -1.0);
  EXPECT_EQ(rng_of(p, mx).hi, 4.0);
  EXPECT_EQ(rng_of(p, sel).lo, -9.0);
  EXPECT_EQ(rng_of(p, sel).hi, 7.0);
  EXPECT_EQ(rng_of(p, c).hi, 1.0);
}

TEST(Ranges, ADeclaredBoundNarrowsTheInterval) {
  Builder b;
  const Val c = b.input("c", Range{-1.0, 1.0, 0.0}), s = b.input("s", Range{-1.0, 1.0, 0.0});
  const Val q = b.dot({{c, s}, {s, c}}, {}, "q");  // sin 2t from c = cos t, s = sin t: the interval is [-2, 2]
  b.bound(q, Range{-1.0, 1.0, 0.0});
  b.output("o", q);
  Program p = b.take();
  compute_ranges(p);
  EXPECT_EQ(rng_of(p, q).lo, -1.0);
  EXPECT_EQ(rng_of(p, q).hi, 1.0);
}

TEST(Ranges, ContainEveryValueOfRandomStepsOfTheController) {
  // States drawn from their declared ranges and inputs from theirs: the double model's every value lies
  // in its signal's range, up to the double model's own rounding (1e-12 of the range's magnitude).
  const Program& p = test::fixture_program();
  Interpreter<double> db(p);
  std::mt19937_64 rng(8);
  long outside = 0;
  for (int k = 0; k < 200; ++k) {
    std::vector<double> s;
    for (int st : p.states) s.push_back(std::uniform_real_distribution<double>(p[st].range.lo, p[st].range.hi)(rng));
    db.set_states(s);
    db.step(test::random_inputs(p, rng, k & 1, k & 2, k & 4));
    for (const Op& op : p.ops) {
      const Range& r = p[op.y].range;
      const double v = db.values()[static_cast<std::size_t>(op.y)], slack = 1e-12 * (r.max_abs() + 1e-300);
      if (!(v >= r.lo - slack && v <= r.hi + slack)) {
        ++outside;
        ADD_FAILURE() << p[op.y].name << " = " << v << " outside [" << r.lo << ", " << r.hi << "]";
        if (outside > 10) return;
      }
    }
  }
}

}  // namespace
}  // namespace amcgen::codegen
