#include "amcgen/model/multibody.h"

#include <fmt/format.h>

#include <stdexcept>

namespace amcgen {
namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// Spatial force cross product crf(v) f (Featherstone eq. 2.33).
Vector6d crf(const Vector6d& v, const Vector6d& f) {
  Vector6d out;
  out.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  out.tail<3>() = v.head<3>().cross(f.tail<3>());
  return out;
}

Isometry3d rot_z(double theta) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(theta, Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

// ^{lambda(i)} T_{J_i}: from the parent's body frame to link i's joint frame at angle q_i.
Isometry3d parent_to_joint(const MultibodyModel& m, int i, double q) {
  const Isometry3d& tree = i == 0 ? m.T_b0 : m.T_fix[static_cast<std::size_t>(i - 1)];
  return tree * rot_z(q + m.theta_offset[static_cast<std::size_t>(i)]);
}

// Poses ^bT_{J_i} of every joint frame in the body frame.
std::array<Isometry3d, kMaxArmDof> joint_frames(const MultibodyModel& m, const MultibodyState& s) {
  std::array<Isometry3d, kMaxArmDof> T;
  Isometry3d acc = Isometry3d::Identity();
  for (int i = 0; i < m.dof; ++i) {
    acc = acc * parent_to_joint(m, i, s.q[static_cast<std::size_t>(i)]);
    T[static_cast<std::size_t>(i)] = acc;
  }
  return T;
}

// ^iX_lambda(i) as the pair (E, r): E rotates parent to child coordinates and r is the child's origin
// in the parent, X = [[E, 0], [-E r x, E]] (Featherstone Sec. 2.8). Kept as blocks: applying it, its
// transpose, and X^T I X cost a fraction of the 6x6 products.
struct Xform {
  Matrix3d E;
  Vector3d r;

  Vector6d motion(const Vector6d& v) const {  // X v
    Vector6d o;
    o.head<3>() = E * v.head<3>();
    o.tail<3>() = E * (v.tail<3>() - r.cross(v.head<3>()));
    return o;
  }
  Vector6d force_to_parent(const Vector6d& f) const {  // X^T f
    Vector6d o;
    o.tail<3>() = E.transpose() * f.tail<3>();
    o.head<3>() = E.transpose() * f.head<3>() + r.cross(o.tail<3>());
    return o;
  }
  // X^T I X for a symmetric spatial inertia I = [[A, B], [B^T, C]] given in child coordinates:
  // rotate the blocks to the parent, then shift by r (S = r x):
  //   [[A' + S B'^T - B' S - S C' S, B' + S C'], [B'^T - C' S, C']].
  Matrix6d inertia_to_parent(const Matrix6d& I) const {
    const Matrix3d Et = E.transpose();
    const Matrix3d A = Et * I.topLeftCorner<3, 3>() * E;
    const Matrix3d B = Et * I.topRightCorner<3, 3>() * E;
    const Matrix3d C = Et * I.bottomRightCorner<3, 3>() * E;
    const Matrix3d S = skew(r);
    const Matrix3d SC = S * C;
    Matrix6d o;
    o.topRightCorner<3, 3>() = B + SC;
    o.bottomLeftCorner<3, 3>() = o.topRightCorner<3, 3>().transpose();
    o.topLeftCorner<3, 3>() = A + S * B.transpose() - B * S - SC * S;
    o.bottomRightCorner<3, 3>() = C;
    return o;
  }
};

// Link i's transform from its parent at joint angle q: pose T_tree * Rz(q + offset), so
// E = Rz^T R_tree^T and r = p_tree (constant).
Xform joint_xform(const MultibodyModel& m, int i, double q) {
  const auto k = static_cast<std::size_t>(i);
  const Isometry3d& tree = i == 0 ? m.T_b0 : m.T_fix[k - 1];
  const double th = q + m.theta_offset[k], c = std::cos(th), sn = std::sin(th);
  Matrix3d RzT;
  RzT << c, sn, 0.0, -sn, c, 0.0, 0.0, 0.0, 1.0;
  return Xform{RzT * tree.linear().transpose(), tree.translation()};
}

// Spatial velocities of the base and the links, each in its own frame.
struct Velocities {
  Vector6d v0;
  std::array<Vector6d, kMaxArmDof> v;
  std::array<Xform, kMaxArmDof> X;  // ^iX_{lambda(i)}
};

Velocities velocities(const MultibodyModel& m, const MultibodyState& s) {
  Velocities out;
  out.v0 << s.w_b, s.v_b;
  const Vector6d* parent = &out.v0;
  for (int i = 0; i < m.dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.X[k] = joint_xform(m, i, s.q[k]);
    out.v[k] = out.X[k].motion(*parent);
    out.v[k](2) += s.qd[k];  // S = e_z (rotation about the joint frame's z axis)
    parent = &out.v[k];
  }
  return out;
}

}  // namespace


MultibodyModel make_multibody(double m_b, const Matrix3d& I_b, const ArmModel& arm, double g) {
  if (arm.dof() > kMaxArmDof)
    throw std::invalid_argument(fmt::format("make_multibody: {} joints, at most {}", arm.dof(), kMaxArmDof));
  if (!(m_b > 0.0)) throw std::invalid_argument(fmt::format("make_multibody: platform mass {} <= 0", m_b));
  MultibodyModel m;
  m.dof = arm.dof();
  m.g = g;
  m.I_base = spatial_inertia(m_b, Vector3d::Zero(), I_b);
  m.m_total = m_b;
  m.T_b0 = Isometry3d::Identity();
  m.T_b0.linear() = Eigen::AngleAxisd(arm.base_rotation_z, Vector3d::UnitZ()).toRotationMatrix();
  m.T_b0.translation() = arm.base_offset;
  for (int i = 0; i < m.dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const ArmLink& L = arm.links[k];
    // ^{J_i}T_{Sigma_i} = Tz(d) Tx(a) Rx(alpha)
    Isometry3d T = Isometry3d::Identity();
    T.translation() = Vector3d(L.a, 0.0, L.d);
    T.linear() = Eigen::AngleAxisd(L.alpha, Vector3d::UnitX()).toRotationMatrix();
    m.T_fix[k] = T;
    m.theta_offset[k] = L.theta_offset;
    m.armature[k] = L.armature;
    const Matrix3d R = T.linear();
    m.I_link[k] = spatial_inertia(L.mass, T * L.com, R * L.inertia * R.transpose());
    m.m_total += L.mass;
  }
  return m;
}

Matrix6d composite_inertia(const MultibodyModel& m, const std::array<double, kMaxArmDof>& q) {
  // The composite-rigid-body recursion (Featherstone Sec. 6.2): I^c_i = I_i + X_{i+1}^T I^c_{i+1} X_{i+1}.
  Matrix6d Ic = Matrix6d::Zero();
  for (int i = m.dof; i-- > 0;) {
    const auto k = static_cast<std::size_t>(i);
    Ic = m.I_link[k] + (i + 1 < m.dof ? joint_xform(m, i + 1, q[k + 1]).inertia_to_parent(Ic) : Matrix6d::Zero());
  }
  Ic = m.I_base + (m.dof > 0 ? joint_xform(m, 0, q[0]).inertia_to_parent(Ic) : Matrix6d::Zero());
  return 0.5 * (Ic + Ic.transpose());  // symmetric to the last bit, as a spatial inertia read from a file
}

MultibodyAccel forward_dynamics(const MultibodyModel& m, const MultibodyState& s, const MultibodyInput& u) {
  const int n = m.dof;
  const Velocities vel = velocities(m, s);
  std::array<Matrix6d, kMaxArmDof> IA;
  std::array<Vector6d, kMaxArmDof> pA, c, U;
  std::array<double, kMaxArmDof> D{}, uu{};

  // Pass 1 (outward): velocity-product accelerations and bias forces.
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // c = v x (S qd) with S qd = qd e_z (angular).
    const Vector3d wz(0.0, 0.0, s.qd[k]);
    c[k] << vel.v[k].head<3>().cross(wz), vel.v[k].tail<3>().cross(wz);
    IA[k] = m.I_link[k];
    pA[k] = crf(vel.v[k], m.I_link[k] * vel.v[k]);
  }
  if (n > 0 && u.f_ext_n.squaredNorm() > 0.0) {
    // The contact force acts at the end effector, the origin of Sigma_n, which is T_fix[n-1]'s translation in J_n.
    const auto k = static_cast<std::size_t>(n - 1);
    const auto T = joint_frames(m, s);
    const Matrix3d R_nJ = s.att.toRotationMatrix() * T[k].linear();
    const Vector3d f = R_nJ.transpose() * u.f_ext_n;
    Vector6d fx;
    fx << m.T_fix[k].translation().cross(f), f;
    pA[k] -= fx;
  }
  Matrix6d IA0 = m.I_base;
  Vector6d fx0;
  fx0 << u.M_b, u.F_b;
  Vector6d pA0 = crf(vel.v0, m.I_base * vel.v0) - fx0;

