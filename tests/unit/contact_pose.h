#pragma once
// The shipped spec and the wall-contact pose of design/scenarios/contact.yaml, shared by the
// contact-model and impedance-tuning tests (synthesis/).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "amcgen/control/planner.h"
#include "amcgen/model/spec.h"

namespace amcgen::test {

inline const Spec& spec() {
  static const Spec s =
      load_spec(std::string(AMCGEN_SOURCE_DIR) + "/design/specs/ducted_fan_am.yaml");
  return s;
}

// design/scenarios/contact.yaml: the end effector at ^b p = [0, 0.26, 0.2] m, reached from
// q0 = [0, 90, 0] deg.
inline const Eigen::VectorXd& q_contact() {
  static const Eigen::VectorXd q = [] {
    const IkResult ik =
        inverse_kinematics(spec().arm, Eigen::Vector3d(0.0, 0.26, 0.2), {0.0, 90.0 * M_PI / 180.0, 0.0});
    EXPECT_TRUE(ik.reachable) << ik.why;
    Eigen::VectorXd v(spec().arm.dof());
    for (int i = 0; i < spec().arm.dof(); ++i) v(i) = ik.q[i];
    return v;
  }();
  return q;
}

}  // namespace amcgen::test
