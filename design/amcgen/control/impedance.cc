#include "amcgen/control/impedance.h"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "amcgen/control/kinematics.h"
#include "amcgen/control/messages.h"
#include "amcgen/control/newton_euler.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {


[[noreturn]] void fail(const char* who, const std::string& what) { throw std::invalid_argument(std::string(who) + ": " + what); }

void check_spd(const Eigen::Matrix3d& K, const char* who, const char* name) {
  const std::string n = name;
  if (!K.allFinite()) fail(who, n + " is not finite: " + to_text(K));
  const double asym = (K - K.transpose()).cwiseAbs().maxCoeff();
  // A gain typed or computed as symmetric differs from its transpose by round-off at most.
  if (asym > 16.0 * kEps * K.cwiseAbs().maxCoeff())
    fail(who, n + " is not symmetric (max |K - K^T| = " + to_text(asym) + "): " + to_text(K));
  const Eigen::LLT<Eigen::Matrix3d> llt(0.5 * (K + K.transpose()));
  if (llt.info() != Eigen::Success)
    fail(who, n + " is not positive definite (eigenvalues " +
                  to_text(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(0.5 * (K + K.transpose()), Eigen::EigenvaluesOnly)
                              .eigenvalues()) +
                  "): " + to_text(K));
}

void check_arm3(const ArmModel& arm, const char* who) {
  if (arm.dof() != 3)
    fail(who, "the impedance law of eq. (38) inverts J_eb (3 x dof) and needs a 3-DOF arm, got " +
                  std::to_string(arm.dof()) + " joints");
}

template <class V>
void check_vec(const Eigen::MatrixBase<V>& v, Eigen::Index n, const char* who, const char* name) {
  if (v.size() != n)
    fail(who, std::string(name) + " has " + std::to_string(v.size()) + " entries, expected " + std::to_string(n));
  if (!v.allFinite()) fail(who, std::string(name) + " is not finite: " + to_text(v));
}

// lambda of the Nakamura-Hanafusa schedule: lambda^2 = lambda_max^2 (1 - (w/w0)^2) below w0.
double damping(double w, const DlsOptions& o) {
  if (w >= o.w0) return 0.0;
  const double r = w / o.w0;
  return o.lambda_max * std::sqrt(1.0 - r * r);
}

Eigen::Vector3d armature_diag(const ArmModel& arm) {
  return Eigen::Vector3d(arm.links[0].armature, arm.links[1].armature, arm.links[2].armature);
}

// rne's link checks, done here because the law runs its own recursion.
void check_links(const ArmModel& arm, const char* who) {
  for (std::size_t i = 0; i < arm.links.size(); ++i) {
    const ArmLink& L = arm.links[i];
    if (!(std::isfinite(L.mass) && L.mass >= 0.0) || !L.com.allFinite() || !L.inertia.allFinite() ||
        !(std::isfinite(L.armature) && L.armature >= 0.0))
      fail(who, "link " + std::to_string(i + 1) + " has a bad mass " + to_text(L.mass) + ", armature " +
                    to_text(L.armature) + " or a non-finite com or inertia");
  }
}

// Fixed-capacity 3 x 3 with a run-time size: Eigen's fixed 3 x 3 JacobiSVD trips a false
// maybe-uninitialized warning in g++ 12 at -O2, and the run-time-size code is the one the design
// library's dynamic-size SVD ran, so the damped inverse keeps its bits.
using Matrix3Cap = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;

}  // namespace

void check_impedance_gains(const ImpedanceGains& gains, const char* who) {
  check_spd(gains.K_P, who, "K_P");
  check_spd(gains.K_D, who, "K_D");
}

void check_dls_options(const DlsOptions& o, const char* who) {
  if (!(std::isfinite(o.w0) && o.w0 > 0.0) || !(std::isfinite(o.lambda_max) && o.lambda_max > 0.0))
    fail(who, "DlsOptions need positive finite w0 and lambda_max, got w0 = " + to_text(o.w0) +
                  ", lambda_max = " + to_text(o.lambda_max));
}

// Undamped (w = |det J| >= w0) it is J^-1 by cofactors, accurate to O(eps cond(J)) there since
// cond(J) <= s1^2 s2 / w0 stays moderate (~30 for the paper's arm); damped, J^# = V diag(s / (s^2 +
// lambda^2)) U^T from the SVD.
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
  const Eigen::JacobiSVD<Matrix3Cap> svd(Matrix3Cap(J), Eigen::ComputeFullU | Eigen::ComputeFullV);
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

