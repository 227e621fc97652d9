#include "amcgen/model/multibody.h"

#include <fmt/format.h>

#include <stdexcept>
#include <utility>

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

// Spatial motion cross product crm(v) m (Featherstone eq. 2.31).
Vector6d crm(const Vector6d& v, const Vector6d& mv) {
  Vector6d out;
  out.head<3>() = v.head<3>().cross(mv.head<3>());
  out.tail<3>() = v.head<3>().cross(mv.tail<3>()) + v.tail<3>().cross(mv.head<3>());
  return out;
}

// A B for 3 x 3 matrices, written out (a general product is a call at -O2; this inlines).
Matrix3d mul3(const Matrix3d& A, const Matrix3d& B) {
  Matrix3d o;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) o(i, j) = A(i, 0) * B(0, j) + A(i, 1) * B(1, j) + A(i, 2) * B(2, j);
  return o;
}

// One step of ^bT_{J_i} = ^bT_{J_{i-1}} T_tree Rz(q_i + offset_i), T_tree = ^bT_0 for the first joint and
// ^{J_{i-1}}T_{Sigma_{i-1}} after it: (R, p) holds the parent's pose on entry and link i's on return.
// Rz is applied to the columns: R Rz = [c r_0 + s r_1, c r_1 - s r_0, r_2].
void joint_pose_step(const MultibodyModel& m, int i, double q, Matrix3d& R, Vector3d& p) {
  const auto k = static_cast<std::size_t>(i);
  const Isometry3d& tree = i == 0 ? m.T_b0 : m.T_fix[k - 1];
  p += R * tree.translation();
  const Matrix3d M = mul3(R, tree.linear());
  const double th = q + m.theta_offset[k], c = std::cos(th), sn = std::sin(th);
  R.col(0) = c * M.col(0) + sn * M.col(1);
  R.col(1) = c * M.col(1) - sn * M.col(0);
  R.col(2) = M.col(2);
}

// Poses ^bT_{J_i} of every joint frame in the body frame.
std::array<Isometry3d, kMaxArmDof> joint_frames(const MultibodyModel& m, const MultibodyState& s) {
  std::array<Isometry3d, kMaxArmDof> T;
  Matrix3d R = Matrix3d::Identity();
  Vector3d p = Vector3d::Zero();
  for (int i = 0; i < m.dof; ++i) {
    joint_pose_step(m, i, s.q[static_cast<std::size_t>(i)], R, p);
    T[static_cast<std::size_t>(i)].linear() = R;
    T[static_cast<std::size_t>(i)].translation() = p;
    T[static_cast<std::size_t>(i)].makeAffine();
  }
  return T;
}

// A symmetric spatial (or articulated-body) inertia [[A, B], [B^T, C]] ([angular; linear] rows) as
// its three 3 x 3 blocks, A and C symmetric (Featherstone eq. 2.63, Sec. 7.3), with the products
// written out so that the articulated-body pass inlines whole, without temporaries.
struct Inertia {
  Matrix3d A, B, C;

  static Inertia of(const Matrix6d& I) {
    return Inertia{I.topLeftCorner<3, 3>(), I.topRightCorner<3, 3>(), I.bottomRightCorner<3, 3>()};
  }
  Matrix6d matrix() const {
    Matrix6d I;
    I << A, B, B.transpose(), C;
    return I;
  }
  Vector6d operator*(const Vector6d& v) const {  // [A w + B v_l; B^T w + C v_l]
    Vector6d o;
    for (int i = 0; i < 3; ++i) {
      o(i) = A(i, 0) * v(0) + A(i, 1) * v(1) + A(i, 2) * v(2) + B(i, 0) * v(3) + B(i, 1) * v(4) + B(i, 2) * v(5);
      o(3 + i) = B(0, i) * v(0) + B(1, i) * v(1) + B(2, i) * v(2) + C(i, 0) * v(3) + C(i, 1) * v(4) + C(i, 2) * v(5);
    }
    return o;
  }
  // *this += I - U V^T with V = U / D: the parent's share of a child's articulated inertia, I^a = I^A - U U^T / D
  // (Featherstone eq. 7.38), whose symmetric blocks A, C are formed from their upper triangles.
  void add_articulated(const Inertia& I, const Vector6d& U, const Vector6d& V) {
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i <= j; ++i) {
        A(i, j) += I.A(i, j) - U(i) * V(j);
        C(i, j) += I.C(i, j) - U(3 + i) * V(3 + j);
      }
      for (int i = 0; i < 3; ++i) B(i, j) += I.B(i, j) - U(i) * V(3 + j);
    }
    A(1, 0) = A(0, 1), A(2, 0) = A(0, 2), A(2, 1) = A(1, 2);
    C(1, 0) = C(0, 1), C(2, 0) = C(0, 2), C(2, 1) = C(1, 2);
  }
};

