// The fixed32 primitives (amc::fx in templates/partials/primitives.hpp), each against an independent
// oracle: exact integer properties in 128 bits, or long double / libm for the transcendental ones.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "partials/primitives.hpp"

namespace {

namespace fx = amc::fx;
__extension__ typedef __int128 i128;
__extension__ typedef unsigned __int128 u128;

constexpr std::int32_t kMax = 2147483647;

std::int32_t random_raw(std::mt19937_64& rng) {
  std::uniform_int_distribution<std::int32_t> d(-kMax, kMax);
  return d(rng);
}

TEST(FixedFromF64, RoundsHalfUpAndSaturatesSymmetrically) {
  EXPECT_EQ(fx::from_f64(0.5, 0), 1);
  EXPECT_EQ(fx::from_f64(-0.5, 0), 0);
  EXPECT_EQ(fx::from_f64(-1.5, 0), -1);
  EXPECT_EQ(fx::from_f64(2.5, 0), 3);
  EXPECT_EQ(fx::from_f64(-2.4999999, 0), -2);
  EXPECT_EQ(fx::from_f64(1.0, 30), 1 << 30);
  EXPECT_EQ(fx::from_f64(-0.75, 2), -3);
  EXPECT_EQ(fx::from_f64(2147483647.4, 0), kMax);
  EXPECT_EQ(fx::from_f64(2147483647.5, 0), kMax);
  EXPECT_EQ(fx::from_f64(1e300, 0), kMax);
  EXPECT_EQ(fx::from_f64(-2147483647.5, 0), -kMax);
  EXPECT_EQ(fx::from_f64(-2147483648.0, 0), -kMax);  // never the reserved INT32_MIN
  EXPECT_EQ(fx::from_f64(-1e300, 0), -kMax);
}

TEST(FixedFromF64, NonFiniteIsTheReservedNaN) {
  EXPECT_EQ(fx::from_f64(std::numeric_limits<double>::quiet_NaN(), 20), INT32_MIN);
  EXPECT_EQ(fx::from_f64(std::numeric_limits<double>::infinity(), 20), INT32_MIN);
  EXPECT_EQ(fx::from_f64(-std::numeric_limits<double>::infinity(), 20), INT32_MIN);
}

TEST(FixedFromF64, MatchesFloorOfXPlusHalfOnRandomValues) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (int k = 0; k < 100000; ++k) {
    const int frac = static_cast<int>(rng() % 60);
    const double x = u(rng) * std::ldexp(1.0, 28 - frac);
    const long double y = std::floor(static_cast<long double>(x) * std::ldexp(1.0L, frac) + 0.5L);
    const std::int32_t r = fx::from_f64(x, frac);
    if (y > kMax) EXPECT_EQ(r, kMax);
    else if (y < -kMax) EXPECT_EQ(r, -kMax);
    else EXPECT_EQ(r, static_cast<std::int32_t>(y)) << x << " frac " << frac;
  }
}

TEST(FixedToF64, IsExactAndNaNForTheReservedValue) {
  EXPECT_EQ(fx::to_f64(3, 1), 1.5);
  EXPECT_EQ(fx::to_f64(-kMax, 31), -static_cast<double>(kMax) / 2147483648.0);
  EXPECT_EQ(fx::to_f64(5, -3), 40.0);
  EXPECT_TRUE(std::isnan(fx::to_f64(INT32_MIN, 10)));
  std::mt19937_64 rng(3);
  for (int k = 0; k < 1000; ++k) {
    const std::int32_t r = random_raw(rng);
    const int f = static_cast<int>(rng() % 90) - 30;
    EXPECT_EQ(fx::from_f64(fx::to_f64(r, f), f), r);
  }
}

