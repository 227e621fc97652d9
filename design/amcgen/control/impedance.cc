#include "amcgen/control/impedance.h"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "amcgen/model/arm_dynamics.h"
#include "amcgen/model/arm_kinematics.h"

namespace amcgen {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

std::string format_matrix(const Eigen::Matrix3d& K) {
  return fmt::format("[[{}, {}, {}], [{}, {}, {}], [{}, {}, {}]]", K(0, 0), K(0, 1), K(0, 2),
                     K(1, 0), K(1, 1), K(1, 2), K(2, 0), K(2, 1), K(2, 2));
}

std::string format_vector(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += fmt::format(i ? ", {}" : "{}", v(i));
  return s + "]";
}

void check_spd(const Eigen::Matrix3d& K, const char* who, const char* name) {
  if (!K.allFinite())
    throw std::invalid_argument(fmt::format("{}: {} is not finite: {}", who, name, format_matrix(K)));
  const double asym = (K - K.transpose()).cwiseAbs().maxCoeff();
  // A gain typed or computed as symmetric differs from its transpose by round-off at most.
  if (asym > 16.0 * kEps * K.cwiseAbs().maxCoeff())
    throw std::invalid_argument(fmt::format("{}: {} is not symmetric (max |K - K^T| = {}): {}", who,
                                            name, asym, format_matrix(K)));
  const Eigen::LLT<Eigen::Matrix3d> llt(0.5 * (K + K.transpose()));
  if (llt.info() != Eigen::Success)
    throw std::invalid_argument(fmt::format("{}: {} is not positive definite (eigenvalues {}): {}",
                                            who, name,
                                            format_vector(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
                                                              0.5 * (K + K.transpose()), Eigen::EigenvaluesOnly)
                                                              .eigenvalues()),
                                            format_matrix(K)));
}

void check_options(const DlsOptions& o, const char* who) {
  if (!(std::isfinite(o.w0) && o.w0 > 0.0) || !(std::isfinite(o.lambda_max) && o.lambda_max > 0.0))
    throw std::invalid_argument(fmt::format(
        "{}: DlsOptions need positive finite w0 and lambda_max, got w0 = {}, lambda_max = {}", who,
        o.w0, o.lambda_max));
}

void check_arm3(const ArmModel& arm, const char* who) {
  if (arm.dof() != 3)
    throw std::invalid_argument(fmt::format(
        "{}: the impedance law of eq. (38) inverts J_eb (3 x dof) and needs a 3-DOF arm, got {} joints",
        who, arm.dof()));
}

template <class V>
void check_vec(const Eigen::MatrixBase<V>& v, Eigen::Index n, const char* who, const char* name) {
  if (v.size() != n)
    throw std::invalid_argument(fmt::format("{}: {} has {} entries, expected {}", who, name, v.size(), n));
  if (!v.allFinite())
    throw std::invalid_argument(fmt::format("{}: {} is not finite: {}", who, name, format_vector(v)));
}

// lambda of the Nakamura-Hanafusa schedule: lambda^2 = lambda_max^2 (1 - (w/w0)^2) below w0.
double damping(double w, const DlsOptions& o) {
  if (w >= o.w0) return 0.0;
  const double r = w / o.w0;
  return o.lambda_max * std::sqrt(1.0 - r * r);
}

