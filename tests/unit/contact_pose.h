#pragma once
// The shipped spec and the wall-contact pose of design/scenarios/contact.yaml, shared by the
// contact-model and impedance-tuning tests (synthesis/).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "amcgen/control/planner.h"
#include "amcgen/model/spec.h"
#include "default_spec.h"

namespace amcgen::test {

// The wall-contact point of the contact scenario, ^b p = [0, 0.155, 0.2] m (the spec's
// impedance.contact_b, design/scenarios/contact.yaml's end_effector.target_b), reached from
// q0 = [0, 90, 0] deg.
inline const Eigen::VectorXd& q_contact() {
  static const Eigen::VectorXd q = [] {
    const IkResult ik =
        inverse_kinematics(spec().arm, spec().impedance.contact_b, {0.0, 90.0 * M_PI / 180.0, 0.0});
    EXPECT_TRUE(ik.reachable) << ik.why;
    Eigen::VectorXd v(spec().arm.dof());
    for (int i = 0; i < spec().arm.dof(); ++i) v(i) = ik.q[i];
    return v;
  }();
  return q;
}

// The README's "Impedance gains" table at this pose (`amcgen design`, default spec), one row per
// body axis x, y, z, as printed: each value is checked to half a unit of its last printed digit.
// README: q = [0, 90.8, -101.6] deg.
struct ReadmeImpedanceRow {
  double K_P, K_D, m_e, settling_s, F_peak_N, zeta_contact, torque_percent, rho_contact;
};
inline constexpr double kReadmeQContactDeg[3] = {0.0, 90.8, -101.6};
inline constexpr ReadmeImpedanceRow kReadmePaper[3] = {{100, 85, 0.274, 3.39, 2.56, 0.808, 10, 0.613},
                                                       {100, 85, 0.650, 3.37, 4.75, 0.525, 20, 0.824},
                                                       {100, 85, 0.230, 3.39, 2.24, 0.883, 15, 0.675}};
inline constexpr ReadmeImpedanceRow kReadmeTuned[3] = {{204.8, 74.0, 0.274, 1.43, 3.31, 0.700, 12, 0.594},
                                                       {204.8, 114.0, 0.650, 2.20, 4.51, 0.700, 19, 0.755},
                                                       {204.8, 67.8, 0.230, 1.31, 3.13, 0.700, 18, 0.546}};

// Half a unit of the last digit printed (1e-12 relative on top for the binary representation).
inline void expect_printed(double value, double printed, double unit, const char* what) {
  EXPECT_NEAR(value, printed, 0.5 * unit + 1e-12 * std::abs(printed)) << what;
}

}  // namespace amcgen::test
