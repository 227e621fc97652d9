#pragma once
// The structured fit of the hover model of eq. (5) to frequency responses (spectra.h), in the manner
// of CIFER's state-space identification (Tischler & Remple, Chs. 10-11).
//
// The model keeps the spec's states, inputs and zero pattern. Its kinematic rows (a row x_i' = x_k, a
// single 1 in A and none of B: phi' = p, theta' = q, psi' = r) are fixed; every other nonzero entry of
// A and B is free. The model's response, with the zero-order hold Z(w) of the logged commands and the
// measured disturbance's response H_mu (spectra.h), is
//   T(w) = (jw I - A)^-1 (B Z(w) + H_mu(w)).
// A state-input pair is fitted when at least min_points grid frequencies have partial coherence
// gamma^2 >= coherence_min. (Eight at the default 20 points per decade: a factor of about 2.5 in
// frequency. The lowest frequencies are served by the few windows of the longest length only, where
// a partial coherence given three other inputs reaches 0.6 by chance; on the default sweep an
// off-axis pair coherent at six points of 0.1-0.2 rad/s pulled B(p,rol) 6 % off for one noise seed,
// and the pairs it drops cost nothing of the accuracy of the others.) Its cost over those frequencies
// (Tischler eq. (10.19)) is
//   J = 20 / n_w sum_w W_gamma [ (20 log10 |T^/T|)^2 + 0.01745 (arg(T^/T) in deg)^2 ],
//   W_gamma = [1.58 (1 - exp(-gamma^2))]^2,
// and the fit minimises the sum of the pairs' costs over the free entries, scaled by their starting
// values, with NLopt's L-BFGS (Nocedal 1980; the gradient 2 J_r' r from the Jacobian below) from the
// spec's model.
//
// A pair whose cost stays above max_channel_cost (200, Tischler's guideline for one response) follows
// dynamics the structure does not have (e.g. the nonlinear coupling of yaw into u): the worst such pair
// is dropped (HoverFit::excluded) and the fit repeated from the start, until none is left.
//
// Accuracy (Tischler Sec. 11.3): with r the residuals whose squares make the cost and J_r their Jacobian
// in the parameters (analytic, as for the gradient), s^2 = r'r / (N_r - n_p) and C = s^2 (J_r' J_r)^-1:
//   Cramer-Rao bound CR_i = sqrt(C_ii); insensitivity I_i = s / sqrt((J_r' J_r)_ii);
//   a parameter is flagged insensitive when I_i > 10 % of |theta_i|, and correlated when CR_i > 20 %
//   of |theta_i| without being insensitive (Tischler's guidelines), with its most correlated partner.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "amcgen/ident/spectra.h"
#include "amcgen/model/spec.h"

namespace amcgen {

struct FitOptions {
  double coherence_min = 0.6;
  int min_points = 8;
  double max_channel_cost = 200.0;
  int max_evaluations = 2000;
  double xtol_rel = 1e-8;
};

struct FitParameter {
  std::string name;  ///< "A(u,theta)" or "B(w,alt)"
  bool in_B = false;
  int row = 0, col = 0;
  double start = 0.0, value = 0.0;
  double cr_bound = 0.0, cr_percent = 0.0, insensitivity_percent = 0.0;
  double max_correlation = 0.0;  ///< the largest |correlation| with another parameter
  std::string most_correlated;   ///< that parameter's name
  bool insensitive = false, correlated = false;
};

struct ChannelFit {
  int state = 0, input = 0;
  std::vector<int> points;                ///< indices into the frequency grid with gamma^2 >= coherence_min
  double omega_lo = 0.0, omega_hi = 0.0;  ///< the range of those points, rad/s
  double mean_coherence = 0.0;            ///< over those points
  double cost_start = 0.0, cost = 0.0;
};

struct HoverFit {
  Eigen::MatrixXd A, B;
  std::vector<FitParameter> parameters;
  std::vector<ChannelFit> channels;  ///< the fitted pairs
  std::vector<ChannelFit> excluded;  ///< coherent pairs dropped for a cost above max_channel_cost (cost: when dropped)
  double cost_start = 0.0, cost = 0.0;  ///< averages over the fitted pairs (Tischler's J_ave)
  int evaluations = 0;
  std::string stop;  ///< why the optimiser stopped
};

/// The model's response T(w_k) at grid point k of fr (states x inputs). Throws std::domain_error when
/// jw I - A is singular.
Eigen::MatrixXcd model_response(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const FrequencyResponse& fr,
                                std::size_t k);

/// Fits the free entries of start's A and B to fr. Throws InputError(files, 0, "coherence", why) when
/// no state-input pair reaches coherence_min at min_points frequencies, or some input has no such
/// pair (`files` names the logs, for the message); std::invalid_argument when fr and start differ in
/// dimensions.
HoverFit fit_hover_model(const HoverModel& start, const FrequencyResponse& fr, const FitOptions& opt,
                         const std::string& files);

}  // namespace amcgen
