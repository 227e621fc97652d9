#pragma once
// Frequency-domain plots of an adaptive design for design.md (Sec. 3.2, Fig. 5 of the paper):
//
//   loop_singular_values:        sigma(L_i(jw)), L_i = K (jw I - A_b)^-1 B_b at the plant input,
//                                with sigma_max of S_i = (I + L_i)^-1 and T_i = I - S_i
//   closed_loop_singular_values: sigma(H_b(jw)), H_b = C_b (jw I - A_bc)^-1 B_bc (eq. (15))
//   filter_bode:                 |c_i(jw)| (dB) and arg c_i(jw) (deg) of each channel of C(s)
//   filter_hb_inverse_singular_values: sigma(C(jw) H_b(jw)^-1), evaluated pointwise (the product
//                                need not be proper for this; (23b) asks it to be)
//   disk_margin_vs_frequency:    balanced (sigma = 0) disk margins at each w, multiloop and
//                                loop-at-a-time, as gain (dB) and phase (deg), as in Fig. 5
//
// Everything is evaluated from the design (no new optimisation). The plant is recovered as
// A_b = A_bc + B_bc K, B_b = B_bc (eq. (15)): B_bc K is formed exactly as in A_bc = A_b - B_b K, so
// A_b is reproduced to within eps |B_b| |K| per entry.
// write_design_plots writes the data as text (DIR/plots/<name>.dat), draws DIR/<name>.png with
// gnuplot, and returns the "## Plots" section of design.md.
#include <string>
#include <vector>

#include "amcgen/synthesis/adaptive_design.h"