// The 3 x 3 case without heap allocation. Undamped (w = |det J| >= w0) it is J^-1 by cofactors,
// accurate to O(eps cond(J)) there since cond(J) <= s1^2 s2 / w0 stays moderate (~30 for the
// paper's arm); damped, J^# = V diag(s / (s^2 + lambda^2)) U^T from the SVD.
Eigen::Matrix3d dls3(const Eigen::Matrix3d& J, const DlsOptions& o, double& w, double& lambda) {
  const double det = J.determinant();
  if (std::abs(det) >= o.w0) {
    w = std::abs(det);
    lambda = 0.0;
    Eigen::Matrix3d Jinv;
    Jinv.row(0) = J.col(1).cross(J.col(2)).transpose() / det;
    Jinv.row(1) = J.col(2).cross(J.col(0)).transpose() / det;
    Jinv.row(2) = J.col(0).cross(J.col(1)).transpose() / det;
    return Jinv;
  }
  // Dynamic-size SVD: g++ 12 at -O2 reports a false maybe-uninitialized inside the fixed 3 x 3 JacobiSVD.
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(J), Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  w = s(0) * s(1) * s(2);
  lambda = damping(w, o);
  const double l2 = lambda * lambda;
  Eigen::Vector3d f;
  // s = 0 with lambda = 0 cannot happen (w = 0 < w0 forces lambda = lambda_max); the guard keeps
  // an exactly-zero singular value of a damped J from producing 0/0.
  for (int i = 0; i < 3; ++i) f(i) = s(i) > 0.0 ? s(i) / (s(i) * s(i) + l2) : 0.0;
  return svd.matrixV() * f.asDiagonal() * svd.matrixU().transpose();
}

Eigen::Vector3d armature_diag(const ArmModel& arm) {
  return Eigen::Vector3d(arm.links[0].armature, arm.links[1].armature, arm.links[2].armature);
}

// rne's link checks, done here because impedance_torque runs its own recursion.
void check_links(const ArmModel& arm, const char* who) {
  for (std::size_t i = 0; i < arm.links.size(); ++i) {
    const ArmLink& L = arm.links[i];
    if (!(std::isfinite(L.mass) && L.mass >= 0.0) || !L.com.allFinite() || !L.inertia.allFinite() ||
        !(std::isfinite(L.armature) && L.armature >= 0.0))
      throw std::invalid_argument(fmt::format(
          "{}: link {} has a bad mass {}, armature {} or a non-finite com or inertia", who, i + 1, L.mass, L.armature));
  }
}

// ^bT_i, i = 0..3, on the stack (arm_frames' recursion without its std::vector).
using Frames = std::array<Eigen::Isometry3d, 4>;
void frames3(const ArmModel& arm, const Eigen::Vector3d& q, Frames& T) {
  T[0].setIdentity();
  T[0].linear() = Eigen::AngleAxisd(arm.base_rotation_z, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T[0].translation() = arm.base_offset;
  for (int i = 0; i < 3; ++i) T[i + 1] = T[i] * dh_transform(arm.links[static_cast<std::size_t>(i)], q(i));
}

// Link geometry resolved in Sigma_b at the current pose, shared by the Newton-Euler passes.
struct LinkTerms {
  std::array<Eigen::Vector3d, 3> z, r, rc;  // joint axis z_{i-1}, o_i - o_{i-1}, c_i - o_i
  std::array<Eigen::Matrix3d, 3> A;         // R_i I_i R_i^T
};

LinkTerms link_terms(const ArmModel& arm, const Frames& T) {
  LinkTerms L;
  for (std::size_t k = 0; k < 3; ++k) {
    const Eigen::Matrix3d& R = T[k + 1].linear();
    L.z[k] = T[k].linear().col(2);
    L.r[k] = T[k + 1].translation() - T[k].translation();
    L.rc[k] = R * arm.links[k].com;
    L.A[k] = R * arm.links[k].inertia * R.transpose();
  }
  return L;
}

// Newton-Euler with the base at rest (arm_dynamics.h's rne with BaseMotion{0, 0, 0, 0, g_b} and
// no external force): M_m acc + C_m(v) v + g_m(g_b).
Eigen::Vector3d rne_at_rest(const ArmModel& arm, const LinkTerms& L, const Eigen::Vector3d& v,
                            const Eigen::Vector3d& acc, const Eigen::Vector3d& g_b) {
  std::array<Eigen::Vector3d, 3> F, Mo;
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), w_dot = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = -g_b;  // gravity as an upward acceleration of the base
  for (std::size_t k = 0; k < 3; ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    w_dot += acc(i) * L.z[k] + v(i) * w.cross(L.z[k]);
    w += v(i) * L.z[k];
    a += w_dot.cross(L.r[k]) + w.cross(w.cross(L.r[k]));
    F[k] = arm.links[k].mass * (a + w_dot.cross(L.rc[k]) + w.cross(w.cross(L.rc[k])));
    Mo[k] = L.A[k] * w_dot + w.cross(L.A[k] * w);
  }
  Eigen::Vector3d tau, f = Eigen::Vector3d::Zero(), nm = Eigen::Vector3d::Zero();
  for (int i = 2; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    nm = Mo[k] + (L.r[k] + L.rc[k]).cross(F[k]) + nm + L.r[k].cross(f);
    f += F[k];
    tau(i) = L.z[k].dot(nm);
  }
  return tau;
}

}  // namespace

