#include "amcgen/model/arm_dynamics.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "amcgen/model/arm_kinematics.h"
#include "amcgen/model/spatial.h"

namespace amcgen {
namespace {

using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

void check_arm(const ArmModel& arm, const char* who) {
  if (arm.dof() <= 0) throw std::invalid_argument(fmt::format("{}: the arm has no links", who));
  if (!(std::isfinite(arm.base_rotation_z) && arm.base_offset.allFinite()))
    throw std::invalid_argument(fmt::format(
        "{}: base_rotation_z {} or base_offset [{}, {}, {}] is not finite", who,
        arm.base_rotation_z, arm.base_offset.x(), arm.base_offset.y(), arm.base_offset.z()));
  for (int i = 0; i < arm.dof(); ++i) {
    const ArmLink& L = arm.links[i];
    if (!(std::isfinite(L.a) && std::isfinite(L.alpha) && std::isfinite(L.d) &&
          std::isfinite(L.theta_offset)))
      throw std::invalid_argument(
          fmt::format("{}: link {} D-H parameters are not finite (a {}, alpha {}, d {}, "
                      "theta_offset {})",
                      who, i + 1, L.a, L.alpha, L.d, L.theta_offset));
    if (!(std::isfinite(L.mass) && L.mass >= 0.0))
      throw std::invalid_argument(
          fmt::format("{}: link {} mass is {} kg; it must be finite and >= 0", who, i + 1, L.mass));
    if (!(L.com.allFinite() && L.inertia.allFinite()))
      throw std::invalid_argument(
          fmt::format("{}: link {} com or inertia is not finite", who, i + 1));
  }
}

void check_vector(const Eigen::VectorXd& v, int n, const char* who, const char* name) {
  if (v.size() != n)
    throw std::invalid_argument(
        fmt::format("{}: {} has {} entries, the arm has {} joints", who, name, v.size(), n));
  if (!v.allFinite())
    throw std::invalid_argument(fmt::format("{}: {} is not finite: [{}]", who, name,
                                            fmt::join(v.data(), v.data() + v.size(), ", ")));
}

void check_vector3(const Eigen::Vector3d& v, const char* who, const char* name) {
  if (!v.allFinite())
    throw std::invalid_argument(
        fmt::format("{}: {} is not finite: [{}, {}, {}]", who, name, v.x(), v.y(), v.z()));
}

// Spatial vectors at O_b in Sigma_b: motion m = [omega; v_O], force f = [n_O; f].
// Motion cross product m x (crm) and force cross product m x* (crf = -crm^T).
Matrix6d crm(const Vector6d& m) {
  Matrix6d X = Matrix6d::Zero();
  X.topLeftCorner<3, 3>() = skew(m.head<3>());
  X.bottomLeftCorner<3, 3>() = skew(m.tail<3>());
  X.bottomRightCorner<3, 3>() = X.topLeftCorner<3, 3>();
  return X;
}

Matrix6d crf(const Vector6d& m) { return -crm(m).transpose(); }

// Joint axes S_j = [z_{j-1}; o_{j-1} x z_{j-1}] and composite inertias I^C_k = sum_{i>=k} I_i,
// the ingredients of M_m and its derivatives.
struct Composite {
  Matrix6Xd S;
  std::vector<Matrix6d> IC;
};

Composite composite(const ArmModel& arm, const Eigen::VectorXd& q) {
  const int n = arm.dof();
  std::vector<Eigen::Isometry3d> T;
  arm_frames(arm, q, T);
  Composite c;
  c.S.resize(6, n);
  c.IC.resize(n);
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d z = T[j].linear().col(2);
    c.S.col(j) << z, T[j].translation().cross(z);
  }
  Matrix6d acc = Matrix6d::Zero();
  for (int i = n - 1; i >= 0; --i) {
    const ArmLink& L = arm.links[i];
    const Eigen::Matrix3d& R = T[i + 1].linear();
    acc += spatial_inertia(L.mass, T[i + 1] * L.com, R * L.inertia * R.transpose());
    c.IC[i] = acc;
  }
  return c;
}

}  // namespace