TEST(FixedRoundSat, RoundsHalfUpOnceAndSaturates) {
  EXPECT_EQ(fx::round_sat(fx::acc{3, false}, 1), 2);    // 1.5 -> 2
  EXPECT_EQ(fx::round_sat(fx::acc{-3, false}, 1), -1);  // -1.5 -> -1
  EXPECT_EQ(fx::round_sat(fx::acc{-5, false}, 2), -1);  // -1.25 -> -1
  EXPECT_EQ(fx::round_sat(fx::acc{(static_cast<std::int64_t>(1) << 61), false}, 20), kMax);
  EXPECT_EQ(fx::round_sat(fx::acc{-(static_cast<std::int64_t>(1) << 61), false}, 20), -kMax);
  EXPECT_EQ(fx::round_sat(fx::acc{(static_cast<std::int64_t>(1) << 61) - 1, false}, 63), 0);  // < 1/2
  EXPECT_EQ(fx::round_sat(fx::acc{-7, false}, -3), -56);  // exact left shift
  EXPECT_EQ(fx::round_sat(fx::acc{1 << 28, false}, -3), kMax);
  EXPECT_EQ(fx::round_sat(fx::acc{-1, false}, -40), -kMax);
  EXPECT_EQ(fx::round_sat(fx::acc{0, false}, -40), 0);
  EXPECT_EQ(fx::round_sat(fx::acc{12, true}, 1), INT32_MIN);
}

TEST(FixedRoundSat, EqualsTheRoundedQuotientOnRandomAccumulators) {
  std::mt19937_64 rng(11);
  for (int k = 0; k < 100000; ++k) {
    const std::int64_t v = static_cast<std::int64_t>(rng() >> 2) - (static_cast<std::int64_t>(1) << 61);
    const int s = static_cast<int>(rng() % 64) + 1;
    // floor(v / 2^s + 1/2) in 128 bits.
    const i128 num = static_cast<i128>(v) * 2 + (static_cast<i128>(1) << s);
    const i128 den = static_cast<i128>(1) << (s + 1);
    i128 q = num / den;
    if (num % den != 0 && num < 0) --q;
    const i128 want = q > kMax ? kMax : q < -kMax ? -kMax : q;
    EXPECT_EQ(fx::round_sat(fx::acc{v, false}, s), static_cast<std::int64_t>(want)) << v << " >> " << s;
  }
}

TEST(FixedTerms, ShiftTheSignedExactProductByFloor) {
  EXPECT_EQ(fx::mul(3, 1, 1).v, 1);    // floor(3/2)
  EXPECT_EQ(fx::nmul(3, 1, 1).v, -2);  // floor(-3/2): the sign applies before the shift
  EXPECT_EQ(fx::lin(-3, 1, 1).v, -2);
  EXPECT_EQ(fx::lin(5, 7, -2).v, 140);
  EXPECT_EQ(fx::mul(-kMax, -kMax, 0).v, static_cast<std::int64_t>(kMax) * kMax);
  EXPECT_EQ(fx::mul(-1, 1, 200).v, -1);  // beyond 63 bits: floor(-2^-200) = -1
  EXPECT_TRUE(fx::mul(INT32_MIN, 1, 0).nan);
  EXPECT_TRUE(fx::lin(2, INT32_MIN, 0).nan);
  EXPECT_TRUE((fx::bias(1) + fx::nmul(4, INT32_MIN, 3)).nan);
  std::mt19937_64 rng(5);
  for (int k = 0; k < 100000; ++k) {
    const std::int32_t a = random_raw(rng), b = random_raw(rng);
    const int s = static_cast<int>(rng() % 70);
    const i128 p = static_cast<i128>(a) * b;
    const i128 den = static_cast<i128>(1) << (s < 100 ? s : 100);
    i128 q = p / den;
    if (p % den != 0 && p < 0) --q;
    EXPECT_EQ(fx::mul(a, b, s).v, static_cast<std::int64_t>(q));
  }
}

TEST(FixedConv, RoundsToACoarserFormatAndShiftsExactlyToAFinerOne) {
  EXPECT_EQ(fx::conv(3, 1, 0), 2);
  EXPECT_EQ(fx::conv(-3, 1, 0), -1);
  EXPECT_EQ(fx::conv(-3, 0, 4), -48);
  EXPECT_EQ(fx::conv(1 << 30, 0, 2), kMax);
  EXPECT_EQ(fx::conv(INT32_MIN, 3, 4), INT32_MIN);
  EXPECT_EQ(fx::conv(kMax, 0, 80), kMax);
  EXPECT_EQ(fx::conv(kMax, 80, 0), 0);
}