void check_impedance_gains(const ImpedanceGains& gains, const char* who) {
  check_spd(gains.K_P, who, "K_P");
  check_spd(gains.K_D, who, "K_D");
}

Eigen::MatrixXd dls_inverse(const Eigen::Matrix3Xd& J, const DlsOptions& options,
                            double* manipulability, double* lambda) {
  check_options(options, "dls_inverse");
  if (J.cols() == 0) throw std::invalid_argument("dls_inverse: J has no columns");
  if (!J.allFinite()) throw std::invalid_argument("dls_inverse: J is not finite");
  double w = 0.0, lam = 0.0;
  Eigen::MatrixXd Jp;
  if (J.cols() == 3) {
    Jp = dls3(J, options, w, lam);
  } else {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd& s = svd.singularValues();
    w = s.size() == 3 ? s(0) * s(1) * s(2) : 0.0;
    lam = damping(w, options);
    Eigen::VectorXd f(s.size());
    for (Eigen::Index i = 0; i < s.size(); ++i) f(i) = s(i) > 0.0 ? s(i) / (s(i) * s(i) + lam * lam) : 0.0;
    Jp = svd.matrixV() * f.asDiagonal() * svd.matrixU().transpose();
  }
  if (manipulability) *manipulability = w;
  if (lambda) *lambda = lam;
  return Jp;
}

TaskSpaceTerms task_space_terms(const ArmModel& arm, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd, const DlsOptions& options) {
  const char* who = "task_space_terms";
  check_arm3(arm, who);
  check_options(options, who);
  check_vec(q, 3, who, "q");
  check_vec(qd, 3, who, "qd");
  TaskSpaceTerms t;
  const ArmKinematics k = arm_kinematics(arm, q);
  t.J = k.J_eb;
  t.J_dot = J_eb_dot(arm, q, qd);
  t.p_e = k.p_e;
  t.pd_e = t.J * qd;
  t.J_sharp = dls3(t.J, options, t.manipulability, t.lambda);
  t.M = M_m(arm, q);
  t.M.diagonal() += armature_diag(arm);
  const Eigen::Matrix3d C = C_m(arm, q, qd);
  t.M_e = t.J_sharp.transpose() * t.M * t.J_sharp;
  t.M_e = 0.5 * (t.M_e + t.M_e.transpose());  // symmetric by construction; remove round-off
  t.C_e = t.J_sharp.transpose() * (C - t.M * t.J_sharp * t.J_dot) * t.J_sharp;
  return t;
}

