#pragma once
// design.json's record of what the flight code needs besides the designed gains: the arm of the spec
// (Table 2, SI units and radians), the impedance law's fixed parameters (the damped inverse and the
// servos' virtual stops, control/impedance.h), the joint PID's gains (control/joint_pid.h) and gravity.
// With them the code generator reads design.json alone, never the spec.
#include <nlohmann/json.hpp>

#include "amcgen/model/spec.h"

namespace amcgen {

/// {"arm": {base_rotation_z, base_offset, links: [{a, alpha, d, theta_offset, q_min, q_max, mass, com,
/// inertia, tau_max, qd_max, qdd_max, armature}]}, "impedance_law": {dls_w0, dls_lambda_max,
/// stop_stiffness}, "joint_pid": {K_p, K_i, K_d}, "frames": {gravity}}.
nlohmann::json flight_parameters_json(const Spec& spec);

}  // namespace amcgen
