#include "amcgen/ident/fft.h"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace amcgen {

long next_power_of_two(long n) {
  long p = 1;
  while (p < n) p *= 2;
  return p;
}

void fft_in_place(std::vector<std::complex<double>>& x) {
  const std::size_t N = x.size();
  if (N == 0 || (N & (N - 1)) != 0) throw std::invalid_argument("fft_in_place: the length must be a power of two");
  // Bit-reversal permutation, then log2 N stages of butterflies.
  for (std::size_t i = 1, j = 0; i < N; ++i) {
    std::size_t bit = N >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(x[i], x[j]);
  }
  for (std::size_t len = 2; len <= N; len <<= 1) {
    const double a = -2.0 * M_PI / static_cast<double>(len);
    const std::size_t half = len / 2;
    // Twiddles computed directly (not by repeated multiplication), so the error does not grow with N.
    std::vector<std::complex<double>> w(half);
    for (std::size_t k = 0; k < half; ++k) w[k] = std::polar(1.0, a * static_cast<double>(k));
    for (std::size_t i = 0; i < N; i += len)
      for (std::size_t k = 0; k < half; ++k) {
        const std::complex<double> t = w[k] * x[i + k + half];
        x[i + k + half] = x[i + k] - t;
        x[i + k] += t;
      }
  }
}

}  // namespace amcgen
