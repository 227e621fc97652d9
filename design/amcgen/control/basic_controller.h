#pragma once
// The basic two-layer platform controller of Section 3.2 (Fig. 4 without the adaptive loop):
//   outer loop: PD on position (and yaw) producing zeta_{b,d};
//   inner loop: u_b = -K eta_b + u_ad with u_ad = K_des zeta_{b,d} (eq. (22) with mu_hat = 0, C(s) = I).
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "amcgen/control/controllers.h"

namespace amcgen {

/// Outer-loop gains. For a velocity output (u, v, w) the command is the body-frame image of
/// K_p (p_d - p) + K_d (v_d - p_dot) + v_d; for psi it is psi_d; for r it is K_psi wrap(psi_d - psi).
struct OuterLoopGains {
  Eigen::Vector3d K_p = Eigen::Vector3d(0.8, 0.8, 1.2);  ///< 1/s
  Eigen::Vector3d K_d = Eigen::Vector3d(0.2, 0.2, 0.2);  ///< dimensionless
  double K_psi = 1.5;                                    ///< 1/s
};

/// The outputs zeta_b that the outer loop can command (the hover model's output names u, v, w, psi, r).
enum class OuterOutput : std::uint8_t { u, v, w, psi, r };
/// Most outputs a design may have (each of the five at most once).
constexpr int kMaxOutputs = 5;
/// The outputs in the design's order, resolved once from their names.
struct OutputList {
  std::array<OuterOutput, kMaxOutputs> index{};
  int size = 0;
};
/// Resolves names (each one of u, v, w, psi, r, at most kMaxOutputs of them). Throws std::invalid_argument
/// naming the first unknown one, or when there are too many.
OutputList output_list(const std::vector<std::string>& names);

/// zeta_d and the other per-output vectors: run-time size (the design's outputs), fixed capacity.
using ZetaVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxOutputs, 1>;

/// eta_b = [v_b; omega_b; phi; theta; psi] with psi unwrapped to within pi of psi_d, so that the
/// linear inner loop sees the short way round.
Eigen::Matrix<double, 9, 1> measured_eta(const Sensors& s, double psi_d);

/// zeta_{b,d} for the outputs listed (see OuterLoopGains).
ZetaVector outer_loop(const OutputList& outputs, const OuterLoopGains& gains, const Sensors& s,
                      const VehicleReference& r);

/// Stateless: revert() does nothing.
class BasicVehicleController : public VehicleController {
 public:
  /// K: 4 x 9, K_des: 4 x outputs. Throws std::invalid_argument for other sizes, a non-finite gain or
  /// an unknown output name.
  BasicVehicleController(const Eigen::MatrixXd& K, const Eigen::MatrixXd& K_des, const std::vector<std::string>& outputs,
                         OuterLoopGains gains = {});
  Eigen::Vector4d update(const Sensors& s, const VehicleReference& r) override;
  void revert() override {}

 private:
  Eigen::Matrix<double, 4, 9> K_;
  Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kMaxOutputs> K_des_;
  OutputList outputs_;
  OuterLoopGains gains_;
};

double wrap_angle(double a);  ///< to (-pi, pi]

}  // namespace amcgen
