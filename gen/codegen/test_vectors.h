#pragma once
// The input sequences a generated package is checked on (issue 10, item 7), written into the package
// as test/vectors/<name>.bin (vectors.h) by `amcgen generate`:
//   recorded from the closed-loop scenarios flown with the reference controller (flight and contact
//   with the adaptive loop and the impedance arm; hover-swing with the basic loop and the joint PID),
//   seeded random excitation, and edge cases (actuator saturation, mu_hat driven onto the projection
//   boundary, the arm at and near the straight-elbow singularity, NaN and +-Inf in a measurement).
// Every sequence starts with amc_init ('R') and re-synchronises the state to the reference's every
// `window` steps ('S'): the controller alone, fed recorded measurements, is not a stable system (its
// adaptive loop is closed through the plant), so rounding differences would grow without bound over a
// long open-loop sequence; within a window they are bounded by error_bound.h.
#include <string>
#include <vector>

#include "amcgen/model/spec.h"
#include "codegen/design_data.h"
#include "codegen/program.h"
#include "codegen/vectors.h"

namespace amcgen::codegen {

struct VectorOptions {
  /// Steps between re-synchronisations: 20 (50 ms at 400 Hz). The controller alone amplifies a state
  /// error by up to ||J^m|| ~ 2.7e3 within 20 steps and 2.9e4 within 200 (error_bound.h), so a float32
  /// bound over 200 steps would exceed the actuators' resolution.
  int window = 20;
  double record_s = 12.0;    ///< seconds of each recorded scenario kept
  long random_steps = 2000;
  unsigned seed = 1;
};

/// The sets, each with its name. `spec` is the design's spec (for the plant of the recordings).
std::vector<VectorSet> make_test_vectors(const Spec& spec, const DesignData& d, const Program& p,
                                         const VectorOptions& o = {});

}  // namespace amcgen::codegen
