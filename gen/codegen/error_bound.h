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
// as the step's derivatives say, and only the end is bounded in magnitude), along the reference's own
// trajectory: the package re-synchronises its state to the reference's every few steps (test_vectors.h),
// so the error at step j after a re-synchronisation at step s is bounded by
//   tolerance_o(j) = sum_{i = s..j} sum_k |d y_o(j) / d y_k(i)| rho_k(i) + sum_m |d y_o(j) / d x_m(s)| e0_m,
// the derivatives by reverse sweeps through the steps j, j-1, ..., s at the reference's values (the
// adjoint of a step's starting state seeds the previous step's next state), e0 the re-synchronised
// state's own rounding; the tolerance of output o is the largest over every step of the vectors. The
// sensitivities are those where the controller is: the arm law, the projection's band and the clip act
// as they do on the trajectory. (This is the error system of Volkova, Hilaire & Lauter 2019, linearised
// along the trajectory instead of at one point; the window keeps it finite although the controller alone,
// without the plant, is not a stable system.) The selects of this controller are continuous where their
// conditions switch (the damped inverse at w = w0, the projection at f = 0, the clip at |mu| = M, the
// saturations), so a condition decided differently adds nothing at first order; a wrap at +-pi is the
// exception.
#include <string>
#include <vector>

#include "codegen/program.h"
#include "codegen/render.h"
#include "codegen/vectors.h"

namespace amcgen::codegen {

struct ErrorBound {
  std::vector<double> tolerance;  ///< per output (program.outputs order)
  std::vector<double> one_step;   ///< E_o: within one step, from the exact state
  int window = 0;                 ///< the longest run of steps between re-synchronisations in the vectors
};

/// `vectors`: the package's test vectors (the reference's trajectory gives the magnitudes and the
/// sensitivities). Needs the ranges and, for fixed32, the formats of the program.
ErrorBound derive_error_bound(const Program& p, Numeric n, const std::vector<VectorSet>& vectors);

}  // namespace amcgen::codegen
