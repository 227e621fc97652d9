#pragma once
// The discrete Fourier transform by the iterative radix-2 Cooley-Tukey algorithm (Cooley & Tukey 1965),
// for the spectral estimates of identification (spectra.h): X_k = sum_{n<N} x_n exp(-2 pi i k n / N).
#include <complex>
#include <vector>

namespace amcgen {

/// Transforms x in place. O(N log N), rounding error O(eps log N) relative to the norm of x.
/// Throws std::invalid_argument unless N = x.size() is a power of two (N >= 1).
void fft_in_place(std::vector<std::complex<double>>& x);

/// The smallest power of two >= n (n >= 1).
long next_power_of_two(long n);

}  // namespace amcgen
