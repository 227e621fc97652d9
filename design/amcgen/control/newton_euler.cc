#include "amcgen/control/newton_euler.h"

namespace amcgen {

void link_terms(const ArmModel& arm, const ArmFrames& T, int dof, LinkTerms& L) {
  L.dof = dof;
  for (std::size_t k = 0; k < static_cast<std::size_t>(dof); ++k) {
    const Eigen::Matrix3d& R = T[k + 1].linear();
    L.z[k] = T[k].linear().col(2);
    L.r[k] = T[k + 1].translation() - T[k].translation();
    L.rc[k] = R * arm.links[k].com;
    L.A[k] = R * arm.links[k].inertia * R.transpose();
  }
}

JointVector rne_at_rest(const ArmModel& arm, const LinkTerms& L, const JointVector& v, const JointVector& acc,
                        const Eigen::Vector3d& g_b) {
  const auto n = static_cast<std::size_t>(L.dof);
  std::array<Eigen::Vector3d, kMaxArmDof> F, Mo;
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), w_dot = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = -g_b;  // gravity as an upward acceleration of the base
  for (std::size_t k = 0; k < n; ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    w_dot += acc(i) * L.z[k] + v(i) * w.cross(L.z[k]);
    w += v(i) * L.z[k];
    a += w_dot.cross(L.r[k]) + w.cross(w.cross(L.r[k]));
    F[k] = arm.links[k].mass * (a + w_dot.cross(L.rc[k]) + w.cross(w.cross(L.rc[k])));
    Mo[k] = L.A[k] * w_dot + w.cross(L.A[k] * w);
  }
  JointVector tau(L.dof);
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), nm = Eigen::Vector3d::Zero();
  for (auto i = static_cast<Eigen::Index>(n) - 1; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    nm = Mo[k] + (L.r[k] + L.rc[k]).cross(F[k]) + nm + L.r[k].cross(f);
    f += F[k];
    tau(i) = L.z[k].dot(nm);
  }
  return tau;
}

}  // namespace amcgen