  // Pass 2 (inward): articulated-body inertias.
  for (int i = n - 1; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    U[k] = IA[k].col(2);
    D[k] = U[k](2) + m.armature[k];
    uu[k] = u.tau[k] - pA[k](2);
    const Matrix6d Ia = IA[k] - U[k] * U[k].transpose() / D[k];  // exact with the armature in D (Featherstone eq. 7.38)
    const Vector6d pa = pA[k] + Ia * c[k] + U[k] * (uu[k] / D[k]);
    if (i == 0) {
      IA0 += vel.X[k].inertia_to_parent(Ia);
      pA0 += vel.X[k].force_to_parent(pa);
    } else {
      IA[k - 1] += vel.X[k].inertia_to_parent(Ia);
      pA[k - 1] += vel.X[k].force_to_parent(pa);
    }
  }

  // Pass 3 (outward): accelerations, base first.
  const Vector6d a0 = -IA0.llt().solve(pA0);  // IA0 is symmetric positive definite
  MultibodyAccel out;
  const Vector6d* parent = &a0;
  std::array<Vector6d, kMaxArmDof> a;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    a[k] = vel.X[k].motion(*parent) + c[k];
    out.qdd[k] = (uu[k] - U[k].dot(a[k])) / D[k];
    a[k](2) += out.qdd[k];
    parent = &a[k];
  }
  // Uniform gravity = a fictitious base acceleration; joint accelerations are unchanged by it.
  const Vector3d g_b = s.att.toRotationMatrix().transpose() * Vector3d(0.0, 0.0, m.g);
  out.w_b_dot = a0.head<3>();
  out.v_b_dot = a0.tail<3>() + g_b;
  return out;
}