TEST(FixedLess, ComparesValuesExactlyAcrossFormats) {
  std::mt19937_64 rng(13);
  for (int k = 0; k < 200000; ++k) {
    const std::int32_t a = random_raw(rng) >> (rng() % 31), b = random_raw(rng) >> (rng() % 31);
    const int fa = static_cast<int>(rng() % 100) - 30, fb = static_cast<int>(rng() % 100) - 30;
    const double va = std::ldexp(static_cast<double>(a), -fa), vb = std::ldexp(static_cast<double>(b), -fb);  // exact
    EXPECT_EQ(fx::less(a, fa, b, fb), va < vb) << a << "@" << fa << " " << b << "@" << fb;
  }
  EXPECT_TRUE(fx::less(1, 0, 1, -1));   // 1 < 2
  EXPECT_FALSE(fx::less(1, 0, 1, 1));   // 1 < 0.5
  EXPECT_TRUE(fx::less(-1, 0, 0, 60));
  EXPECT_FALSE(fx::less(INT32_MIN, 0, 0, 0));  // NaN compares false, either side
  EXPECT_FALSE(fx::less(0, 0, INT32_MIN, 0));
}

// The exact value x in the format fy, toward zero, saturated (the oracle of min and max).
std::int32_t toward_zero(double x, int fy) {
  if (std::isnan(x)) return INT32_MIN;
  const double y = std::ldexp(x, fy);
  if (y >= 2147483647.0) return kMax;
  if (y <= -2147483647.0) return -kMax;
  return static_cast<std::int32_t>(std::trunc(y));
}

TEST(FixedMinMax, ChooseLikeTheFloatPrimitivesAndConvertTowardZero) {
  EXPECT_EQ(fx::min(3, 0, 5, 1, 1), 5);   // min(3, 2.5) = 2.5 = 5 at frac 1
  EXPECT_EQ(fx::max(3, 0, 5, 1, 1), 6);   // 3 -> 6 at frac 1
  EXPECT_EQ(fx::min(-3, 1, 7, 1, 0), -1);  // -1.5 toward zero
  EXPECT_EQ(fx::max(7, 1, -3, 1, 0), 3);   // 3.5 toward zero: a clamp never rounds beyond its limit
  EXPECT_EQ(fx::min(INT32_MIN, 0, 1, 0, 0), INT32_MIN);
  EXPECT_EQ(fx::max(1, 0, INT32_MIN, 0, 0), INT32_MIN);
  std::mt19937_64 rng(17);
  for (int k = 0; k < 20000; ++k) {
    const std::int32_t a = random_raw(rng), b = random_raw(rng);
    const int fa = static_cast<int>(rng() % 40), fb = static_cast<int>(rng() % 40), fy = static_cast<int>(rng() % 40);
    const double va = fx::to_f64(a, fa), vb = fx::to_f64(b, fb);
    EXPECT_EQ(fx::min(a, fa, b, fb, fy), toward_zero(std::fmin(va, vb), fy));
    EXPECT_EQ(fx::max(a, fa, b, fb, fy), toward_zero(std::fmax(va, vb), fy));
  }
}

TEST(FixedDiv, TruncatesTheExactQuotient) {
  EXPECT_EQ(fx::div(7, 2, 0), 3);
  EXPECT_EQ(fx::div(-7, 2, 0), -3);
  EXPECT_EQ(fx::div(1, 3, 2), 1);            // 4 / 3
  EXPECT_EQ(fx::div(kMax, 1, 32), kMax);     // saturated
  EXPECT_EQ(fx::div(-kMax, 1, 1), -kMax);
  EXPECT_EQ(fx::div(kMax, 1, -40), 0);       // below one unit
  EXPECT_EQ(fx::div(5, 0, 0), INT32_MIN);    // b = 0: NaN, where IEEE gives an infinity
  EXPECT_EQ(fx::div(0, 0, 3), INT32_MIN);
  EXPECT_EQ(fx::div(INT32_MIN, 3, 0), INT32_MIN);
  EXPECT_EQ(fx::div(3, INT32_MIN, 0), INT32_MIN);
  std::mt19937_64 rng(19);
  for (int k = 0; k < 200000; ++k) {
    const std::int32_t a = random_raw(rng), b = random_raw(rng) >> (rng() % 31);
    if (b == 0) continue;
    const int s = static_cast<int>(rng() % 96) - 63;  // -63 .. 32
    // |q b| <= |a 2^s| < (|q| + 1) |b|, q with the sign of a b, unless saturated.
    const i128 A = s >= 0 ? static_cast<i128>(a) * (static_cast<i128>(1) << s) : static_cast<i128>(a);
    const i128 B = s >= 0 ? static_cast<i128>(b) : static_cast<i128>(b) * (static_cast<i128>(1) << (-s));
    const i128 q = A / B;  // truncated
    const i128 want = q > kMax ? kMax : q < -kMax ? -kMax : q;
    EXPECT_EQ(fx::div(a, b, s), static_cast<std::int64_t>(want)) << a << " / " << b << " shift " << s;
  }
}

