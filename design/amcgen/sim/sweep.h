#pragma once
// Frequency sweeps for re-identification (paper Sec. 2.2; Tischler & Remple, "Aircraft and Rotorcraft
// System Identification", Ch. 5): while the basic controller holds hover, a chirp is added to one
// input channel of u_b at a time, as pilots fly sweeps on a stabilised vehicle. The loop stays closed,
// so the identification (amcgen/ident/) uses the measured u_b as the input, not the chirp.
//
// Scenario key (design/scenarios/sweep.yaml):
//   sweep: {channels: [alt, rol, pit, yaw], omega_rad_s: [lo, hi], duration: s, amplitude: a,
//           start: s, gap: s}
// where a is one amplitude for every channel or a list of one per channel, in the channels' order
// (pilots sweep the weakly coupled axes harder: Tischler Sec. 5.5).
// Channel k (in the order given) is swept over [start + k (duration + gap), ... + duration]:
//   d(tau) = a_k sin(phi(tau)),  tau in [0, duration],
// first two periods at lo (T_lead = 4 pi / lo: the windows of the lowest frequencies need whole
// periods, Tischler Sec. 5.6), then a logarithmic chirp from lo to hi over the rest T_log:
//   omega(tau) = lo k^(s),  s = (tau - T_lead) / T_log,  k = hi / lo,
//   phi = lo tau                                     for tau <= T_lead,
//   phi = lo T_lead + lo T_log (k^s - 1) / ln k      after (phi continuous, phi' = omega).
// a is in units of u_b, whose range is [-1, 1] (0.1 is a tenth of full deflection); the sum with
// the controller's command is saturated to [-1, 1] like any command.
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace amcgen {

struct SweepSpec {
  std::vector<int> channels;               ///< indices into u_b (0 alt, 1 rol, 2 pit, 3 yaw), in sweep order
  double omega_lo = 0.1, omega_hi = 15.0;  ///< rad/s, 0 < lo < hi
  double duration = 240.0;                 ///< s per channel, > T_lead = 4 pi / lo
  std::vector<double> amplitude;           ///< per channel, in the order of channels; units of u_b, in (0, 1]
  double start = 5.0, gap = 5.0;           ///< s: hover before the first sweep, between sweeps
  double end() const;                      ///< when the last sweep ends, s
};

/// The u_b channel names of the sweep key, in u_b's order: alt, rol, pit, yaw.
const std::vector<std::string>& sweep_channel_names();

/// The sweep's addition to u_b at time t (zero outside the sweeps), by the formula above.
Eigen::Vector4d sweep_input(const SweepSpec& s, double t);

}  // namespace amcgen
