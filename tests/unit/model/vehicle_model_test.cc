#include "amcgen/model/vehicle_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "amcgen/model/spec.h"

namespace amcgen {
namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;

const Spec& spec() {
  static const Spec s = load_spec(std::string(AMCGEN_SOURCE_DIR) + "/design/specs/ducted_fan_am.yaml");
  return s;
}

double arm_mass(const Spec& s) {
  double m = 0.0;
  for (const auto& L : s.arm.links) m += L.mass;
  return m;
}

// The arm at rest at a level attitude presses on the platform with its weight (f_arm = m_arm g e_z)
// and, at the paper's initial pose, no moment: that is the trim the hover model is identified about.
TEST(VehicleModel, TrimIsAnEquilibrium) {
  const Spec& s = spec();
  const double m_arm = arm_mass(s);
  const VehicleModel m = make_vehicle_model(s, s.vehicle.m_b + m_arm);
  const Vec9 d = platform_derivative(m, Vec9::Zero(), Eigen::Vector4d::Zero(),
                                     Eigen::Vector3d(0, 0, m_arm * m.g), Eigen::Vector3d::Zero());
  EXPECT_LE(d.norm(), 1e-13);
}

// Issue contract: a finite-difference linearisation of the nonlinear model at hover matches eq. (5)
// to 1e-6. Central differences with h = 1e-5 have truncation error h^2/6 |f'''| ~ 1e-9 (|f'''| is
// O(g) from the trigonometric terms) and round-off ~ eps |f| / h ~ 1e-10, far inside 1e-6.
TEST(VehicleModel, LinearisationReproducesTheIdentifiedModel) {
  const Spec& s = spec();
  const double m_arm = arm_mass(s);
  const VehicleModel m = make_vehicle_model(s, s.vehicle.m_b + m_arm);
  const Eigen::Vector3d f_trim(0, 0, m_arm * m.g);
  const double h = 1e-5;
  Eigen::Matrix<double, 9, 9> A;
  Eigen::Matrix<double, 9, 4> B;
  for (int j = 0; j < 9; ++j) {
    Vec9 e = Vec9::Zero();
    e(j) = h;
    A.col(j) = (platform_derivative(m, e, Eigen::Vector4d::Zero(), f_trim, Eigen::Vector3d::Zero()) -
                platform_derivative(m, -e, Eigen::Vector4d::Zero(), f_trim, Eigen::Vector3d::Zero())) / (2 * h);
  }
  for (int j = 0; j < 4; ++j) {
    Eigen::Vector4d e = Eigen::Vector4d::Zero();
    e(j) = h;
    B.col(j) = (platform_derivative(m, Vec9::Zero(), e, f_trim, Eigen::Vector3d::Zero()) -
                platform_derivative(m, Vec9::Zero(), -e, f_trim, Eigen::Vector3d::Zero())) / (2 * h);
  }
  EXPECT_LE((A - s.hover_model.A).cwiseAbs().maxCoeff(), 1e-6) << "A =\n" << A;
  EXPECT_LE((B - s.hover_model.B).cwiseAbs().maxCoeff(), 1e-6) << "B =\n" << B;
}

TEST(VehicleModel, EulerRoundTrip) {
  for (double phi : {-1.0, 0.0, 0.4})
    for (double theta : {-1.2, 0.1, 1.3})
      for (double psi : {-3.0, 0.0, 2.5}) {
        const Eigen::Matrix3d R = (Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitX())).toRotationMatrix();
        const Eigen::Vector3d e = euler_from_rotation(R);
        // asin near |theta| = 1.3 amplifies round-off by 1/cos(theta) ~ 4: 64 eps is ample.
        EXPECT_NEAR(e(0), phi, 64 * 2.2e-16);
        EXPECT_NEAR(e(1), theta, 64 * 2.2e-16);
        EXPECT_NEAR(e(2), psi, 64 * 2.2e-16);
      }
}

}  // namespace
}  // namespace amcgen
