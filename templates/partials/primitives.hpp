// The arithmetic primitives every generated controller uses, and the design tool's bit-accurate model
// too (gen/codegen/interpret.h includes this file): one definition, so that a difference between the
// generated code and the model is a bug in the rendering or a portability bug, never two libraries.
// No libm: sin and cos are evaluated here (Cody-Waite reduction to [-pi/4, pi/4], Taylor polynomials
// in Horner form), so the results are bit-identical on every IEEE machine that does not contract or
// reorder (build with -ffp-contract=off, no -ffast-math; on armhf, VFP and not NEON for floating point).
// std::sqrt and std::fmod are correctly rounded / exact by IEEE 754 and C, so they are used.
#include <cmath>
#include <cstdint>
#include <cstring>

namespace amc {
namespace prim {

template <class T>
struct trig_constants;
// pi/2 = P1 + P2 + P3: P1 and P2 have 12 (float) or 26 (double) significant bits, so k * P1 and k * P2
// are exact for the quadrant counts |k| < 2^11 that angles of this controller produce.
template <>
struct trig_constants<float> {
  static constexpr float two_over_pi = 0.636619772f;
  static constexpr float P1 = 1.5703125f;
  static constexpr float P2 = 4.837512969970703125e-4f;
  static constexpr float P3 = 7.549789954891882e-08f;
};
template <>
struct trig_constants<double> {
  static constexpr double two_over_pi = 0.6366197723675814;
  static constexpr double P1 = 1.5707963109016418;
  static constexpr double P2 = 1.5893254712295857e-08;
  static constexpr double P3 = 6.123233995736766e-17;
};

// sin r and cos r for |r| <= pi/4 by their Taylor series: the first omitted term is below
// 2e-9 |r| (float, to r^9 and r^10) and 2e-19 |r| (double, to r^17 and r^18) of the result.
inline float sin_kernel(float r) {
  const float z = r * r;
  return r + r * z * (-1.66666667e-1f + z * (8.33333333e-3f + z * (-1.98412698e-4f + z * 2.75573192e-6f)));
}
inline float cos_kernel(float r) {
  const float z = r * r;
  return 1.0f + z * (-0.5f + z * (4.16666667e-2f + z * (-1.38888889e-3f + z * (2.48015873e-5f + z * -2.75573192e-7f))));
}
inline double sin_kernel(double r) {
  const double z = r * r;
  return r + r * z * (-1.6666666666666666e-1 + z * (8.3333333333333332e-3 + z * (-1.9841269841269841e-4 +
         z * (2.7557319223985893e-6 + z * (-2.505210838544172e-8 + z * (1.6059043836821613e-10 +
         z * (-7.6471637318198164e-13 + z * 2.8114572543455206e-15)))))));
}
inline double cos_kernel(double r) {
  const double z = r * r;
  return 1.0 + z * (-0.5 + z * (4.1666666666666664e-2 + z * (-1.3888888888888889e-3 + z * (2.4801587301587302e-5 +
         z * (-2.7557319223985888e-7 + z * (2.08767569878681e-9 + z * (-1.1470745597729725e-11 +
         z * (4.7794773323873853e-14 + z * -1.5619206968586225e-16))))))));
}

// x = k pi/2 + r; returns r and the quadrant k mod 4.
template <class T>
inline T reduce(T x, int& quadrant) {
  using C = trig_constants<T>;
  // A non-finite or huge angle (only in a step that is refused or out of its input ranges) reduces as 0:
  // converting it to an integer would be undefined behaviour (found by tests/fuzz/step_fuzz.cc).
  const T t0 = x * C::two_over_pi;
  const T t = (t0 > T(-1e9) && t0 < T(1e9)) ? t0 : T(0);
  const long k = static_cast<long>(t < T(0) ? t - T(0.5) : t + T(0.5));
  const T kf = static_cast<T>(k);
  quadrant = static_cast<int>(k & 3L);
  return ((x - kf * C::P1) - kf * C::P2) - kf * C::P3;
}

template <class T>
inline T sin(T x) {
  int q = 0;
  const T r = reduce(x, q);
  switch (q) {
    case 0: return sin_kernel(r);
    case 1: return cos_kernel(r);
    case 2: return -sin_kernel(r);
    default: return -cos_kernel(r);
  }
}

template <class T>
inline T cos(T x) {
  int q = 0;
  const T r = reduce(x, q);
  switch (q) {
    case 0: return cos_kernel(r);
    case 1: return -sin_kernel(r);
    case 2: return -cos_kernel(r);
    default: return sin_kernel(r);
  }
}

template <class T>
inline bool isfinite(T x) {
  return x - x == x - x;  // false for NaN and +-Inf (x - x is NaN), without libm or fast-math assumptions
}

/// a wrapped to (-pi, pi], as the reference's wrap_angle: fmod is exact.
template <class T>
inline T wrap(T a) {
  const T two_pi = static_cast<T>(6.283185307179586476925286766559);
  const T pi = static_cast<T>(3.141592653589793238462643383279);
  T r = std::fmod(a + pi, two_pi);
  if (r <= T(0)) r += two_pi;
  return r - pi;
}

/// sqrt(max(a, 0)) that keeps a NaN a NaN (a step's finiteness check must see it).
template <class T>
inline T sqrt_nonneg(T a) {
  return a > T(0) ? std::sqrt(a) : (a == a ? T(0) : a);
}

template <class T>
inline T min(T a, T b) {
  return b < a ? b : a;
}
template <class T>
inline T max(T a, T b) {
  return a < b ? b : a;
}

}  // namespace prim

// ---------------------------------------------------------------------------------------------------
// fixed32 (namespace amc::fx): integer arithmetic only (<cstdint>), no libm, no heap, no exceptions.
//
// A number is an int32_t raw value r in a Q format with `frac` fraction bits: value = r * 2^-frac. The
// format of every signal is fixed by the generator (gen/codegen/formats.h); the shifts below are its
// constants. Saturation is symmetric, to +-(2^31 - 1): the raw value INT32_MIN is reserved for "not a
// number" (kNaN), what a non-finite double converts to. Every operation with a NaN operand gives NaN
// (comparisons give false, as IEEE's do); `select` passes on only the side it chooses.
//
// No undefined behaviour: every product is of two 32-bit values in 64 bits; sums are accumulated in
// 64 bits with a fraction chosen by the generator so that no partial sum can reach 2^62 (formats.h
// proves it from the formats alone, for any raw operands); a left shift of a signed value is written
// as a multiplication by a power of two that cannot overflow. Right shifts of negative int64 values
// are implementation-defined in C++17: GCC and Clang define them as arithmetic (floor), which the
// static_assert below checks.
namespace fx {

constexpr std::int32_t kNaN = INT32_MIN;
constexpr std::int32_t kMax = INT32_MAX;  ///< saturation bound, symmetric: -kMax .. kMax

static_assert((static_cast<std::int64_t>(-3) >> 1) == -2, "amc::fx needs an arithmetic right shift of int64");

/// 2^e, exactly (a double, |e| <= 1000): no libm.
inline double pow2(int e) {
  double p = 1.0;
  const double f = e < 0 ? 0.5 : 2.0;
  for (int i = e < 0 ? -e : e; i > 0; --i) p *= f;
  return p;
}

/// floor(v * 2^-s) for s > 0; v * 2^-s, exactly, for s <= 0 (the caller guarantees it fits).
inline std::int64_t shift(std::int64_t v, int s) {
  if (s <= 0) return v * (static_cast<std::int64_t>(1) << -s);
  return v >> (s < 63 ? s : 63);  // for |v| < 2^63 and s >= 63, floor(v / 2^s) is v >> 63
}

/// v saturated to [-kMax, kMax].
inline std::int32_t sat(std::int64_t v) {
  return v > kMax ? kMax : v < -kMax ? -kMax : static_cast<std::int32_t>(v);
}

/// kNaN if `nan`, else v: without a branch (a straight-line step of a thousand operations compiles
/// much faster, and runs in constant time).
inline std::int32_t nan_if(bool nan, std::int32_t v) {
  return static_cast<std::int32_t>(v ^ ((v ^ kNaN) & -static_cast<std::int32_t>(nan)));
}
inline bool either_nan(std::int32_t a, std::int32_t b) { return static_cast<bool>((a == kNaN) | (b == kNaN)); }

/// The double x in the format frac: round half up (floor(x 2^frac + 1/2)), saturated; NaN and
/// +-Inf give kNaN.
inline std::int32_t from_f64(double x, int frac) {
  if (!(x - x == x - x)) return kNaN;
  const double y = x * pow2(frac);
  if (y >= 2147483647.5) return kMax;
  if (y < -2147483647.5) return -kMax;
  const double z = y + 0.5;  // exact: |y| < 2^31, so its ulp is at most 2^-22
  std::int64_t t = static_cast<std::int64_t>(z);  // truncates toward zero
  if (static_cast<double>(t) > z) --t;           // floor
  return static_cast<std::int32_t>(t);
}

/// The value of a raw number (exact); kNaN gives a quiet NaN (GCC's and Clang's __builtin_nan: no <cmath>).
inline double to_f64(std::int32_t r, int frac) {
  if (r == kNaN) return __builtin_nan("");
  return static_cast<double>(r) * pow2(-frac);
}

/// A sum in progress: the exact 64-bit accumulator (in the sum's accumulator format) and whether an
/// operand was NaN. The generator bounds |v| < 2^62 for every partial sum.
struct acc {
  std::int64_t v;
  bool nan;
};
inline acc operator+(acc x, acc y) { return acc{x.v + y.v, static_cast<bool>(x.nan | y.nan)}; }

/// The terms of y = bias + sum c_k x_k + sum s_k a_k b_k, each shifted by s to the accumulator
/// (floor(t 2^-s), or exact for s <= 0) after its sign is applied:
inline acc bias(std::int64_t b) { return acc{b, false}; }  ///< the bias, already in the accumulator's format
inline acc lin(std::int32_t c, std::int32_t x, int s) {    ///< c x: c the coefficient's raw value (signed)
  return acc{shift(static_cast<std::int64_t>(c) * x, s), x == kNaN};
}
inline acc mul(std::int32_t a, std::int32_t b, int s) {  ///< +a b, the product exact in 64 bits
  return acc{shift(static_cast<std::int64_t>(a) * b, s), either_nan(a, b)};
}
inline acc nmul(std::int32_t a, std::int32_t b, int s) {  ///< -a b
  return acc{shift(-(static_cast<std::int64_t>(a) * b), s), either_nan(a, b)};
}

/// The accumulator x (fraction F) in y's format (fraction F - s): rounded once, half up, for s > 0;
/// shifted exactly for s <= 0; saturated; kNaN when an operand was NaN.
inline std::int32_t round_sat(acc x, int s) {
  std::int32_t r;
  if (s > 0) {
    const int k = s < 63 ? s : 63;
    r = sat((x.v + (static_cast<std::int64_t>(1) << (k - 1))) >> k);
  } else if (-s > 31) {
    r = x.v > 0 ? kMax : x.v < 0 ? -kMax : 0;
  } else {
    const std::int64_t lim = static_cast<std::int64_t>(kMax) >> -s;
    r = x.v > lim ? kMax : x.v < -lim ? -kMax : static_cast<std::int32_t>(x.v * (static_cast<std::int64_t>(1) << -s));
  }
  return nan_if(x.nan, r);
}

/// x from the format `from` to the format `to` (rounded half up, or exact; saturated).
inline std::int32_t conv(std::int32_t x, int from, int to) { return round_sat(acc{x, x == kNaN}, from - to); }

/// a (fraction fa) < b (fraction fb), exactly (both aligned to the finer format in 64 bits); false
/// when either is NaN. A left shift beyond 32 bits cannot change the outcome (|b| < 2^31 <= 2^32 |a|
/// for a != 0), so it is capped there.
inline bool less(std::int32_t a, int fa, std::int32_t b, int fb) {
  const int la = fb > fa ? (fb - fa < 32 ? fb - fa : 32) : 0;
  const int lb = fa > fb ? (fa - fb < 32 ? fa - fb : 32) : 0;
  const bool lt = static_cast<std::int64_t>(a) * (static_cast<std::int64_t>(1) << la) <
                  static_cast<std::int64_t>(b) * (static_cast<std::int64_t>(1) << lb);
  return static_cast<bool>(lt & !either_nan(a, b));
}

/// x from the format `from` to the format `to`, toward zero (or exact; saturated): |result| <= |x|.
inline std::int32_t conv_toward_zero(std::int32_t x, int from, int to) {
  if (from <= to || x == kNaN) return conv(x, from, to);
  const int k = from - to < 31 ? from - to : 31;
  return x >= 0 ? x >> k : -((-x) >> k);  // -x: x > kNaN = INT32_MIN
}

/// min and max as the float primitives choose (b < a ? b : a; a < b ? b : a), the choice converted to
/// y's format (fraction fy) toward zero; NaN when either operand is. With the generator's clamp limits
/// rounded toward zero too (formats.cc), a clamped value never lands beyond its limit.
inline std::int32_t min(std::int32_t a, int fa, std::int32_t b, int fb, int fy) {
  return nan_if(either_nan(a, b), less(b, fb, a, fa) ? conv_toward_zero(b, fb, fy) : conv_toward_zero(a, fa, fy));
}
inline std::int32_t max(std::int32_t a, int fa, std::int32_t b, int fb, int fy) {
  return nan_if(either_nan(a, b), less(a, fa, b, fb) ? conv_toward_zero(b, fb, fy) : conv_toward_zero(a, fa, fy));
}

inline bool isfinite(std::int32_t a) { return a != kNaN; }

/// y = a / b truncated toward zero, with s = fy + fb - fa, saturated; NaN when a or b is NaN or b is 0
/// (where IEEE would give an infinity or a NaN). |a| 2^s < 2^63: the generator checks it (s <= 32 for
/// any a; up to 62 for a constant numerator).
inline std::int32_t div(std::int32_t a, std::int32_t b, int s) {
  const bool nan = static_cast<bool>(either_nan(a, b) | (b == 0));
  const std::int64_t d = nan ? 1 : b;  // never divides by 0
  std::int32_t q;
  if (s >= 0) {
    q = sat(static_cast<std::int64_t>(a) * (static_cast<std::int64_t>(1) << s) / d);
  } else {  // |b 2^32| > |a|: beyond 32 bits the quotient is 0, as at 32
    const int r = -s < 32 ? -s : 32;
    q = static_cast<std::int32_t>(static_cast<std::int64_t>(a) / (d * (static_cast<std::int64_t>(1) << r)));
  }
  return nan_if(nan, q);
}

/// floor(sqrt(n)), exactly: the digit-by-digit method, 32 iterations whatever n.
inline std::uint64_t isqrt(std::uint64_t n) {
  std::uint64_t r = 0;
  for (std::uint64_t bit = static_cast<std::uint64_t>(1) << 62; bit != 0; bit >>= 2) {
    if (n >= r + bit) {
      n -= r + bit;
      r = (r >> 1) + bit;
    } else {
      r >>= 1;
    }
  }
  return r;
}

/// y = sqrt(max(a, 0)) rounded down: floor(sqrt(a 2^e)) with e = 2 fy - fa (e <= 33: the generator
/// checks it; for e < 0, floor(sqrt(floor(a 2^e))) is the same); NaN stays NaN.
inline std::int32_t sqrt(std::int32_t a, int e) {
  const std::uint64_t p = a > 0 ? static_cast<std::uint64_t>(a) : 0;
  const std::uint64_t n = e >= 0 ? p << e : p >> (-e < 63 ? -e : 63);
  return nan_if(a == kNaN, sat(static_cast<std::int64_t>(isqrt(n))));
}

/// The angle a (fraction fa, -31 <= fa <= 60) as a 64-bit turn count T = a / (2 pi) 2^64 mod 2^64:
/// wrap-around is free. With C = 2^66 / (2 pi) rounded to 64 bits (C_hi 2^32 + C_lo), z = floor(a C / 2^32)
/// is exact in int64 (|z| < 2^62.4) and T = z 2^(30 - fa) (rounded to nearest when fa > 30). Errors: the
/// floor of z (2^(30 - fa) units of 2^-64 turn) and C's rounding (|a| 2^(-fa - 3) units): below
/// 2^-(31 + fa) rad together.
inline std::uint64_t turns(std::int32_t a, int fa) {
  constexpr std::int64_t C_hi = 2734261102;  // 2^66 / (2 pi) = 0xa2f9836e4e44152a (rounded)
  constexpr std::int64_t C_lo = 1313084714;
  const std::int64_t z = static_cast<std::int64_t>(a) * C_hi + ((static_cast<std::int64_t>(a) * C_lo) >> 32);
  const int sh = fa + 2;
  if (sh <= 32) return static_cast<std::uint64_t>(z) << (32 - sh);
  return static_cast<std::uint64_t>((z + (static_cast<std::int64_t>(1) << (sh - 33))) >> (sh - 32));
}

/// sin(k pi / 512) 2^31, k = 0..256, rounded to nearest (tests/unit/gen/fixed_primitives_test.cc checks them).
inline constexpr std::uint32_t kSinTable[257] = {
    0u, 13176712u, 26352928u, 39528151u, 52701887u, 65873638u,
    79042909u, 92209205u, 105372028u, 118530885u, 131685278u, 144834714u,
    157978697u, 171116733u, 184248325u, 197372981u, 210490206u, 223599506u,
    236700388u, 249792358u, 262874923u, 275947592u, 289009871u, 302061269u,
    315101295u, 328129457u, 341145265u, 354148230u, 367137861u, 380113669u,
    393075166u, 406021865u, 418953276u, 431868915u, 444768294u, 457650927u,
    470516330u, 483364019u, 496193509u, 509004318u, 521795963u, 534567963u,
    547319836u, 560051104u, 572761285u, 585449903u, 598116479u, 610760536u,
    623381598u, 635979190u, 648552838u, 661102068u, 673626408u, 686125387u,
    698598533u, 711045377u, 723465451u, 735858287u, 748223418u, 760560380u,
    772868706u, 785147934u, 797397602u, 809617249u, 821806413u, 833964638u,
    846091463u, 858186435u, 870249095u, 882278992u, 894275671u, 906238681u,
    918167572u, 930061894u, 941921200u, 953745043u, 965532978u, 977284562u,
    988999351u, 1000676905u, 1012316784u, 1023918550u, 1035481766u, 1047005996u,
    1058490808u, 1069935768u, 1081340445u, 1092704411u, 1104027237u, 1115308496u,
    1126547765u, 1137744621u, 1148898640u, 1160009405u, 1171076495u, 1182099496u,
    1193077991u, 1204011567u, 1214899813u, 1225742318u, 1236538675u, 1247288478u,
    1257991320u, 1268646800u, 1279254516u, 1289814068u, 1300325060u, 1310787095u,
    1321199781u, 1331562723u, 1341875533u, 1352137822u, 1362349204u, 1372509294u,
    1382617710u, 1392674072u, 1402678000u, 1412629117u, 1422527051u, 1432371426u,
    1442161874u, 1451898025u, 1461579514u, 1471205974u, 1480777044u, 1490292364u,
    1499751576u, 1509154322u, 1518500250u, 1527789007u, 1537020244u, 1546193612u,
    1555308768u, 1564365367u, 1573363068u, 1582301533u, 1591180426u, 1599999411u,
    1608758157u, 1617456335u, 1626093616u, 1634669676u, 1643184191u, 1651636841u,
    1660027308u, 1668355276u, 1676620432u, 1684822463u, 1692961062u, 1701035922u,
    1709046739u, 1716993211u, 1724875040u, 1732691928u, 1740443581u, 1748129707u,
    1755750017u, 1763304224u, 1770792044u, 1778213194u, 1785567396u, 1792854372u,
    1800073849u, 1807225553u, 1814309216u, 1821324572u, 1828271356u, 1835149306u,
    1841958164u, 1848697674u, 1855367581u, 1861967634u, 1868497586u, 1874957189u,
    1881346202u, 1887664383u, 1893911494u, 1900087301u, 1906191570u, 1912224073u,
    1918184581u, 1924072871u, 1929888720u, 1935631910u, 1941302225u, 1946899451u,
    1952423377u, 1957873796u, 1963250501u, 1968553292u, 1973781967u, 1978936331u,
    1984016189u, 1989021350u, 1993951625u, 1998806829u, 2003586779u, 2008291295u,
    2012920201u, 2017473321u, 2021950484u, 2026351522u, 2030676269u, 2034924562u,
    2039096241u, 2043191150u, 2047209133u, 2051150040u, 2055013723u, 2058800036u,
    2062508835u, 2066139983u, 2069693342u, 2073168777u, 2076566160u, 2079885360u,
    2083126254u, 2086288720u, 2089372638u, 2092377892u, 2095304370u, 2098151960u,
    2100920556u, 2103610054u, 2106220352u, 2108751352u, 2111202959u, 2113575080u,
    2115867626u, 2118080511u, 2120213651u, 2122266967u, 2124240380u, 2126133817u,
    2127947206u, 2129680480u, 2131333572u, 2132906420u, 2134398966u, 2135811153u,
    2137142927u, 2138394240u, 2139565043u, 2140655293u, 2141664948u, 2142593971u,
    2143442326u, 2144209982u, 2144896910u, 2145503083u, 2146028480u, 2146473080u,
    2146836866u, 2147119825u, 2147321946u, 2147443222u, 2147483648u,
};

/// sin(2 pi T / 2^64) in Q50 (value * 2^50). T = quadrant (2 bits) | k (8 bits) | 54 bits: the angle in
/// the quadrant is x = k h + d, h = pi / 512, d = u h with u in [0, 1) (Q31, the residue truncated), and
///   sin x = S_k cos d + S_{256-k} sin d,  cos x = S_{256-k} cos d - S_k sin d  (S the table),
///   sin d = h u - (h^3 / 6) u^3,  1 - cos d = (h^2 / 2) u^2 - (h^4 / 24) u^4
/// (the first omitted terms are below 2^-43). Every product is of two values below 2^32 (in 64 bits).
/// Error before the final rounding, below 2.5e-10: the table's rounding (2^-32), the truncations to
/// Q39 and Q45 and of u (together below 2^-36.8).
inline std::int64_t sin_turns_q50(std::uint64_t T) {
  constexpr std::int64_t H1 = 3373259426;  // h 2^39
  constexpr std::int64_t H3 = 2774394673;  // h^3 / 6 2^56
  constexpr std::int64_t H2 = 2649351758;  // h^2 / 2 2^47
  constexpr std::int64_t H4 = 2179004481;  // h^4 / 24 2^65
  const unsigned quadrant = static_cast<unsigned>(T >> 62);
  const unsigned k = static_cast<unsigned>(T >> 54) & 255u;
  const std::int64_t u = static_cast<std::int64_t>((T & ((static_cast<std::uint64_t>(1) << 54) - 1)) >> 23);  // Q31
  const std::int64_t u2 = (u * u) >> 31, u3 = (u2 * u) >> 31, u4 = (u2 * u2) >> 31;
  const std::int64_t sin_d = ((H1 * u) >> 31) - ((H3 * u3) >> 48);    // Q39
  const std::int64_t one_m_cos_d = ((H2 * u2) >> 33) - ((H4 * u4) >> 51);  // Q45
  const std::int64_t S = kSinTable[k], C = kSinTable[256 - k];       // Q31
  const std::int64_t s = S * (static_cast<std::int64_t>(1) << 19) - ((S * one_m_cos_d) >> 26) + ((C * sin_d) >> 20);
  const std::int64_t c = C * (static_cast<std::int64_t>(1) << 19) - ((C * one_m_cos_d) >> 26) - ((S * sin_d) >> 20);
  switch (quadrant) {
    case 0: return s;
    case 1: return c;
    case 2: return -s;
    default: return -c;
  }
}

/// y = sin(a), cos(a) for a in the format fa, y in the format fy (fy <= 50), rounded half up:
/// |y - sin a| <= 2^-fy / 2 + 2.5e-10 + 2^-(31 + fa) (the last from turns(); 0.77 LSB for fy = 30 and the
/// angles' fa >= 26).
inline std::int32_t sin(std::int32_t a, int fa, int fy) {
  return round_sat(acc{sin_turns_q50(turns(a, fa)), a == kNaN}, 50 - fy);
}
inline std::int32_t cos(std::int32_t a, int fa, int fy) {
  return round_sat(acc{sin_turns_q50(turns(a, fa) + (static_cast<std::uint64_t>(1) << 62)), a == kNaN}, 50 - fy);
}

/// y = a wrapped to (-pi, pi] (a in the format fa, -31 <= fa <= 59, y in fy), by exact integer arithmetic
/// modulo P = 2 pi 2^G rounded (G = min(fa + 32, 59): P 2^-G is 2 pi to within 2^-G): a 2^G = k P + r
/// with r in (-P/2, P/2], then y = r rounded half up to fy. Error: 2^-fy / 2 + |k| 2^-G (and within it
/// of +-pi, where wrap jumps, either end).
inline std::int32_t wrap(std::int32_t a, int fa, int fy) {
  constexpr std::int64_t two_pi_q59 = 3622009729038561421;  // 2 pi 2^59, rounded
  const int G = fa + 32 < 59 ? fa + 32 : 59;
  const std::int64_t P = G == 59 ? two_pi_q59 : (two_pi_q59 + (static_cast<std::int64_t>(1) << (58 - G))) >> (59 - G);
  const std::int64_t X = static_cast<std::int64_t>(a) * (static_cast<std::int64_t>(1) << (G - fa));
  std::int64_t r = X % P;  // |r| < P < 2^62, sign of X
  if (2 * r > P) r -= P;
  if (2 * r <= -P) r += P;
  return round_sat(acc{r, a == kNaN}, G - fy);
}

}  // namespace fx
}  // namespace amc