TEST(FixedSqrt, IsTheFlooredExactRoot) {
  EXPECT_EQ(fx::isqrt(0), 0u);
  EXPECT_EQ(fx::isqrt(1), 1u);
  EXPECT_EQ(fx::isqrt(15), 3u);
  EXPECT_EQ(fx::isqrt(16), 4u);
  EXPECT_EQ(fx::isqrt(~static_cast<std::uint64_t>(0)), 4294967295u);
  std::mt19937_64 rng(23);
  for (int k = 0; k < 200000; ++k) {
    const std::uint64_t n = rng() >> (rng() % 64);
    const std::uint64_t r = fx::isqrt(n);
    EXPECT_TRUE(static_cast<u128>(r) * r <= n && static_cast<u128>(r + 1) * (r + 1) > n) << n;
  }
  EXPECT_EQ(fx::sqrt(4 << 20, 20), 2 << 20);  // sqrt(4) at frac 20: e = 2 * 20 - 20
  EXPECT_EQ(fx::sqrt(-5, 10), 0);             // sqrt(max(a, 0))
  EXPECT_EQ(fx::sqrt(INT32_MIN, 10), INT32_MIN);
  for (int k = 0; k < 100000; ++k) {
    const std::int32_t a = random_raw(rng);
    const int e = static_cast<int>(rng() % 50) - 16;
    if (a <= 0 || e > 33) continue;
    const std::int64_t y = fx::sqrt(a, e);
    if (y == kMax) {  // saturated: the root does not fit
      EXPECT_GE(std::sqrt(std::ldexp(static_cast<double>(a), e)), 2147483647.0);
      continue;
    }
    // y^2 <= a 2^e < (y + 1)^2 (for e < 0: floor(a 2^e)).
    const u128 n = e >= 0 ? static_cast<u128>(a) << e : static_cast<u128>(a) >> (-e);
    const u128 r = static_cast<u128>(y);
    EXPECT_TRUE(r * r <= n && (r + 1) * (r + 1) > n)
        << a << " e " << e;
  }
}

TEST(FixedSin, TableEntriesAreRoundedSines) {
  for (int k = 0; k <= 256; ++k) {
    const double want = std::sin(k * M_PI / 512.0) * 2147483648.0;  // libm: relative error ~1e-16
    EXPECT_LE(std::fabs(static_cast<double>(fx::kSinTable[k]) - want), 0.5 + 1e-6) << k;
  }
}

// The stated bound: |y - sin(a)| <= 2^-fy / 2 + 2.5e-10 + 2^-(31 + fa) for the exact value a of the raw
// angle (libm's sin in long double: far below).
void check_sin_cos(int fa, int fy, std::int32_t lo, std::int32_t hi, std::int64_t step) {
  const double lsb = std::ldexp(1.0, -fy), bound = 0.5 * lsb + 2.5e-10 + std::ldexp(1.0, -31 - fa) + 1e-17;
  double worst = 0.0;
  for (std::int64_t r = lo; r <= hi; r += step) {
    const std::int32_t a = static_cast<std::int32_t>(r);
    const long double x = std::ldexp(static_cast<long double>(a), -fa);
    const double es = std::fabs(fx::to_f64(fx::sin(a, fa, fy), fy) - static_cast<double>(std::sin(x)));
    const double ec = std::fabs(fx::to_f64(fx::cos(a, fa, fy), fy) - static_cast<double>(std::cos(x)));
    worst = std::max(worst, std::max(es, ec));
    ASSERT_LE(es, bound) << "sin at raw " << a << " frac " << fa;
    ASSERT_LE(ec, bound) << "cos at raw " << a << " frac " << fa;
  }
  std::printf("sin/cos fa %d fy %d: max error %.3f LSB (bound %.3f)\n", fa, fy, worst / lsb, bound / lsb);
}

