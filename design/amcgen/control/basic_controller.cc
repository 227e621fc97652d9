#include "amcgen/control/basic_controller.h"

#include <cmath>
#include <stdexcept>

#include "amcgen/control/kinematics.h"
#include "amcgen/control/mat_vec.h"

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

OutputList output_list(const std::vector<std::string>& names) {
  if (names.size() > static_cast<std::size_t>(kMaxOutputs))
    throw std::invalid_argument("outer loop: " + std::to_string(names.size()) + " outputs, at most " +
                                std::to_string(kMaxOutputs));
  OutputList out;
  for (const std::string& o : names) {
    OuterOutput k;
    if (o == "u") k = OuterOutput::u;
    else if (o == "v") k = OuterOutput::v;
    else if (o == "w") k = OuterOutput::w;
    else if (o == "psi") k = OuterOutput::psi;
    else if (o == "r") k = OuterOutput::r;
    else
      throw std::invalid_argument("outer_loop: output '" + o + "' has no outer-loop command (supported: u, v, w, psi, r)");
    out.index[static_cast<std::size_t>(out.size++)] = k;
  }
  return out;
}

ZetaVector outer_loop(const OutputList& outputs, const OuterLoopGains& g, const Sensors& s, const VehicleReference& r) {
  const Eigen::Matrix3d R = rotation_nb(s.Phi);
  const Eigen::Vector3d p_dot = R * s.v_b;
  const Eigen::Vector3d v_cmd_n =
      r.v_d + g.K_p.cwiseProduct(r.p_d - s.p_n) + g.K_d.cwiseProduct(r.v_d - p_dot);
  const Eigen::Vector3d v_cmd_b = R.transpose() * v_cmd_n;
  ZetaVector zeta_d(outputs.size);
  for (int i = 0; i < outputs.size; ++i) {
    double& z = zeta_d(i);
    switch (outputs.index[static_cast<std::size_t>(i)]) {
      case OuterOutput::u: z = v_cmd_b(0); break;
      case OuterOutput::v: z = v_cmd_b(1); break;
      case OuterOutput::w: z = v_cmd_b(2); break;
      case OuterOutput::psi: z = r.psi_d; break;
      case OuterOutput::r: z = g.K_psi * wrap_angle(r.psi_d - s.Phi(2)); break;
    }
  }
  return zeta_d;
}

BasicVehicleController::BasicVehicleController(const Eigen::MatrixXd& K, const Eigen::MatrixXd& K_des,
                                               const std::vector<std::string>& outputs, OuterLoopGains gains)
    : outputs_(output_list(outputs)), gains_(gains) {
  if (K.rows() != 4 || K.cols() != 9 || K_des.rows() != 4 || K_des.cols() != outputs_.size)
    throw std::invalid_argument("BasicVehicleController: K is " + std::to_string(K.rows()) + "x" +
                                std::to_string(K.cols()) + ", K_des " + std::to_string(K_des.rows()) + "x" +
                                std::to_string(K_des.cols()) + ", " + std::to_string(outputs.size()) +
                                " outputs (need 4x9, 4x outputs)");
  if (!K.allFinite() || !K_des.allFinite()) throw std::invalid_argument("BasicVehicleController: K or K_des is not finite");
  K_ = K;
  K_des_ = K_des;
}

Eigen::Vector4d BasicVehicleController::update(const Sensors& s, const VehicleReference& r) {
  const ZetaVector zeta_d = outer_loop(outputs_, gains_, s, r);
  // -K eta + K_des zeta_d in the design library's summation order (mat_vec.h).
  Eigen::Vector4d u = mat_vec<4>(K_, measured_eta(s, r.psi_d), -1.0);
  mat_vec_add(K_des_, zeta_d, 1.0, u);
  return u;
}

}  // namespace amcgen
