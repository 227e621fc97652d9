#include "amcgen/synthesis/flight_parameters.h"

#include "amcgen/control/impedance.h"
#include "amcgen/control/joint_pid.h"
#include "amcgen/model/json_eigen.h"

namespace amcgen {

nlohmann::json flight_parameters_json(const Spec& spec) {
  nlohmann::json links = nlohmann::json::array();
  for (const ArmLink& L : spec.arm.links)
    links.push_back({{"a", L.a},
                     {"alpha", L.alpha},
                     {"d", L.d},
                     {"theta_offset", L.theta_offset},
                     {"q_min", L.q_min},
                     {"q_max", L.q_max},
                     {"mass", L.mass},
                     {"com", to_json_vector(L.com)},
                     {"inertia", to_json(Eigen::MatrixXd(L.inertia))},
                     {"tau_max", L.tau_max},
                     {"qd_max", L.qd_max},
                     {"qdd_max", L.qdd_max},
                     {"armature", L.armature}});
  const DlsOptions dls;
  const JointPidGains pid = default_joint_pid_gains(spec.arm.dof());
  auto first = [&](const std::array<double, kMaxArmDof>& a) {
    nlohmann::json v = nlohmann::json::array();
    for (int i = 0; i < spec.arm.dof(); ++i) v.push_back(a[static_cast<std::size_t>(i)]);
    return v;
  };
  return {{"arm",
           {{"base_rotation_z", spec.arm.base_rotation_z},
            {"base_offset", to_json_vector(spec.arm.base_offset)},
            {"links", links}}},
          {"impedance_law",
           {{"dls_w0", dls.w0}, {"dls_lambda_max", dls.lambda_max}, {"stop_stiffness", ImpedanceController::kStopStiffness}}},
          {"joint_pid", {{"K_p", first(pid.K_p)}, {"K_i", first(pid.K_i)}, {"K_d", first(pid.K_d)}}},
          {"frames", {{"gravity", spec.frames.gravity}}}};
}

}  // namespace amcgen