// A rigid body's spatial inertia I_J (mass m, first moment h = m c and rotational inertia Ibar about
// the origin of its frame J) in the body frame, J at (R, p): with h_r = R h,
//   h_b = h_r + m p,  Ibar_b = R Ibar R^T - m p p^T - h_r p^T - p h_r^T + (m |p|^2 + 2 p . h_r) 1
// (Featherstone eq. 2.63 shifted by p: Ibar - [p x][h x] - [h x][p x] - m [p x]^2, [a x][b x] = b a^T - (a . b) 1).
Inertia rigid_in_body(const Matrix6d& I_J, const Matrix3d& R, const Vector3d& p) {
  const double mass = I_J(5, 5);
  const Vector3d h_r = R * Vector3d(I_J(2, 4), I_J(0, 5), I_J(1, 3));  // m c x is the top-right block
  const Matrix3d RI = mul3(R, I_J.topLeftCorner<3, 3>());
  const double diag = mass * p.squaredNorm() + 2.0 * p.dot(h_r);
  Inertia o;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i <= j; ++i) {
      const double RIRt = RI(i, 0) * R(j, 0) + RI(i, 1) * R(j, 1) + RI(i, 2) * R(j, 2);
      o.A(j, i) = o.A(i, j) = RIRt - mass * p(i) * p(j) - h_r(i) * p(j) - p(i) * h_r(j) + (i == j ? diag : 0.0);
    }
  o.B = skew(h_r + mass * p);
  o.C = mass * Matrix3d::Identity();
  return o;
}