Eigen::MatrixXd dls_inverse(const Eigen::Matrix3Xd& J, const DlsOptions& options, double* manipulability,
                            double* lambda) {
  check_dls_options(options, "dls_inverse");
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

TaskSpaceTerms task_space_terms(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                const DlsOptions& options) {
  const char* who = "task_space_terms";
  check_arm3(arm, who);
  check_dls_options(options, who);
  check_vec(q, 3, who, "q");
  check_vec(qd, 3, who, "qd");
  check_links(arm, who);
  TaskSpaceTerms t;
  ArmPoint k;
  arm_point(arm, JointVector(q), JointVector(qd), k);
  t.J = k.J;
  t.J_dot = k.J_dot;
  t.p_e = k.p_e;
  t.pd_e = t.J * qd;
  t.J_sharp = dls3(t.J, options, t.manipulability, t.lambda);
  LinkTerms L;
  link_terms(arm, k.T, 3, L);
  const JointVector zero = JointVector::Zero(3), qd3 = qd;
  const Eigen::Vector3d g0 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C;
  for (int i = 0; i < 3; ++i) {
    const JointVector e = JointVector::Unit(3, i);
    t.M.col(i) = rne_at_rest(arm, L, zero, e, g0);
    C.col(i) = rne_at_rest(arm, L, 0.5 * (qd3 + e), zero, g0) - rne_at_rest(arm, L, 0.5 * (qd3 - e), zero, g0);
  }
  // Symmetric by construction; remove round-off (through a copy: M = (M + M^T) / 2 in place would alias).
  const Eigen::Matrix3d M = t.M;
  t.M = 0.5 * (M + M.transpose());
  t.M.diagonal() += armature_diag(arm);
  const Eigen::Matrix3d M_e = t.J_sharp.transpose() * t.M * t.J_sharp;
  t.M_e = 0.5 * (M_e + M_e.transpose());
  t.C_e = t.J_sharp.transpose() * (C - t.M * t.J_sharp * t.J_dot) * t.J_sharp;
  return t;
}

Eigen::Vector3d impedance_torque_core(const ArmModel& arm, const ImpedanceGains& gains, const DlsOptions& options,
                                      const Eigen::Vector3d& q, const Eigen::Vector3d& qd, const Eigen::Vector3d& g_b,
                                      const Eigen::Vector3d& p_d, const Eigen::Vector3d& pd_d,
                                      const Eigen::Vector3d& pdd_d, double* lambda_out) {
  // Frames, J_eb (eq. (7)) and its derivative (kinematics.h), allocation-free.
  ArmPoint k;
  arm_point(arm, JointVector(q), JointVector(qd), k);
  const Eigen::Vector3d& p_e = k.p_e;
  const Eigen::Vector3d& pd_e = k.pd_e;
  const Eigen::Matrix3d J = k.J, Jd = k.J_dot;
  double manip = 0.0, lambda = 0.0;
  const Eigen::Matrix3d Js = dls3(J, options, manip, lambda);
  if (lambda_out) *lambda_out = lambda;

  // Joint velocity and acceleration that realise the reference: x = J^# pd_d, and
  // a = J^# (pdd_d - Jdot x) from pdd = J qdd + Jdot qd.
  const Eigen::Vector3d x = Js * pd_d;
  const Eigen::Vector3d a = Js * (pdd_d - Jd * x);

  // M_m a + C_m(qd) x + g_m by polarisation of the velocity-product torque (see the header).
  LinkTerms L;
  link_terms(arm, k.T, 3, L);
  Eigen::Vector3d tau = rne_at_rest(arm, L, JointVector(0.5 * (qd + x)), JointVector(a), g_b) -
                        rne_at_rest(arm, L, JointVector(0.5 * (qd - x)), JointVector::Zero(3), Eigen::Vector3d::Zero());
  tau += armature_diag(arm).cwiseProduct(a);

  // The impedance itself, through J^T: bounded at every pose.
  tau += J.transpose() * (gains.K_D * (pd_d - pd_e) + gains.K_P * (p_d - p_e));
  return tau;
}

Eigen::Vector3d impedance_torque(const ArmModel& arm, const ImpedanceGains& gains, const DlsOptions& options,
                                 const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::Vector3d& g_b,
                                 const Eigen::Vector3d& p_d, const Eigen::Vector3d& pd_d,
                                 const Eigen::Vector3d& pdd_d) {
  const char* who = "impedance_torque";
  check_arm3(arm, who);
  check_dls_options(options, who);
  check_impedance_gains(gains, who);
  check_vec(q, 3, who, "q");
  check_vec(qd, 3, who, "qd");
  check_vec(g_b, 3, who, "g_b");
  check_vec(p_d, 3, who, "p_d");
  check_vec(pd_d, 3, who, "pd_d");
  check_vec(pdd_d, 3, who, "pdd_d");
  check_links(arm, who);
  return impedance_torque_core(arm, gains, options, q, qd, g_b, p_d, pd_d, pdd_d);
}

ImpedanceController::ImpedanceController(ArmModel arm, ImpedanceGains gains, double gravity, DlsOptions dls)
    : arm_(std::move(arm)), gains_(gains), gravity_(gravity), dls_(dls) {
  const char* who = "ImpedanceController";
  check_arm3(arm_, who);
  check_impedance_gains(gains_, who);
  check_dls_options(dls_, who);
  check_links(arm_, who);
  if (!(std::isfinite(gravity_) && gravity_ >= 0.0)) fail(who, "gravity must be finite and >= 0, got " + to_text(gravity_));
}

std::array<double, kMaxArmDof> ImpedanceController::update(const Sensors& s, const ArmReference& r) {
  const Eigen::Vector3d q(s.q[0], s.q[1], s.q[2]), qd(s.qd[0], s.qd[1], s.qd[2]);
  const Eigen::Vector3d g_b = rotation_nb(s.Phi).transpose() * Eigen::Vector3d(0.0, 0.0, gravity_);
  double lambda = 0.0;
  const Eigen::Vector3d tau =
      impedance_torque_core(arm_, gains_, dls_, q, qd, g_b, r.p_e_d, r.pd_e_d, r.pdd_e_d, &lambda);
  status_ = lambda > 0.0 ? kStatusArmDamped : 0u;
  std::array<double, kMaxArmDof> out{};
  for (int i = 0; i < 3; ++i) {
    const ArmLink& L = arm_.links[static_cast<std::size_t>(i)];
    const double beyond = q(i) > L.q_max ? q(i) - L.q_max : (q(i) < L.q_min ? q(i) - L.q_min : 0.0);
    out[static_cast<std::size_t>(i)] = tau(i) - kStopStiffness * beyond;
  }
  return out;
}

}  // namespace amcgen
