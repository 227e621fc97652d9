#pragma once
// The step's first-order behaviour in its states: at a point (inputs, states), the Jacobians of the
// next states and of the outputs with respect to the states, by forward-mode differentiation through
// the Program (one tangent per state). For the linear parts of the controller (predictor, filters, PID)
// these are exact and constant; the projection and the clip are linearised where they are inactive.
#include <Eigen/Dense>
#include <vector>

#include "codegen/program.h"

namespace amcgen::codegen {

struct StateJacobians {
  Eigen::MatrixXd next;     ///< states x states: d next / d state
  Eigen::MatrixXd outputs;  ///< outputs x states: d output / d state
};

StateJacobians linearise_states(const Program& p, const std::vector<double>& inputs, const std::vector<double>& states);

}  // namespace amcgen::codegen