// x = I^-1 b for a symmetric positive definite 6 x 6 I: Cholesky I = L L^T, then the two triangular
// solves (Golub & Van Loan Alg. 4.2.1), fixed size and unrolled; one division per column (the
// reciprocals of L's diagonal), since divisions and square roots are the long-latency chain here.
Vector6d spd_solve(const Matrix6d& I, const Vector6d& b) {
  Matrix6d L;
  Vector6d inv;  // 1 / L(j, j)
  for (int j = 0; j < 6; ++j) {
    double d = I(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    L(j, j) = std::sqrt(d);
    inv(j) = 1.0 / L(j, j);
    for (int i = j + 1; i < 6; ++i) {
      double x = I(i, j);
      for (int k = 0; k < j; ++k) x -= L(i, k) * L(j, k);
      L(i, j) = x * inv(j);
    }
  }
  Vector6d y;
  for (int i = 0; i < 6; ++i) {
    double x = b(i);
    for (int k = 0; k < i; ++k) x -= L(i, k) * y(k);
    y(i) = x * inv(i);
  }
  for (int i = 6; i-- > 0;) {
    double x = y(i);
    for (int k = i + 1; k < 6; ++k) x -= L(k, i) * y(k);
    y(i) = x * inv(i);
  }
  return y;
}

// ^iX_lambda(i) as the pair (E, r): E rotates parent to child coordinates and r is the child's origin
// in the parent, X = [[E, 0], [-E r x, E]] (Featherstone Sec. 2.8), for the link-frame recursions of
// composite_inertia and of the energy and momentum diagnostics.
struct Xform {
  Matrix3d E;
  Vector3d r;

  Vector6d motion(const Vector6d& v) const {  // X v
    Vector6d o;
    o.head<3>() = E * v.head<3>();
    o.tail<3>() = E * (v.tail<3>() - r.cross(v.head<3>()));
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
};

Velocities velocities(const MultibodyModel& m, const MultibodyState& s) {
  Velocities out;
  out.v0 << s.w_b, s.v_b;
  const Vector6d* parent = &out.v0;
  for (int i = 0; i < m.dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.v[k] = joint_xform(m, i, s.q[k]).motion(*parent);
    out.v[k](2) += s.qd[k];  // S = e_z (rotation about the joint frame's z axis)
    parent = &out.v[k];
  }
  return out;
}

// The arm's articulated-body quantities of Featherstone Table 7.1, all in body coordinates: the joint
// axes S_i = [z_i; p_i x z_i], the velocity-product accelerations c_i, U_i = I^A_i S_i,
// D_i = S_i^T U_i + armature_i and u_i = tau_i - S_i^T p^A_i.
struct ArticulatedArm {
  std::array<Vector6d, kMaxArmDof> S, c, U;
  std::array<double, kMaxArmDof> D{}, u{};
};

// Passes 1 and 2 of the articulated-body algorithm (Featherstone Table 7.1) with every quantity in the
// body frame's coordinates, as in Featherstone Sec. 7.3's remark on a single coordinate system: the
// inward pass then adds the children's articulated inertias without transforming them (I^A_lambda +=
// I^a_i), and only each link's rigid inertia is moved into the body frame. Returns I^A_0 and p^A_0.
std::pair<Matrix6d, Vector6d> articulate(const MultibodyModel& m, const MultibodyState& s, const MultibodyInput& in,
                                         ArticulatedArm& arm) {
  const int n = m.dof;
  std::array<Inertia, kMaxArmDof> IA;
  std::array<Vector6d, kMaxArmDof> pA;
  Vector6d v;
  v << s.w_b, s.v_b;
  Inertia IA0 = Inertia::of(m.I_base);
  Vector6d fx0;
  fx0 << in.M_b, in.F_b;
  Vector6d pA0 = crf(v, IA0 * v) - fx0;
  Matrix3d R = Matrix3d::Identity();
  Vector3d p = Vector3d::Zero();
  for (int i = 0; i < n; ++i) {  // pass 1 (outward): v_i = v_lambda + S_i qd_i, c_i = v_i x S_i qd_i
    const auto k = static_cast<std::size_t>(i);
    joint_pose_step(m, i, s.q[k], R, p);
    arm.S[k] << R.col(2), p.cross(R.col(2));
    const Vector6d Sqd = arm.S[k] * s.qd[k];
    v += Sqd;
    arm.c[k] = crm(v, Sqd);
    IA[k] = rigid_in_body(m.I_link[k], R, p);
    pA[k] = crf(v, IA[k] * v);
  }
  if (n > 0 && in.f_ext_n.squaredNorm() > 0.0) {
    // The contact force acts at the end effector, the origin of Sigma_n (T_fix[n-1]'s translation in J_n).
    const Vector3d f = s.att.toRotationMatrix().transpose() * in.f_ext_n;
    const Vector3d p_e = p + R * m.T_fix[static_cast<std::size_t>(n - 1)].translation();
    Vector6d fx;
    fx << p_e.cross(f), f;
    pA[static_cast<std::size_t>(n - 1)] -= fx;
  }
  for (int i = n - 1; i >= 0; --i) {  // pass 2 (inward)
    const auto k = static_cast<std::size_t>(i);
    arm.U[k] = IA[k] * arm.S[k];
    arm.D[k] = arm.S[k].dot(arm.U[k]) + m.armature[k];
    arm.u[k] = in.tau[k] - arm.S[k].dot(pA[k]);
    // I^a = I^A - U V^T, V = U / D (exact with the armature in D, Featherstone eq. 7.38), and
    // p^a = p^A + I^a c + V u = p^A + I^A c - U (V . c) + V u.
    const Vector6d V = arm.U[k] * (1.0 / arm.D[k]);
    const Vector6d pa = pA[k] + IA[k] * arm.c[k] - arm.U[k] * V.dot(arm.c[k]) + V * arm.u[k];
    (i == 0 ? IA0 : IA[k - 1]).add_articulated(IA[k], arm.U[k], V);
    (i == 0 ? pA0 : pA[k - 1]) += pa;
  }
  return {IA0.matrix(), pA0};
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
  // The composite-rigid-body recursion (Featherstone Sec. 6.2): I^c_i = I_i + X_{i+1}^T I^c_{i+1} X_{i+1}, in
  // link coordinates. Kept apart from the simulation's pass: it is evaluated once per design, and the
  // identified body M_id it gives (vehicle_model.h) sets the designed gains and the generated code's bytes.
  Matrix6d Ic = Matrix6d::Zero();
  for (int i = m.dof; i-- > 0;) {
    const auto k = static_cast<std::size_t>(i);
    Ic = m.I_link[k] + (i + 1 < m.dof ? joint_xform(m, i + 1, q[k + 1]).inertia_to_parent(Ic) : Matrix6d::Zero());
  }
  Ic = m.I_base + (m.dof > 0 ? joint_xform(m, 0, q[0]).inertia_to_parent(Ic) : Matrix6d::Zero());
  return 0.5 * (Ic + Ic.transpose());  // symmetric to the last bit, as a spatial inertia read from a file
}

MultibodyAccel forward_dynamics(const MultibodyModel& m, const MultibodyState& s, const MultibodyInput& u) {
  ArticulatedArm arm;
  const auto [IA0, pA0] = articulate(m, s, u, arm);
  // Pass 3 (outward): accelerations, base first: a_i = a_lambda + c_i + S_i qdd_i.
  const Vector6d a0 = -spd_solve(IA0, pA0);  // IA0 is symmetric positive definite
  MultibodyAccel out;
  Vector6d a = a0;
  for (int i = 0; i < m.dof; ++i) {
    const auto k = static_cast<std::size_t>(i);
    a += arm.c[k];
    out.qdd[k] = (arm.u[k] - arm.U[k].dot(a)) / arm.D[k];
    a += arm.S[k] * out.qdd[k];
  }
  // Uniform gravity = a fictitious base acceleration; joint accelerations are unchanged by it.
  const Vector3d g_b = s.att.toRotationMatrix().transpose() * Vector3d(0.0, 0.0, m.g);
  out.w_b_dot = a0.head<3>();
  out.v_b_dot = a0.tail<3>() + g_b;
  return out;
}

MultibodyDerivative derivative(const MultibodyModel& m, const MultibodyState& s, const MultibodyInput& u) {
  return derivative(s, forward_dynamics(m, s, u));
}

MultibodyDerivative derivative(const MultibodyState& s, const MultibodyAccel& a) {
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

EndEffectorMotion end_effector_motion(const MultibodyModel& m, const MultibodyState& s) {
  Matrix3d R = Matrix3d::Identity();
  Vector3d p = Vector3d::Zero(), w = s.w_b, v = s.v_b;
  for (int i = 0; i < m.dof; ++i) {  // v_i = v_lambda + S_i qd_i, S_i = [z_i; p_i x z_i]
    const auto k = static_cast<std::size_t>(i);
    joint_pose_step(m, i, s.q[k], R, p);
    w += R.col(2) * s.qd[k];
    v += p.cross(R.col(2)) * s.qd[k];
  }
  const Vector3d p_e = m.dof > 0 ? Vector3d(p + R * m.T_fix[static_cast<std::size_t>(m.dof - 1)].translation())
                                 : Vector3d::Zero();
  const Matrix3d R_nb = s.att.toRotationMatrix();
  return EndEffectorMotion{s.p + R_nb * p_e, R_nb * (v + w.cross(p_e))};
}

Vector3d end_effector_position(const MultibodyModel& m, const MultibodyState& s) { return end_effector_motion(m, s).p; }

Vector3d end_effector_velocity(const MultibodyModel& m, const MultibodyState& s) { return end_effector_motion(m, s).v; }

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
