#include "amcgen/model/vehicle_model.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace amcgen {
namespace {

const std::vector<std::string> kStates = {"u", "v", "w", "p", "q", "r", "phi", "theta", "psi"};

Eigen::Matrix3d rotation_zyx(const Eigen::Vector3d& Phi) {
  return (Eigen::AngleAxisd(Phi(2), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(Phi(1), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(Phi(0), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

VehicleModel make_vehicle_model(const Spec& spec, double trim_mass) {
  const HoverModel& h = spec.hover_model;
  if (h.states != kStates || h.B.cols() != 4)
    throw std::invalid_argument(fmt::format(
        "{}: the nonlinear vehicle model needs hover_model.states = [u, v, w, p, q, r, phi, theta, psi] and 4 inputs",
        spec.file));
  VehicleModel m;
  m.m_b = spec.vehicle.m_b;
  m.I_b = spec.vehicle.I_b;
  m.g = spec.frames.gravity;
  m.A_vx = h.A.block<3, 6>(0, 0);
  m.A_wx = h.A.block<3, 6>(3, 0);
  m.B_v = h.B.block<3, 4>(0, 0);
  m.B_w = h.B.block<3, 4>(3, 0);
  // d(R^T g e_z)/dPhi at Phi = 0: u' gets -g theta, v' gets +g phi.
  Eigen::Matrix3d gravity_coupling = Eigen::Matrix3d::Zero();
  gravity_coupling(0, 1) = -m.g;
  gravity_coupling(1, 0) = m.g;
  m.A_vPhi_aero = h.A.block<3, 3>(0, 6) - gravity_coupling;
  m.T_trim = trim_mass * m.g;
  return m;
}

Wrench vehicle_wrench(const VehicleModel& m, const Eigen::Vector3d& v_b, const Eigen::Vector3d& w_b,
                      const Eigen::Vector3d& Phi_b, const Eigen::Vector4d& u_b) {
  Eigen::Matrix<double, 6, 1> x;
  x << v_b, w_b;
  Wrench out;
  out.F = m.m_b * (m.A_vx * x + m.A_vPhi_aero * Phi_b + m.B_v * u_b);
  out.F.z() -= m.T_trim;
  out.M = m.I_b * (m.A_wx * x + m.B_w * u_b);
  return out;
}

Eigen::Matrix<double, 9, 1> platform_derivative(const VehicleModel& m, const Eigen::Matrix<double, 9, 1>& eta,
                                                const Eigen::Vector4d& u_b, const Eigen::Vector3d& f_arm,
                                                const Eigen::Vector3d& n_arm) {
  const Eigen::Vector3d v = eta.segment<3>(0), w = eta.segment<3>(3), Phi = eta.segment<3>(6);
  const Wrench W = vehicle_wrench(m, v, w, Phi, u_b);
  const Eigen::Matrix3d R = rotation_zyx(Phi);
  Eigen::Matrix<double, 9, 1> d;
  d.segment<3>(0) = (W.F + f_arm) / m.m_b + R.transpose() * Eigen::Vector3d(0, 0, m.g) - w.cross(v);
  d.segment<3>(3) = m.I_b.inverse() * (W.M + n_arm - w.cross(m.I_b * w));
  // Eq. (1)-(2): omega_b = Q_b Phi', so Phi' = Q_b^-1 omega_b.
  const double sp = std::sin(Phi(0)), cp = std::cos(Phi(0)), tt = std::tan(Phi(1)), ct = std::cos(Phi(1));
  d(6) = w(0) + sp * tt * w(1) + cp * tt * w(2);
  d(7) = cp * w(1) - sp * w(2);
  d(8) = (sp * w(1) + cp * w(2)) / ct;
  return d;
}

Eigen::Vector3d euler_from_rotation(const Eigen::Matrix3d& R) {
  // R = Rz(psi) Ry(theta) Rx(phi): R(2,0) = -sin(theta), R(2,1) = cos(theta) sin(phi), R(1,0) = sin(psi) cos(theta).
  const double theta = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), theta, std::atan2(R(1, 0), R(0, 0)));
}

}  // namespace amcgen
