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
  const T t = x * C::two_over_pi;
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
}  // namespace amc
