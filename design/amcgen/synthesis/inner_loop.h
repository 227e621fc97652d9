#pragma once
// The inner loop of Section 3.2: static state feedback u_b = -K eta_b + u_ad on the identified
// hover model (eq. (4)), and the closed loop of eq. (15):
//   eta_b' = A_bc eta_b + B_bc u_ad + mu_m,  zeta_b = C_b eta_b,  A_bc = A_b - B_b K,  B_bc = B_b.
#include <optional>
#include <string>
#include <vector>

#include "amcgen/model/spec.h"
#include "amcgen/numerics/state_space.h"

namespace amcgen {

std::string to_string(InnerLoopMethod method);

struct InnerClosedLoop {
  StateSpace plant;   ///< (A_b, B_b, I, 0): the loop is broken at the plant input for margins
  Eigen::MatrixXd K;  ///< m x n
  StateSpace closed;  ///< (A_bc, B_bc, C_b, 0), eq. (15)
};

/// K from the spec: `import` takes it as given; `lqr` solves the CARE with the spec's Q, R;
/// `hinf` is hinf_synthesis(spec) (amcgen/hinf_synthesis.h: the weighted mixed-sensitivity norm
/// minimised subject to the disk-margin and spectral-abscissa requirements; memoised per spec
/// contents, so repeated calls cost a map look-up). Throws std::domain_error naming the unmet
/// constraint and the best values reached when no start of the synthesis meets the constraints.
Eigen::MatrixXd inner_loop_gain(const Spec& spec);

/// The plant, K and the closed loop of eq. (15) for the spec's inner loop.
InnerClosedLoop inner_closed_loop(const Spec& spec, const Eigen::MatrixXd& K);
InnerClosedLoop inner_closed_loop(const Spec& spec);

/// K_des = -(C_b A_bc^-1 B_bc)^-1 of eq. (22): the DC gain that makes zeta_b track zeta_{b,d}.
/// It exists iff A_bc is invertible and H_b(0) = -C_b A_bc^-1 B_bc is; H_b(0) counts as singular
/// when sigma_min <= 100 p eps sigma_max (p outputs). Then K_des is empty and why names the
/// outputs in the left null space of H_b(0) (for example a rate whose integral the inner loop
/// holds constant has zero DC gain).
struct DesiredGain {
  std::optional<Eigen::MatrixXd> K_des;
  std::string why;
  double rcond = 0.0;  ///< sigma_min / sigma_max of H_b(0)
};
DesiredGain desired_gain(const StateSpace& closed, const std::vector<std::string>& output_names = {});

}  // namespace amcgen