TEST(FixedSin, SinAndCosWithinTheirBoundOnADenseGrid) {
  check_sin_cos(28, 30, -kMax, kMax, 8191);   // |a| < 8 rad: the Euler angles' format
  check_sin_cos(26, 30, -kMax, kMax, 40961);  // |a| < 32 rad: several turns
  check_sin_cos(30, 30, -(1 << 24), 1 << 24, 37);  // near 0, densely
  check_sin_cos(0, 30, -kMax, kMax, 1000003);     // huge angles: the exact reduction
  check_sin_cos(29, 20, -kMax, kMax, 104729);
}

TEST(FixedSin, KnownAnglesAndNaN) {
  const int fa = 28;
  EXPECT_EQ(fx::sin(0, fa, 30), 0);
  EXPECT_EQ(fx::cos(0, fa, 30), 1 << 30);
  const std::int32_t half_pi = fx::from_f64(M_PI / 2, fa);
  EXPECT_NEAR(fx::sin(half_pi, fa, 30), 1 << 30, 1);
  EXPECT_EQ(fx::sin(INT32_MIN, fa, 30), INT32_MIN);
  EXPECT_EQ(fx::cos(INT32_MIN, fa, 30), INT32_MIN);
}

TEST(FixedWrap, IsExactModularReductionInto_MinusPiPi) {
  EXPECT_EQ(fx::wrap(INT32_MIN, 26, 28), INT32_MIN);
  std::mt19937_64 rng(29);
  const long double two_pi = 6.283185307179586476925286766559005768L;
  for (int fa : {20, 26, 28, 30}) {
    const int fy = 28;
    const int G = fa + 32 < 59 ? fa + 32 : 59;
    for (int k = 0; k < 100000; ++k) {
      const std::int32_t a = random_raw(rng);
      const long double x = std::ldexp(static_cast<long double>(a), -fa);
      const long double w = x - two_pi * std::floor(x / two_pi + 0.5L);  // in [-pi, pi)
      const long double turns = std::fabs(std::floor(x / two_pi + 0.5L));
      const double y = fx::to_f64(fx::wrap(a, fa, fy), fy);
      const double bound = std::ldexp(0.5, -fy) + static_cast<double>(turns) * std::ldexp(1.0, -G) + 1e-15;
      // Within the bound of +-pi, either end is right.
      double err = std::fabs(y - static_cast<double>(w));
      if (M_PI - std::fabs(static_cast<double>(w)) < bound)
        err = std::min(err, std::fabs(y - static_cast<double>(w + (w < 0 ? two_pi : -two_pi))));
      ASSERT_LE(err, bound) << a << " frac " << fa;
      ASSERT_LE(y, M_PI + std::ldexp(0.5, -fy));
      ASSERT_GT(y, -M_PI - std::ldexp(0.5, -fy));
    }
  }
  // Inside (-pi, pi] wrap is the identity, up to the result's rounding.
  EXPECT_EQ(fx::wrap(fx::from_f64(3.0, 28), 28, 28), fx::from_f64(3.0, 28));
  EXPECT_EQ(fx::wrap(fx::from_f64(-1.0, 26), 26, 28), fx::from_f64(-1.0, 28));
}

TEST(FixedFinite, OnlyTheReservedValueIsNotFinite) {
  EXPECT_FALSE(fx::isfinite(INT32_MIN));
  EXPECT_TRUE(fx::isfinite(-kMax));
  EXPECT_TRUE(fx::isfinite(kMax));
  EXPECT_TRUE(fx::isfinite(0));
}

}  // namespace
