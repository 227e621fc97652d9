#pragma once
// The basic two-layer platform controller of Section 3.2 (Fig. 4 without the adaptive loop):
//   outer loop: PD on position (and yaw) producing zeta_{b,d};
//   inner loop: u_b = -K eta_b + u_ad with u_ad = K_des zeta_{b,d} (eq. (22) with mu_hat = 0, C(s) = I).
#include <Eigen/Dense>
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

/// eta_b = [v_b; omega_b; phi; theta; psi] with psi unwrapped to within pi of psi_d, so that the
/// linear inner loop sees the short way round.
Eigen::Matrix<double, 9, 1> measured_eta(const Sensors& s, double psi_d);

/// zeta_{b,d} for the outputs named (each one of u, v, w, psi, r). Throws std::invalid_argument for another name.
Eigen::VectorXd outer_loop(const std::vector<std::string>& outputs, const OuterLoopGains& gains, const Sensors& s,
                           const VehicleReference& r);

class BasicVehicleController : public VehicleController {
 public:
  BasicVehicleController(Eigen::MatrixXd K, Eigen::MatrixXd K_des, std::vector<std::string> outputs,
                         OuterLoopGains gains = {});
  Eigen::Vector4d update(const Sensors& s, const VehicleReference& r) override;

 private:
  Eigen::MatrixXd K_, K_des_;
  std::vector<std::string> outputs_;
  OuterLoopGains gains_;
};

double wrap_angle(double a);  ///< to (-pi, pi]

}  // namespace amcgen
