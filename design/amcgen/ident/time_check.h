#pragma once
// The time-domain check of an identified hover model against a log it was not fitted on (Tischler &
// Remple Ch. 12, "verification"): the model x' = A x + B u (+ mu_m, when the log has it) is driven by
// the log's commands, each held over its sampling interval (exact zero-order-hold discretisation,
// numerics/discretise.h), and compared with the logged states.
//
// The hover model is open-loop unstable (its real parts up to ~1/s for the paper's eq. (5)), so the
// prediction restarts from the logged state every segment_s seconds: segment_s = 1 / max Re(lambda(A))
// clamped to [1, 5] s, the time in which an initial error grows by e. Per state, over all samples,
// Theil's inequality coefficient (Tischler eq. (12.2); Theil 1961)
//   TIC = sqrt(sum (y - y^)^2) / (sqrt(sum y^2) + sqrt(sum y^^2))   in [0, 1],
// 0 a perfect prediction; Tischler takes TIC <= 0.25-0.3 as a model good for flight-dynamics work.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "amcgen/ident/ident_log.h"

namespace amcgen {

struct TimeCheck {
  std::string file;
  double segment_s = 0.0;
  std::vector<double> theil;  ///< per state
  double theil_mean = 0.0;    ///< over the states
  long samples = 0;
};

/// The check above. Throws std::invalid_argument when the log's dimensions differ from A, B's.
TimeCheck time_domain_check(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const IdentLog& log);

}  // namespace amcgen
