#pragma once
// The tolerance of a generated package against the double-precision reference, derived before any
// comparison from the numeric type, the design and the declared input ranges (never from the errors).
//
// One step (first order, sound inside the ranges of ranges.h): each operation k rounds its result by at
// most rho_k (float/double: gamma_{n+1} sum |terms| for a sum of n terms, u |y| for div and sqrt, a
// stated bound for sin/cos/wrap; fixed32: half an LSB of the result, the floor of each shifted term and
// the coefficients' quantisation, an LSB for div and sqrt), and a rounding error in a signal reaches a
// target (an output or a state's next value) through at most the product of the operations'
// derivative bounds over the ranges (a backward pass of magnitudes: |c| for a linear term, |b|max for a
// product's a, 1/|b|min and |a|max/|b|min^2 for a division, 1/(2 sqrt(a_min)) for a square root, 1 for
// sin, cos, wrap, min, max and either side of a select). So
//   |error of target t in one step| <= E_t + sum_j S_tj |error of state j at the start|.
// The selects of this controller are continuous where their conditions switch (the damped inverse at
// w = w0, the projection at f = 0, the clip at |mu| = M, the saturations), so a condition decided
// differently adds nothing at first order; a wrap near +-pi is the one exception (stated).
//
// Over a window of N steps after a re-synchronisation (test_vectors.h), the state errors follow the
// step's linearisation e' = J e + d with |d| <= E_next (linearise.h; exact for the predictor, filters
// and PID, the projection taken inactive), from e_0 = the rounding of the re-synchronised state:
//   |e_k| <= |J^k| e_0 + sum_{i<k} |J^i| E_next,   tolerance_t = E_t + max_{k<=N} sum_j S_tj |e_k|_j.
// (Volkova, Hilaire & Lauter 2019 bound the same error system by its worst-case peak gain; the window
// keeps the sum finite although the controller alone, without the plant, is not stable.)
#include <string>
#include <vector>

#include "codegen/program.h"
#include "codegen/render.h"

namespace amcgen::codegen {

struct ErrorBound {
  std::vector<double> tolerance;  ///< per output (program.outputs order)
  std::vector<double> one_step;   ///< E_t of the outputs: a single step from the exact state
  int window = 0;
  double state_growth = 0.0;      ///< max_k ||J^k||_inf over the window (how much the open loop amplifies)
};

/// Needs the ranges (compute_ranges) and, for fixed32, the formats (assign_formats).
ErrorBound derive_error_bound(const Program& p, Numeric n, int window);

}  // namespace amcgen::codegen
