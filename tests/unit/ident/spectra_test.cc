#include "amcgen/ident/spectra.h"

#include <gtest/gtest.h>

#include "amcgen/ident/hover_fit.h"
#include "synthetic_log.h"

namespace amcgen {
namespace {

// A stable two-input, two-state system with a coupling: x1' = -x1 + 2 u1, x2' = x1 - 0.5 x2 + u2.
Eigen::MatrixXd A2() { return test::two_state_A(-0.5); }
Eigen::MatrixXd B2() { return test::two_state_B(); }

TEST(FrequencyResponse, RecoversAKnownTwoInputSystemWithItsHold) {
  // 800 s at 50 Hz of independent random inputs: the multi-input estimate G_xu G_uu^-1 is the true
  // (jw I - A)^-1 B Z(w) but for the Welch estimate's random error eps_r (Tischler eq. (7.60)), which
  // assumes independent averages (the half-overlapped windows and a cell's adjacent bins are not: 5 eps_r
  // allowed), plus the leakage bias of a window against the system's memory (x2's time constant 2 s
  // against the 6.5 s windows that serve 3-10 rad/s: 2 % allowed); eps_r itself below 6 % (measured
  // 3.6 %, at the lowest frequency, which the longest windows, 105 s, serve; the largest error there,
  // 5.9 %). The spurious coherence of x1 with u2 stays below 0.1 (measured; 0.24 with half the log).
  const IdentLog log = test::synthetic_log(A2(), B2(), 0.02, 40000, 7);
  SpectralOptions o;
  o.omega_min = 0.3;
  o.omega_max = 10.0;
  const FrequencyResponse fr = estimate_frequency_response({log}, o);
  ASSERT_GT(fr.omega.size(), 20u);
  EXPECT_EQ(fr.decimation, 1);
  EXPECT_FALSE(fr.has_mu);
  for (std::size_t k = 0; k < fr.omega.size(); ++k) {
    const Eigen::MatrixXcd T = model_response(A2(), B2(), fr, k);
    for (Eigen::Index i = 0; i < 2; ++i)
      for (Eigen::Index j = 0; j < 2; ++j) {
        if (T(i, j) == 0.0) {  // x1 does not hear u2: no coherence either
          EXPECT_LT(fr.coherence[k](i, j), 0.2) << fr.omega[k];
          continue;
        }
        EXPECT_GT(fr.coherence[k](i, j), 0.8) << fr.omega[k] << " " << i << j;
        const double e = std::abs(fr.H[k](i, j) / T(i, j) - 1.0), eps = fr.random_error[k](i, j);
        EXPECT_LT(e, 5.0 * eps + 0.02) << fr.omega[k] << " " << i << j;
        EXPECT_LT(eps, 0.06) << fr.omega[k] << " " << i << j;
      }
  }
}

TEST(FrequencyResponse, RefusesALogShorterThanTheLongestWindow) {
  const IdentLog log =
      test::synthetic_log(A2(), B2(), 0.02, 1000, 7);  // 20 s, the window 5 periods of 0.3 rad/s = 105 s
  SpectralOptions o;
  o.omega_min = 0.3;
  EXPECT_THROW(estimate_frequency_response({log}, o), InputError);
}

TEST(ZeroOrderHold, IsTheHeldSamplesTransform) {
  // Z(w) = sinc(wT/2) exp(-j w T / 2): at w T = pi, |Z| = 2 / pi, arg Z = -pi / 2.
  const std::complex<double> z = zero_order_hold(M_PI / 0.01, 0.01);
  EXPECT_NEAR(std::abs(z), 2.0 / M_PI, 1e-15);
  EXPECT_NEAR(std::arg(z), -M_PI / 2, 1e-15);
  EXPECT_EQ(zero_order_hold(0.0, 0.01), 1.0);
}

}  // namespace
}  // namespace amcgen
