#pragma once
// Sound bounds on the states of a stable discrete system x' = A x + B u driven by a bounded input:
// the worst-case peak gain (WCPG, Volkova, Hilaire & Lauter, "Arithmetic approaches for rigorous design
// of reliable fixed-point LTI filters", IEEE Trans. Computers 2019),
//   sup_n |x_n,i| <= sum_j W_ij u_max,j + sup_n sum_j |(A^n)_ij| x0_max,j,   W = sum_{k>=0} |A^k B|,
// for every input sequence with |u_j| <= u_max,j and every initial state with |x_0,j| <= x0_max,j. The
// bound holds as well when the trajectory pauses (a step that keeps x) or restarts from such an x_0.
//
// The series is summed term by term for k < N0 = 16384 (S = sum_{k<N0} |A^k B| u_max); the rest, where
// the controller's filters still have modes as slow as 1 - 2.6e-6 per step, in blocks of N0:
// |A^(q N0 + r) B| <= |P^q| |A^r B| with P = A^N0, so it is at most sum_{q>=1} |P^q| S, summed until
// eps = ||P^Q||_inf <= 1e-6, and the remainder bounded rigorously by |P^(Q+j)| <= |P^Q| |P^j|
// (likewise for the initial-state term with a max in place of the sum). The blocks lose the
// cancellations inside A^(q N0) A^r B, so the bound is looser than the WCPG by what the slowest modes
// carry beyond N0 steps; it is sound. The sums are computed in double (relative rounding below 1e-12
// here) and then widened by a relative 1e-9.
#include <vector>

#include "codegen/design_data.h"

namespace amcgen::codegen {

constexpr int kDirectTerms = 16384;   ///< N0
constexpr double kTail = 1e-6;        ///< ||P^Q||_inf at which the blocks stop
constexpr int kMaxBlocks = 100000;    ///< Q at most (N0 Q = 1.6e9 steps)

struct PeakBound {
  std::vector<double> state;  ///< sup_n |x_n,i|
  long terms = 0;             ///< N0 Q: the steps summed before the remainder bound
  double tail = 0.0;          ///< eps = ||A^(N0 Q)||_inf
};

/// The bound above. A is n x n, B n x m, u_max m entries, x0_max n entries (all >= 0). Throws
/// std::invalid_argument when the dimensions disagree or ||A^(N0 Q)||_inf does not fall to 1e-6 within
/// kMaxBlocks blocks (A not stable, or too slow to bound this way).
PeakBound peak_bound(const Mat& A, const Mat& B, const std::vector<double>& u_max, const std::vector<double>& x0_max);

}  // namespace amcgen::codegen
