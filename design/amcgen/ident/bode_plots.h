#pragma once
// Bode plots of an identification for identify.md: per input, one figure with a row per fitted state
// and three panels, magnitude (dB) and phase (deg) of the data H (points) and the fitted model T
// (line, hover_fit.h), and the partial coherence gamma^2 of the data with the fit's threshold.
// The phase of T is unwrapped along w; the data's is drawn on T's branch, arg T + arg(H / T).
// Files: DIR/plots/bode_<input>.dat and .gp, DIR/bode_<input>.png (gnuplot; pngcairo when present).
#include <string>
#include <vector>

#include "amcgen/ident/hover_fit.h"
#include "amcgen/ident/spectra.h"

namespace amcgen {

/// Writes the files above and returns identify.md's "## Bode plots" section: one image line per input
/// with fitted pairs, or why it is missing (gnuplot absent or failing: also added to *warnings).
/// Throws std::runtime_error (naming the path) when a file cannot be written.
std::string write_bode_plots(const HoverModel& model, const HoverFit& fit, const FrequencyResponse& fr,
                             double coherence_min, const std::string& dir, std::vector<std::string>* warnings,
                             const std::string& gnuplot_exe = "gnuplot");

}  // namespace amcgen
