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

Matrix6d identified_inertia(const Spec& spec, const std::array<double, kMaxArmDof>& q0) {
  if (spec.hover_model.identified_on == HoverReading::platform)
    return spatial_inertia(spec.vehicle.m_b, Eigen::Vector3d::Zero(), spec.vehicle.I_b);
  return composite_inertia(make_multibody(spec.vehicle.m_b, spec.vehicle.I_b, spec.arm, spec.frames.gravity), q0);
}

Matrix6d identified_inertia(const Spec& spec, const Eigen::VectorXd& q0) {
  if (q0.size() != spec.arm.dof() || spec.arm.dof() > kMaxArmDof)
    throw std::invalid_argument(
        fmt::format("identified_inertia: q0 has {} entries, the arm has {} joints", q0.size(), spec.arm.dof()));
  std::array<double, kMaxArmDof> q{};
  for (int i = 0; i < spec.arm.dof(); ++i) q[static_cast<std::size_t>(i)] = q0(i);
  return identified_inertia(spec, q);
}

VehicleModel make_vehicle_model(const Spec& spec, const MultibodyModel& body, const std::array<double, kMaxArmDof>& q0) {
  const HoverModel& h = spec.hover_model;
  if (h.states != kStates || h.B.cols() != 4)
    throw std::invalid_argument(fmt::format(
        "{}: the nonlinear vehicle model needs hover_model.states = [u, v, w, p, q, r, phi, theta, psi] and 4 inputs",
        spec.file));
  VehicleModel m;
  m.reading = h.identified_on;
  m.m_b = spec.vehicle.m_b;
  m.I_b = spec.vehicle.I_b;
  m.g = spec.frames.gravity;
  m.A_b = h.A;
  m.B_b = h.B;
  m.M_id = identified_inertia(spec, q0);
  m.m_id = m.M_id(5, 5);
  // m c x is the top-right block (spatial_inertia): its entries (2,4), (0,5), (1,3) are m c_x, m c_y, m c_z.
  m.c_id = Eigen::Vector3d(m.M_id(2, 4), m.M_id(0, 5), m.M_id(1, 3)) / m.m_id;
  const Eigen::Vector3d weight(0.0, 0.0, body.m_total * m.g);
  Eigen::Matrix<double, 6, 9> PA;
  PA << m.A_b.middleRows<3>(3), m.A_b.topRows<3>();
  Eigen::Matrix<double, 6, 4> PB;
  PB << m.B_b.middleRows<3>(3), m.B_b.topRows<3>();
  m.K_eta = m.M_id * PA;
  m.K_u = m.M_id * PB;
  m.W_trim << (h.identified_on == HoverReading::vehicle ? m.c_id.cross(weight) : Eigen::Vector3d::Zero()), weight;
  return m;
}

Wrench vehicle_wrench(const VehicleModel& m, const Eigen::Vector3d& v_b, const Eigen::Vector3d& w_b,
                      const Eigen::Vector3d& Phi_b, const Eigen::Vector4d& u_b) {
  Eigen::Matrix<double, 9, 1> eta;
  eta << v_b, w_b, Phi_b;
  // d(R^T g e_z)/dPhi at Phi = 0: u' gets -g theta, v' gets +g phi (the rigid-body part of A_b's Phi columns).
  const Eigen::Vector3d f_tilt = m.m_id * m.g * Eigen::Vector3d(-Phi_b(1), Phi_b(0), 0.0);
  Vector6d W = m.K_eta.lazyProduct(eta) + m.K_u.lazyProduct(u_b) - m.W_trim;  // M_id [a_omega; a_v] - W_trim
  W.head<3>() -= m.c_id.cross(f_tilt);
  W.tail<3>() -= f_tilt;
  return Wrench{W.tail<3>(), W.head<3>()};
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
