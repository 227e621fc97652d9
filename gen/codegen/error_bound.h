#pragma once
// The tolerance of a generated package against the double-precision reference, derived at generation
// from the numeric type, the design and the reference's own run on the package's test vectors, before
// any generated code runs (and never changed after).
//
// Rounding. Each operation k rounds its result by at most rho_k:
//   double, float32: a running error bound (Wilkinson; Higham, Accuracy and Stability, Sec. 3.3) at the
//     operands' actual magnitudes, the largest over every step of the vectors as the reference computes
//     them: gamma_{n+1} sum |terms| for a sum of n terms, u |y| for a division or a square root, a stated
//     few u for sin, cos and wrap (templates/partials/primitives.hpp, checked in the tests);
//   fixed32: from the Q formats alone (formats.h): half an LSB of the result, the floor of each shifted
//     term and each coefficient's quantisation times its operand's range, an LSB for div and sqrt.
// Propagation, first order, with the signs kept (a rounding is one source; its effects cancel or add
// as the step's derivatives say, and only the end is bounded in magnitude):
//   within a step, to an output: the step's adjoint at that step of the vectors (the arm law is
//     nonlinear: its sensitivities are taken where the arm is), E_o = max over steps of sum_k |dy_o/dy_k| rho_k;
//   across steps, through the states: the step's linearisation (linearise.h; exact for the predictor, the
//     filters and the PID, the projection taken inactive): a rounding k at lag m reaches output o through
//     C_o J^m G_k (G = d next / d y_k, C = d output / d state), so over a window of W steps after a
//     re-synchronisation (test_vectors.h) from the re-synchronised state's own rounding e_0,
//       tolerance_o = E_o + sum_{m < W} sum_k |C_o J^m G_k| rho_k + sum_j |C_o J^W|_j e_0j.
// (This is the error system of Volkova, Hilaire & Lauter 2019 with its worst-case peak gain summed
// over the window; the window keeps it finite although the controller alone, without the plant, is not
// a stable system.) The selects of this controller are continuous where their conditions switch (the
// damped inverse at w = w0, the projection at f = 0, the clip at |mu| = M, the saturations), so a
// condition decided differently adds nothing at first order; a wrap at +-pi is the exception.
#include <string>
#include <vector>

#include "codegen/program.h"
#include "codegen/render.h"
#include "codegen/vectors.h"

namespace amcgen::codegen {

struct ErrorBound {
  std::vector<double> tolerance;  ///< per output (program.outputs order)
  std::vector<double> one_step;   ///< E_o: within one step, from the exact state
  int window = 0;
  double state_growth = 0.0;      ///< max_{m <= W} ||J^m||_inf: how much the controller alone amplifies
};

/// `vectors`: the package's test vectors (the reference's trajectory gives the magnitudes). Needs the
/// ranges and, for fixed32, the formats of the program.
ErrorBound derive_error_bound(const Program& p, Numeric n, int window, const std::vector<VectorSet>& vectors);

}  // namespace amcgen::codegen
