#pragma once
// fixed32 Q formats for what the controller meets in flight. The analytic ranges (ranges.h) are sound
// but ignore the correlations of a deep computation: for the adaptive law and the arm's Newton-Euler
// passes they exceed every simulated value by up to eight orders of magnitude, and a Q format chosen from
// them leaves too few fraction bits (issue 10: formats "from analytic bounds ... and simulated ranges
// with a stated margin"). So a temporary's format comes from the largest magnitude the double model
// computes on the package's test vectors (the reference's own trajectory through the scenarios,
// the random excitation and the edge cases) times kSimulatedMargin, never wider than its analytic range;
// inputs, states and outputs keep their declared or analytic ranges. Beyond it the arithmetic
// saturates (formats.h); the error bound (error_bound.h) holds where nothing saturates, which the
// equivalence checks on the vectors.
#include <vector>

#include "codegen/program.h"
#include "codegen/vectors.h"

namespace amcgen::codegen {

/// 16: four bits above the largest value simulated (a stated margin).
constexpr double kSimulatedMargin = 16.0;

/// The largest |value| of every signal over the vectors (refused steps skipped).
std::vector<double> simulated_magnitudes(const Program& p, const std::vector<VectorSet>& vectors);

/// Narrows each temporary's range to +-margin times its simulated magnitude (within its analytic range;
/// a temporary never seen nonzero keeps its analytic range), then re-assigns the formats.
void narrow_to_simulated(Program& p, const std::vector<VectorSet>& vectors, double margin = kSimulatedMargin);

}  // namespace amcgen::codegen