ArmWrench rne(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
              const Eigen::VectorXd& qdd, const BaseMotion& base, const Eigen::Vector3d& f_ext_b) {
  check_arm(arm, "rne");
  const int n = arm.dof();
  check_vector(q, n, "rne", "q");
  check_vector(qd, n, "rne", "qd");
  check_vector(qdd, n, "rne", "qdd");
  check_vector3(base.v, "rne", "base.v");
  check_vector3(base.v_dot, "rne", "base.v_dot");
  check_vector3(base.omega, "rne", "base.omega");
  check_vector3(base.omega_dot, "rne", "base.omega_dot");
  check_vector3(base.g_b, "rne", "base.g_b");
  check_vector3(f_ext_b, "rne", "f_ext_b");

  std::vector<Eigen::Isometry3d> T;
  arm_frames(arm, q, T);

  // Outward pass. Gravity enters as a fictitious upward acceleration of the base, so that
  // F_i = m_i a_ci already holds the paper's "- ^nR^T m_i g" of eq. (11).
  std::vector<Eigen::Vector3d> F(n), M(n);
  Eigen::Vector3d w = base.omega;
  Eigen::Vector3d w_dot = base.omega_dot;
  const Eigen::Vector3d& o0 = T[0].translation();
  Eigen::Vector3d a = base.v_dot + base.omega.cross(base.v) + base.omega_dot.cross(o0) +
                      base.omega.cross(base.omega.cross(o0)) - base.g_b;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d z = T[i].linear().col(2);
    w_dot += qdd(i) * z + qd(i) * w.cross(z);
    w += qd(i) * z;
    const Eigen::Vector3d r = T[i + 1].translation() - T[i].translation();
    a += w_dot.cross(r) + w.cross(w.cross(r));
    const ArmLink& L = arm.links[i];
    const Eigen::Matrix3d& R = T[i + 1].linear();
    const Eigen::Vector3d rc = R * L.com;  // c_i - o_i
    const Eigen::Vector3d a_c = a + w_dot.cross(rc) + w.cross(w.cross(rc));
    F[i] = L.mass * a_c;
    const Eigen::Matrix3d A = R * L.inertia * R.transpose();
    M[i] = A * w_dot + w.cross(A * w);
  }

  // Inward pass: f, nm are the force and moment (about o_i) that link i exerts on link i+1.
  ArmWrench out;
  out.tau.resize(n);
  Eigen::Vector3d f = -f_ext_b;
  Eigen::Vector3d nm = Eigen::Vector3d::Zero();
  for (int i = n - 1; i >= 0; --i) {
    const Eigen::Vector3d& o_prev = T[i].translation();
    const Eigen::Vector3d& o_i = T[i + 1].translation();
    const Eigen::Vector3d c = T[i + 1] * arm.links[i].com;
    nm = M[i] + (c - o_prev).cross(F[i]) + nm + (o_i - o_prev).cross(f);
    f = F[i] + f;
    out.tau(i) = T[i].linear().col(2).dot(nm);
  }
  out.f_arm = -f;
  out.n_arm = -(nm + o0.cross(f));
  return out;
}

Eigen::MatrixXd M_m(const ArmModel& arm, const Eigen::VectorXd& q) {
  check_arm(arm, "M_m");
  const int n = arm.dof();
  check_vector(q, n, "M_m", "q");
  const Composite c = composite(arm, q);
  Eigen::MatrixXd M(n, n);
  for (int k = 0; k < n; ++k) {
    const Vector6d F = c.IC[k] * c.S.col(k);
    for (int j = 0; j <= k; ++j) M(j, k) = M(k, j) = c.S.col(j).dot(F);
  }
  return M;
}

Eigen::MatrixXd C_m(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  check_arm(arm, "C_m");
  const int n = arm.dof();
  check_vector(q, n, "C_m", "q");
  check_vector(qd, n, "C_m", "qd");
  const Composite c = composite(arm, q);
  const Matrix6Xd& S = c.S;

  // D[l] = dM/dq_l, filled for j <= k and mirrored.
  std::vector<Eigen::MatrixXd> D(n, Eigen::MatrixXd::Zero(n, n));
  Matrix6Xd F(6, n);
  for (int k = 0; k < n; ++k) F.col(k) = c.IC[k] * S.col(k);
  for (int l = 0; l < n; ++l) {
    const Matrix6d X = crm(S.col(l));
    // j <= l <= k: -(S_l x S_j)^T I^C_k S_k (zero for j = l).
    for (int j = 0; j < l; ++j) {
      const Vector6d u = X * S.col(j);
      for (int k = l; k < n; ++k) D[l](j, k) = D[l](k, j) = -u.dot(F.col(k));
    }
    // j <= k < l: S_j^T (S_l x* I^C_l - I^C_l S_l x) S_k.
    if (l > 0) {
      const Matrix6d G = crf(S.col(l)) * c.IC[l] - c.IC[l] * X;
      const Matrix6Xd GS = G * S.leftCols(l);
      for (int k = 0; k < l; ++k)
        for (int j = 0; j <= k; ++j) D[l](j, k) = D[l](k, j) = S.col(j).dot(GS.col(k));
    }
  }

  Eigen::MatrixXd M_dot = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd W(n, n);
  for (int l = 0; l < n; ++l) {
    M_dot += qd(l) * D[l];
    W.col(l) = D[l] * qd;
  }
  return 0.5 * (M_dot + W - W.transpose());
}

Eigen::VectorXd g_m(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::Vector3d& g_b) {
  check_arm(arm, "g_m");
  const int n = arm.dof();
  check_vector(q, n, "g_m", "q");
  check_vector3(g_b, "g_m", "g_b");
  std::vector<Eigen::Isometry3d> T;
  arm_frames(arm, q, T);
  Eigen::VectorXd g(n);
  double mass = 0.0;
  Eigen::Vector3d first_moment = Eigen::Vector3d::Zero();  // sum m_i c_i over links j..dof
  for (int j = n - 1; j >= 0; --j) {
    const ArmLink& L = arm.links[j];
    mass += L.mass;
    first_moment += L.mass * (T[j + 1] * L.com);
    const Eigen::Vector3d r = first_moment - mass * T[j].translation();  // m^C (c^C - o)
    g(j) = -T[j].linear().col(2).dot(r.cross(g_b));
  }
  return g;
}

}  // namespace amcgen