Eigen::VectorXd impedance_torque(const ArmModel& arm, const ImpedanceGains& gains,
                                 const DlsOptions& options, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& qd, const Eigen::Vector3d& g_b,
                                 const Eigen::Vector3d& p_d, const Eigen::Vector3d& pd_d,
                                 const Eigen::Vector3d& pdd_d) {
  const char* who = "impedance_torque";
  check_arm3(arm, who);
  check_options(options, who);
  check_impedance_gains(gains, who);
  check_vec(q, 3, who, "q");
  check_vec(qd, 3, who, "qd");
  check_vec(g_b, 3, who, "g_b");
  check_vec(p_d, 3, who, "p_d");
  check_vec(pd_d, 3, who, "pd_d");
  check_vec(pdd_d, 3, who, "pdd_d");

  check_links(arm, who);

  // Frames, J_eb (eq. (7)) and its derivative (arm_kinematics.h), allocation-free.
  const Eigen::Vector3d q3 = q, qd3 = qd;
  Frames T;
  frames3(arm, q3, T);
  const Eigen::Vector3d p_e = T[3].translation();
  std::array<Eigen::Vector3d, 4> w, o_dot;  // body-relative rate and origin velocity of Sigma_j
  w[0].setZero();
  o_dot[0].setZero();
  for (std::size_t j = 1; j <= 3; ++j) {
    w[j] = w[j - 1] + T[j - 1].linear().col(2) * qd3(static_cast<Eigen::Index>(j - 1));
    o_dot[j] = o_dot[j - 1] + w[j].cross(T[j].translation() - T[j - 1].translation());
  }
  const Eigen::Vector3d& pd_e = o_dot[3];
  Eigen::Matrix3d J, Jd;
  for (std::size_t j = 0; j < 3; ++j) {
    const Eigen::Vector3d z = T[j].linear().col(2), r = p_e - T[j].translation();
    const auto c = static_cast<Eigen::Index>(j);
    J.col(c) = z.cross(r);
    Jd.col(c) = w[j].cross(z).cross(r) + z.cross(pd_e - o_dot[j]);
  }
  double manip = 0.0, lambda = 0.0;
  const Eigen::Matrix3d Js = dls3(J, options, manip, lambda);

  // Joint velocity and acceleration that realise the reference: x = J^# pd_d, and
  // a = J^# (pdd_d - Jdot x) from pdd = J qdd + Jdot qd.
  const Eigen::Vector3d x = Js * pd_d;
  const Eigen::Vector3d a = Js * (pdd_d - Jd * x);

  // M_m a + C_m(qd) x + g_m by polarisation of the velocity-product torque (see the header).
  const LinkTerms L = link_terms(arm, T);
  Eigen::Vector3d tau = rne_at_rest(arm, L, 0.5 * (qd3 + x), a, g_b) -
                        rne_at_rest(arm, L, 0.5 * (qd3 - x), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  tau += armature_diag(arm).cwiseProduct(a);

  // The impedance itself, through J^T: bounded at every pose.
  tau += J.transpose() * (gains.K_D * (pd_d - pd_e) + gains.K_P * (p_d - p_e));
  return tau;
}

ImpedanceController::ImpedanceController(ArmModel arm, ImpedanceGains gains, double gravity,
                                         DlsOptions dls)
    : arm_(std::move(arm)), gains_(gains), gravity_(gravity), dls_(dls), q_(3), qd_(3) {
  const char* who = "ImpedanceController";
  check_arm3(arm_, who);
  check_impedance_gains(gains_, who);
  check_options(dls_, who);
  if (!(std::isfinite(gravity_) && gravity_ >= 0.0))
    throw std::invalid_argument(fmt::format("{}: gravity must be finite and >= 0, got {}", who, gravity_));
}

std::array<double, kMaxArmDof> ImpedanceController::update(const Sensors& s, const ArmReference& r) {
  for (int i = 0; i < 3; ++i) {
    q_(i) = s.q[static_cast<std::size_t>(i)];
    qd_(i) = s.qd[static_cast<std::size_t>(i)];
  }
  if (!s.Phi.allFinite())
    throw std::invalid_argument(fmt::format("ImpedanceController: Phi is not finite: [{}, {}, {}]",
                                            s.Phi.x(), s.Phi.y(), s.Phi.z()));
  const Eigen::Vector3d g_b = R_nb(s.Phi).transpose() * Eigen::Vector3d(0.0, 0.0, gravity_);
  // impedance_torque names any non-finite q, qd or reference.
  const Eigen::VectorXd tau =
      impedance_torque(arm_, gains_, dls_, q_, qd_, g_b, r.p_e_d, r.pd_e_d, r.pdd_e_d);
  std::array<double, kMaxArmDof> out{};
  for (int i = 0; i < 3; ++i) {
    const ArmLink& L = arm_.links[static_cast<std::size_t>(i)];
    const double beyond = q_(i) > L.q_max ? q_(i) - L.q_max : (q_(i) < L.q_min ? q_(i) - L.q_min : 0.0);
    out[static_cast<std::size_t>(i)] = tau(i) - kStopStiffness * beyond;
  }
  return out;
}

}  // namespace amcgen
