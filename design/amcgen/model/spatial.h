#pragma once
// Spatial algebra shared by the arm's dynamics (arm_dynamics.cc) and the multibody plant
// (multibody.cc): R. Featherstone, "Rigid Body Dynamics Algorithms", Springer 2008, Ch. 2.
#include <Eigen/Dense>

namespace amcgen {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// The cross-product matrix: skew(v) w = v x w.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

/// Spatial inertia about a frame's origin of a body with mass m, centre of mass c and rotational
/// inertia Ic about c (all in that frame): [[Ic + m cx cx^T, m cx], [m cx^T, m I]] (Featherstone eq. 2.63).
inline Matrix6d spatial_inertia(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& Ic) {
  const Eigen::Matrix3d C = skew(c);
  Matrix6d I;
  I.topLeftCorner<3, 3>() = Ic + m * C * C.transpose();
  I.topRightCorner<3, 3>() = m * C;
  I.bottomLeftCorner<3, 3>() = m * C.transpose();
  I.bottomRightCorner<3, 3>() = m * Eigen::Matrix3d::Identity();
  return I;
}

}  // namespace amcgen
