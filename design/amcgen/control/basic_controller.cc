#include "amcgen/control/basic_controller.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "amcgen/model/arm_kinematics.h"

namespace amcgen {

double wrap_angle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

Eigen::Matrix<double, 9, 1> measured_eta(const Sensors& s, double psi_d) {
  Eigen::Matrix<double, 9, 1> eta;
  eta << s.v_b, s.w_b, s.Phi(0), s.Phi(1), psi_d + wrap_angle(s.Phi(2) - psi_d);
  return eta;
}

Eigen::VectorXd outer_loop(const std::vector<std::string>& outputs, const OuterLoopGains& g, const Sensors& s,
                           const VehicleReference& r) {
  const Eigen::Matrix3d R = R_nb(s.Phi);
  const Eigen::Vector3d p_dot = R * s.v_b;
  const Eigen::Vector3d v_cmd_n =
      r.v_d + g.K_p.cwiseProduct(r.p_d - s.p_n) + g.K_d.cwiseProduct(r.v_d - p_dot);
  const Eigen::Vector3d v_cmd_b = R.transpose() * v_cmd_n;
  Eigen::VectorXd zeta_d(static_cast<Eigen::Index>(outputs.size()));
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const std::string& o = outputs[i];
    const auto k = static_cast<Eigen::Index>(i);
    if (o == "u") zeta_d(k) = v_cmd_b(0);
    else if (o == "v") zeta_d(k) = v_cmd_b(1);
    else if (o == "w") zeta_d(k) = v_cmd_b(2);
    else if (o == "psi") zeta_d(k) = r.psi_d;
    else if (o == "r") zeta_d(k) = g.K_psi * wrap_angle(r.psi_d - s.Phi(2));
    else
      throw std::invalid_argument(fmt::format(
          "outer_loop: output '{}' has no outer-loop command (supported: u, v, w, psi, r)", o));
  }
  return zeta_d;
}

BasicVehicleController::BasicVehicleController(Eigen::MatrixXd K, Eigen::MatrixXd K_des,
                                               std::vector<std::string> outputs, OuterLoopGains gains)
    : K_(std::move(K)), K_des_(std::move(K_des)), outputs_(std::move(outputs)), gains_(gains) {
  if (K_.rows() != 4 || K_.cols() != 9 || K_des_.rows() != 4 ||
      K_des_.cols() != static_cast<Eigen::Index>(outputs_.size()))
    throw std::invalid_argument(fmt::format("BasicVehicleController: K is {}x{}, K_des {}x{}, {} outputs", K_.rows(),
                                            K_.cols(), K_des_.rows(), K_des_.cols(), outputs_.size()));
}

Eigen::Vector4d BasicVehicleController::update(const Sensors& s, const VehicleReference& r) {
  const Eigen::VectorXd zeta_d = outer_loop(outputs_, gains_, s, r);
  return -K_ * measured_eta(s, r.psi_d) + K_des_ * zeta_d;
}

}  // namespace amcgen