MultibodyDerivative derivative(const MultibodyModel& m, const MultibodyState& s, const MultibodyInput& u) {
  const MultibodyAccel a = forward_dynamics(m, s, u);
  MultibodyDerivative d;
  d.p_dot = s.att * s.v_b;
  d.v_dot = a.v_b_dot;
  d.w_dot = a.w_b_dot;
  const Eigen::Quaterniond w(0.0, s.w_b.x(), s.w_b.y(), s.w_b.z());
  d.att_dot = 0.5 * (s.att * w).coeffs();
  d.q_dot = s.qd;
  d.qd_dot = a.qdd;
  return d;
}

MultibodyState advance(const MultibodyState& s, const MultibodyDerivative& d, double h, int dof) {
  MultibodyState o = s;
  o.p += h * d.p_dot;
  o.v_b += h * d.v_dot;
  o.w_b += h * d.w_dot;
  o.att.coeffs() += h * d.att_dot;
  for (int i = 0; i < dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    o.q[k] += h * d.q_dot[k];
    o.qd[k] += h * d.qd_dot[k];
  }
  return o;
}

MultibodyState rk4_combine(const MultibodyState& s, const MultibodyDerivative& k1, const MultibodyDerivative& k2,
                           const MultibodyDerivative& k3, const MultibodyDerivative& k4, double dt, int dof) {
  MultibodyState o = s;
  const double h6 = dt / 6.0;
  o.p += h6 * (k1.p_dot + 2.0 * k2.p_dot + 2.0 * k3.p_dot + k4.p_dot);
  o.v_b += h6 * (k1.v_dot + 2.0 * k2.v_dot + 2.0 * k3.v_dot + k4.v_dot);
  o.w_b += h6 * (k1.w_dot + 2.0 * k2.w_dot + 2.0 * k3.w_dot + k4.w_dot);
  o.att.coeffs() += h6 * (k1.att_dot + 2.0 * k2.att_dot + 2.0 * k3.att_dot + k4.att_dot);
  o.att.normalize();
  for (int i = 0; i < dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    o.q[k] += h6 * (k1.q_dot[k] + 2.0 * k2.q_dot[k] + 2.0 * k3.q_dot[k] + k4.q_dot[k]);
    o.qd[k] += h6 * (k1.qd_dot[k] + 2.0 * k2.qd_dot[k] + 2.0 * k3.qd_dot[k] + k4.qd_dot[k]);
  }
  return o;
}

