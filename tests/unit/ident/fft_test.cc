#include "amcgen/ident/fft.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace amcgen {
namespace {

TEST(Fft, MatchesTheDirectSumOfTheDefinition) {
  for (std::size_t N : {1u, 2u, 8u, 256u}) {
    std::vector<std::complex<double>> x(N);
    for (std::size_t n = 0; n < N; ++n) x[n] = {std::sin(0.7 * n + 0.3), std::cos(1.9 * n * n)};
    std::vector<std::complex<double>> X = x;
    fft_in_place(X);
    double norm = 0.0;
    for (const auto& v : x) norm += std::norm(v);
    norm = std::sqrt(norm * N);  // |X_k| <= sqrt(N) |x|
    for (std::size_t k = 0; k < N; ++k) {
      std::complex<double> s = 0.0;
      for (std::size_t n = 0; n < N; ++n) s += x[n] * std::polar(1.0, -2.0 * M_PI * double(k * n % N) / double(N));
      // Both sums carry O(eps log N) and O(eps N) relative round-off: 4 N eps |X|.
      EXPECT_LE(std::abs(X[k] - s), 4.0 * N * std::numeric_limits<double>::epsilon() * norm) << "N " << N << " k " << k;
    }
  }
}

TEST(Fft, RefusesALengthThatIsNotAPowerOfTwo) {
  std::vector<std::complex<double>> x(12);
  EXPECT_THROW(fft_in_place(x), std::invalid_argument);
  EXPECT_EQ(next_power_of_two(1), 1);
  EXPECT_EQ(next_power_of_two(1025), 2048);
}

}  // namespace
}  // namespace amcgen