namespace amcgen {

/// Curves sampled at frequencies w (rad/s): columns[j][k] is curve names[j] at w[k].
struct FrequencyData {
  std::vector<double> w;
  std::vector<std::vector<double>> columns;
  std::vector<std::string> names;
};

/// Frequencies where sigma_max(L_i(jw)) = 1 and where sigma_min(L_i(jw)) = 1 (0 dB crossings),
/// each in increasing order. A crossing is found as a sign change of log sigma between adjacent
/// points of w (sorted, positive) and refined by bisection in log w to a relative width of 4 eps,
/// so crossings closer together than the grid spacing can be missed.
/// Throws std::invalid_argument if the design has no K or w is not sorted and positive;
/// std::domain_error if some w is a pole of L_i.
struct LoopCrossovers {
  std::vector<double> sigma_max, sigma_min;
};
LoopCrossovers loop_crossovers(const AdaptiveDesign& d, const std::vector<double>& w);

/// The plots' grid: `points` frequencies equally spaced in log w over [w_min, w_max], plus the
/// 0 dB crossovers of loop_crossovers() and the multiloop disk margin's critical frequency
/// d.margins["multiloop"]["omega"] when it lies inside (w_min, w_max), sorted.
/// Throws std::invalid_argument unless 0 < w_min < w_max (finite) and points >= 2.
std::vector<double> design_frequency_grid(const AdaptiveDesign& d, double w_min = 1e-2, double w_max = 1e3,
                                          int points = 400);

/// sigma_max(L_i), sigma_min(L_i), sigma_max(S_i), sigma_max(T_i) at each w (linear, not dB), with
/// L_i(jw) = K (jw I - A_b)^-1 B_b (m x m), S_i = (I + L_i)^-1, T_i = L_i S_i = I - S_i.
/// sigma_max(S_i) = 1 / sigma_min(I + L_i), +inf (and T_i too) where I + L_i is singular.
/// Singular values by a one-sided Jacobi SVD (relative accuracy of the small ones).
/// Cost per frequency O(n^2 m) (Hessenberg frequency evaluation, hinf_norm.h) + O(m^3).
/// Throws std::invalid_argument for an empty K or A_bc, B_bc, K of inconsistent sizes, or
/// a negative or non-finite w; std::domain_error if some w is a pole of L_i.
FrequencyData loop_singular_values(const AdaptiveDesign& d, const std::vector<double>& w);

/// All min(p, m) singular values sigma_1 >= ... of H_b(jw) = C_b (jw I - A_bc)^-1 B_bc at each w.
/// At w = 0 this is H_b(0) = -C_b A_bc^-1 B_bc of eq. (22). Throws as loop_singular_values.
FrequencyData closed_loop_singular_values(const AdaptiveDesign& d, const std::vector<double>& w);

/// For each channel i (names mag_db_<i>, phase_deg_<i>, 1-based):
///   mag_db = 20 log10 |num_i(jw) / den_i(jw)|, phase_deg = sum arg(jw - z) - sum arg(jw - p)
///   (+180 for a negative leading coefficient ratio), the arguments taken continuous in w
///   (arg(jw - r) in (-90, 90) deg for Re r < 0, in (90, 270) for Re r > 0), then shifted by a
///   multiple of 360 so that the phase at the smallest w lies in (-180, 180]. The phase is thus
///   unwrapped exactly, whatever the grid spacing (zeros and poles from the companion matrix's
///   eigenvalues). Throws std::invalid_argument for a channel with an empty or zero num/den, or
///   num and den counts that differ; negative or non-finite w.
FrequencyData filter_bode(const FilterChannels& filter, const std::vector<double>& w);

/// sigma_max and sigma_min of C(jw) H_b(jw)^-1 (H_b square, m = p = channels of C), computed as
/// 1 / sigma_min and 1 / sigma_max of H_b(jw) C(jw)^-1 so that a singular H_b(jw) gives +inf
/// rather than a failed inversion. Throws std::invalid_argument if H_b is not square or the
/// filter has a different number of channels; as loop_singular_values otherwise.
FrequencyData filter_hb_inverse_singular_values(const AdaptiveDesign& d, const std::vector<double>& w);

/// Balanced (sigma = 0) disk margins of the inner loop at the plant input at each w (disk_margin.h:
/// disk_margin_curve on (A_b, B_b, I, 0) with K): columns alpha_multiloop, gain_db_multiloop,
/// phase_deg_multiloop, then gain_db_<input> and phase_deg_<input> per plant input (from
/// disk_from_alpha; gain +inf where alpha >= 2). The margin of the loop is the minimum over w.
/// Throws as loop_singular_values and disk_margin_curve.
FrequencyData disk_margin_vs_frequency(const AdaptiveDesign& d, const std::vector<double>& w);

/// The text of a .dat file: a comment line "# <title>", a comment line "# w <names...>", then one
/// line per frequency, numbers in {:.9g} separated by single spaces (inf and nan spelled so; gnuplot
/// skips them as undefined points). Equal data give byte-identical text.
/// Throws std::invalid_argument if a column's length differs from w's or names and columns differ
/// in count.
std::string dat_text(const FrequencyData& data, const std::string& title);

/// Writes DIR/plots/<name>.dat and DIR/plots/<name>.gp, and draws DIR/<name>.png with
/// `gnuplot_exe` (pngcairo when the terminal exists, else png), for name in
///   loop_singular_values, closed_loop_singular_values, filter_bode (with the C H_b^-1 data of
///   filter_hb_inverse_singular_values.dat), disk_margin,
/// on design_frequency_grid(d). Every file is written to PATH.tmp and renamed.
/// Returns the markdown section "## Plots": one ![](<name>.png) line per figure and a sentence on
/// what to read off it (crossover, peak sensitivity, DC gain, filter bandwidths, minimum margin
/// and its frequency against the requirement). Plotting never fails a design: a figure whose data
/// cannot be evaluated, or that gnuplot cannot draw (missing, failing), is described in the
/// section and in *warnings (when given) instead, and leaves no PNG.
/// Throws std::runtime_error (naming the path) when DIR/plots cannot be created or a file cannot
/// be written; std::invalid_argument for an empty K.
std::string write_design_plots(const AdaptiveDesign& d, const std::string& dir,
                               const std::string& gnuplot_exe = "gnuplot",
                               std::vector<std::string>* warnings = nullptr);

}  // namespace amcgen