MultibodyState rk4_step(const MultibodyModel& m, const MultibodyState& s, const MultibodyInput& u, double dt) {
  return rk4_step_with(m, s, [&u](const MultibodyState&) -> const MultibodyInput& { return u; }, dt);
}

Vector3d end_effector_position(const MultibodyModel& m, const MultibodyState& s) {
  Vector3d p_b = Vector3d::Zero();
  if (m.dof > 0) {
    const auto T = joint_frames(m, s);
    const auto k = static_cast<std::size_t>(m.dof - 1);
    p_b = T[k] * m.T_fix[k].translation();
  }
  return s.p + s.att.toRotationMatrix() * p_b;
}

Vector3d end_effector_velocity(const MultibodyModel& m, const MultibodyState& s) {
  const Matrix3d R = s.att.toRotationMatrix();
  if (m.dof == 0) return R * s.v_b;
  const Velocities vel = velocities(m, s);
  const auto T = joint_frames(m, s);
  const auto k = static_cast<std::size_t>(m.dof - 1);
  const Vector3d r = m.T_fix[k].translation();  // end effector in J_n
  const Vector3d v_J = vel.v[k].tail<3>() + vel.v[k].head<3>().cross(r);
  return R * T[k].linear() * v_J;
}

double kinetic_energy(const MultibodyModel& m, const MultibodyState& s) {
  const Velocities vel = velocities(m, s);
  double T = 0.5 * vel.v0.dot(m.I_base * vel.v0);
  for (int i = 0; i < m.dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    T += 0.5 * vel.v[k].dot(m.I_link[k] * vel.v[k]) + 0.5 * m.armature[k] * s.qd[k] * s.qd[k];
  }
  return T;
}

double potential_energy(const MultibodyModel& m, const MultibodyState& s) {
  // NED: z points down, so U = -sum m_i g z_i of the centres of mass.
  const Matrix3d R = s.att.toRotationMatrix();
  double mz = m.I_base(5, 5) * s.p.z();  // the platform's centre of mass is the body origin
  const auto T = joint_frames(m, s);
  for (int i = 0; i < m.dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const double mi = m.I_link[k](5, 5);
    const Vector3d mc(m.I_link[k](2, 4), m.I_link[k](0, 5), m.I_link[k](1, 3));  // m * c from the m cx block
    const Vector3d c = mc / mi;
    mz += mi * (s.p + R * (T[k] * c)).z();
  }
  return -m.g * mz;
}

Vector6d momentum(const MultibodyModel& m, const MultibodyState& s) {
  const Velocities vel = velocities(m, s);
  const Matrix3d R = s.att.toRotationMatrix();
  // A spatial force [n; f] in a frame at (R_i, p_i) is [R_i n + p_i x R_i f; R_i f] in the earth frame.
  auto to_earth = [](const Matrix3d& Ri, const Vector3d& pi, const Vector6d& h) {
    Vector6d out;
    out.tail<3>() = Ri * h.tail<3>();
    out.head<3>() = Ri * h.head<3>() + pi.cross(out.tail<3>());
    return out;
  };
  Vector6d total = to_earth(R, s.p, m.I_base * vel.v0);
  const auto T = joint_frames(m, s);
  for (int i = 0; i < m.dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    total += to_earth(R * T[k].linear(), s.p + R * T[k].translation(), m.I_link[k] * vel.v[k]);
  }
  return total;
}

}  // namespace amcgen
