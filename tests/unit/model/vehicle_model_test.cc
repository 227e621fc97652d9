#include "amcgen/model/vehicle_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "amcgen/model/multibody.h"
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

Spec with_reading(HoverReading r) {
  Spec s = spec();
  s.hover_model.identified_on = r;
  return s;
}

// The paper's initial pose q0 = [0, 90, 0] deg of every scenario.
std::array<double, kMaxArmDof> q0() { return {0.0, 0.5 * M_PI, 0.0}; }

MultibodyState state_at(const Vec9& eta) {
  MultibodyState x;
  x.v_b = eta.segment<3>(0);
  x.w_b = eta.segment<3>(3);
  x.att = Eigen::AngleAxisd(eta(8), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(eta(7), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(eta(6), Eigen::Vector3d::UnitX());
  x.q = q0();
  return x;
}

// [v_b'; omega_b'] of the multibody plant (Featherstone's ABA, multibody.h) with the aerodynamic wrench of
// vehicle_wrench and the arm held at q0: the joint torques that make qdd = 0, found exactly because qdd is
// affine in tau (one ABA per joint plus one).
Eigen::Matrix<double, 6, 1> locked_arm_acceleration(const MultibodyModel& body, const VehicleModel& m, const Vec9& eta,
                                                    const Eigen::Vector4d& u) {
  const MultibodyState x = state_at(eta);
  MultibodyInput in;
  const Wrench W = vehicle_wrench(m, x.v_b, x.w_b, eta.segment<3>(6), u);
  in.F_b = W.F;
  in.M_b = W.M;
  const int n = body.dof;
  auto qdd = [&](const MultibodyInput& i) {
    const MultibodyAccel a = forward_dynamics(body, x, i);
    Eigen::VectorXd out(n);
    for (int k = 0; k < n; ++k) out(k) = a.qdd[static_cast<std::size_t>(k)];
    return out;
  };
  const Eigen::VectorXd qdd0 = qdd(in);
  Eigen::MatrixXd H(n, n);
  for (int k = 0; k < n; ++k) {
    MultibodyInput ik = in;
    ik.tau[static_cast<std::size_t>(k)] = 1.0;
    H.col(k) = qdd(ik) - qdd0;
  }
  const Eigen::VectorXd tau = H.partialPivLu().solve(-qdd0);
  for (int k = 0; k < n; ++k) in.tau[static_cast<std::size_t>(k)] = tau(k);
  const MultibodyAccel a = forward_dynamics(body, x, in);
  Eigen::Matrix<double, 6, 1> out;
  out << a.v_b_dot, a.w_b_dot;
  return out;
}

// The platform reading: the arm at rest at a level attitude presses on the platform with its weight
// (f_arm = m_arm g e_z) and, at the paper's initial pose, no moment: that is the trim the model is about.
TEST(VehicleModel, PlatformReadingTrimIsAnEquilibrium) {
  const Spec s = with_reading(HoverReading::platform);
  const MultibodyModel body = make_multibody(s.vehicle.m_b, s.vehicle.I_b, s.arm, s.frames.gravity);
  const VehicleModel m = make_vehicle_model(s, body, q0());
  const Vec9 d = platform_derivative(m, Vec9::Zero(), Eigen::Vector4d::Zero(),
                                     Eigen::Vector3d(0, 0, arm_mass(s) * m.g), Eigen::Vector3d::Zero());
  EXPECT_LE(d.norm(), 1e-13);
}

// Issue contract: with the platform reading a finite-difference linearisation of the platform alone at
// hover matches eq. (5) to 1e-6. Central differences with h = 1e-5 have truncation error h^2/6 |f'''| ~
// 1e-9 (|f'''| is O(g) from the trigonometric terms) and round-off ~ eps |f| / h ~ 1e-10, far inside 1e-6.
TEST(VehicleModel, PlatformReadingLinearisesThePlatformToTheIdentifiedModel) {
  const Spec s = with_reading(HoverReading::platform);
  const MultibodyModel body = make_multibody(s.vehicle.m_b, s.vehicle.I_b, s.arm, s.frames.gravity);
  const VehicleModel m = make_vehicle_model(s, body, q0());
  const Eigen::Vector3d f_trim(0, 0, arm_mass(s) * m.g);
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

// The vehicle reading: the coupled plant (platform and arm, the arm held at q0) at rest is in equilibrium.
TEST(VehicleModel, VehicleReadingTrimIsAnEquilibriumOfTheCoupledPlant) {
  const Spec s = with_reading(HoverReading::vehicle);
  const MultibodyModel body = make_multibody(s.vehicle.m_b, s.vehicle.I_b, s.arm, s.frames.gravity);
  const VehicleModel m = make_vehicle_model(s, body, q0());
  EXPECT_LE(locked_arm_acceleration(body, m, Vec9::Zero(), Eigen::Vector4d::Zero()).norm(), 1e-12);
}

// Issue contract: with the vehicle reading, linearising the coupled multibody plant (ABA over platform and
// arm, the arm held at q0) at hover recovers A_b and B_b to 1e-6 (tolerance as above): the identified
// accelerations are the whole vehicle's. The Euler-angle rows are eq. (1), checked above.
TEST(VehicleModel, VehicleReadingLinearisesTheCoupledPlantToTheIdentifiedModel) {
  const Spec s = with_reading(HoverReading::vehicle);
  const MultibodyModel body = make_multibody(s.vehicle.m_b, s.vehicle.I_b, s.arm, s.frames.gravity);
  const VehicleModel m = make_vehicle_model(s, body, q0());
  const double h = 1e-5;
  Eigen::Matrix<double, 6, 9> A;
  Eigen::Matrix<double, 6, 4> B;
  const Eigen::Vector4d u0 = Eigen::Vector4d::Zero();
  for (int j = 0; j < 9; ++j) {
    Vec9 e = Vec9::Zero();
    e(j) = h;
    A.col(j) = (locked_arm_acceleration(body, m, e, u0) - locked_arm_acceleration(body, m, -e, u0)) / (2 * h);
  }
  for (int j = 0; j < 4; ++j) {
    Eigen::Vector4d e = Eigen::Vector4d::Zero();
    e(j) = h;
    B.col(j) = (locked_arm_acceleration(body, m, Vec9::Zero(), e) - locked_arm_acceleration(body, m, Vec9::Zero(), -e)) /
               (2 * h);
  }
  EXPECT_LE((A - s.hover_model.A.topRows(6)).cwiseAbs().maxCoeff(), 1e-6) << "A =\n" << A;
  EXPECT_LE((B - s.hover_model.B.topRows(6)).cwiseAbs().maxCoeff(), 1e-6) << "B =\n" << B;
  // The platform alone pushed by the same wrench does not: the reading is more than a relabelling.
  const Vec9 d = platform_derivative(m, Vec9::Zero(), Eigen::Vector4d(0, 1, 0, 0),
                                     Eigen::Vector3d(0, 0, arm_mass(s) * m.g), Eigen::Vector3d::Zero());
  EXPECT_GT(std::abs(d(3) - s.hover_model.B(3, 1)), 0.1 * std::abs(s.hover_model.B(3, 1)));
}

// The body of the vehicle reading is the platform plus the arm at q0, parallel-axis terms included: its
// mass is m_total, its centre of mass lies below the origin, its roll inertia exceeds the platform's.
TEST(VehicleModel, VehicleReadingBodyIsTheWholeVehicleAtQ0) {
  const Spec s = with_reading(HoverReading::vehicle);
  const MultibodyModel body = make_multibody(s.vehicle.m_b, s.vehicle.I_b, s.arm, s.frames.gravity);
  const VehicleModel m = make_vehicle_model(s, body, q0());
  EXPECT_NEAR(m.m_id, s.vehicle.m_total, 1e-12 * s.vehicle.m_total);
  EXPECT_GT(m.c_id.z(), 0.0);
  EXPECT_GT(m.M_id(0, 0), s.vehicle.I_b(0, 0));
  EXPECT_EQ(make_vehicle_model(with_reading(HoverReading::platform), body, q0()).m_id, s.vehicle.m_b);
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
