#pragma once
// Frequency responses of the hover model's states to its inputs from closed-loop flight logs
// (Tischler & Remple, "Aircraft and Rotorcraft System Identification", 2nd ed., Chs. 7-8: the
// method of CIFER that the paper's Sec. 2.2 follows through its reference [31]).
//
// The loop is closed, so the inputs are the measured u_b, not the injected chirp, and all inputs are
// taken together (multi-input, Tischler Sec. 9.2): at each frequency
//   H(w) = G_xu(w) G_uu(w)^-1          (n x m; G_xu = E[X U^H], G_uu = E[U U^H])
// with the spectral matrices by Welch's method: Hann windows overlapped by one half, each window's
// mean removed, zero-padded to a power of two for the FFT, averaged over the windows of all logs. The same for the
// measured disturbance mu_m of eq. (4) when the logs have it: H_mu = G_mu,u G_uu^-1, so that the model's response is
//   X = (jw I - A)^-1 (B Z(w) U + M),  H = (jw I - A)^-1 (B Z(w) + H_mu)   (hover_fit.h)
// where Z(w) = sinc(w T / 2) exp(-j w T / 2) is the zero-order hold of the logged command over its
// sampling interval T (the log holds each command over the period that follows its sample).
//
// Several window lengths are combined (composite windowing, Tischler Sec. 8.5): the longest holds
// kLongestWindowPeriods periods of omega_min, the others halve it, and a window serves the frequencies
// of which it holds at least kWindowPeriods periods. (Tischler's minimum is two; three halves the
// leakage of the lowest frequencies each window serves, which on the sweeps of the hover model moved
// the slow entries of A by 10-25 % with two.) The longest window is longer still because windowing a
// sweep leaves a deterministic error: the response, inside a window, to the inputs before it (the
// transient of the window's initial state) is attributed to the window's input. It repeats with the
// chirp, so no averaging over noise removes it; it shrinks with the window's length. On the default
// sweep (design/scenarios/sweep.yaml, identified plant) a longest window of three periods of 0.1 rad/s
// (188 s) left the speed damping A(u,u) 13.4 % off with the same error for every noise seed and none,
// five periods (314 s) 1.8 %; six or more leave a 990 s log too few windows (4 at half overlap) for
// the four-input spectral matrix G_uu.
// On a grid of points_per_decade frequencies equally spaced in log w, each window length's estimate
// at a grid point is the average of its FFT bins inside the grid cell (linear interpolation between
// the two nearest bins when the cell holds fewer than two), and the estimates of the window lengths are averaged with the weights of their random error,
//   1 / eps_r^2 = 2 n_d gamma^2 / (1 - gamma^2)   (Tischler eq. (7.60); n_d = windows x bins averaged),
// per state-input pair. gamma^2 is the partial coherence of state i with input j given the other
// inputs (Tischler Sec. 9.3): the coherence of the spectra conditioned on the other inputs,
//   G_ab.r = G_ab - G_ar G_rr^-1 G_rb,  gamma^2 = |G_xu.r|^2 / (G_uu.r G_xx.r).
// Before the transforms, logs sampled faster than 20 w_max / 2 pi are decimated by D: two passes of a
// D-sample moving average (nulls at the multiples of the new rate, where aliases of the band come from)
// and every D-th sample. The same linear filter on inputs and outputs cancels in H.
#include <Eigen/Dense>
#include <vector>

#include "amcgen/ident/ident_log.h"

namespace amcgen {

constexpr double kWindowPeriods = 3.0;
constexpr double kLongestWindowPeriods = 5.0;

struct SpectralOptions {
  double omega_min = 0.1, omega_max = 15.0;  ///< rad/s
  int points_per_decade = 20;
  int window_lengths = 5;  ///< the longest, then halved each time
};

struct FrequencyResponse {
  std::vector<double> omega;               ///< rad/s, the grid
  std::vector<Eigen::MatrixXcd> H;         ///< per frequency, states x inputs
  std::vector<Eigen::MatrixXcd> H_mu;      ///< per frequency, states x inputs (zero when the logs have no mu_m)
  std::vector<Eigen::MatrixXd> coherence;  ///< per frequency, states x inputs: partial coherence gamma^2
  /// per frequency, states x inputs: eps_r of the best window length (the lengths reuse the same data, so
  /// their composite is no more certain than its best part)
  std::vector<Eigen::MatrixXd> random_error;
  std::vector<double> windows_s;  ///< the window lengths used, s (after decimation)
  double dt = 0.0;                ///< the logs' sampling interval T, s (for Z(w))
  int decimation = 1;
  bool has_mu = false;
};

/// The composite frequency response of the logs (equal sampling intervals, each at least the longest
/// window long: kLongestWindowPeriods periods of omega_min). Throws InputError(file, 0, "t", why) when the logs' sampling
/// intervals differ, or a log holds no window of the longest length; std::invalid_argument for bad options (0 <
/// omega_min < omega_max, points_per_decade >= 2, window_lengths >= 1).
FrequencyResponse estimate_frequency_response(const std::vector<IdentLog>& logs, const SpectralOptions& opt);

/// Z(w) = sinc(w T / 2) exp(-j w T / 2): a command held over T, sampled at the start of the hold.
std::complex<double> zero_order_hold(double omega, double T);

}  // namespace amcgen
