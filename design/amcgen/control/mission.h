#pragma once
// The mission the motion planner flies (planner.h), as plain data: the trajectories of the paper's
// scenarios (Sections 3.4 and 4), with everything precomputed that does not depend on time.
// sim/scenario.h builds one from a scenario file (planner_config).
#include <Eigen/Dense>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "amcgen/control/controllers.h"
#include "amcgen/model/arm_model.h"

namespace amcgen {

enum class JointMotion { hold, eq42, random };

/// A piecewise-constant platform reference: from t on, p (earth frame) and heading psi.
struct PlatformStep {
  double t = 0.0;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  double psi = 0.0;
};

/// A rest-to-rest cubic from start_b to target_b over [t_start, t_start + t_ramp].
struct EndEffectorRamp {
  Eigen::Vector3d start_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_b = Eigen::Vector3d::Zero();
  double t_start = 0.0;
  double t_ramp = 1.0;
};

struct Approach {
  Eigen::Vector3d target_n = Eigen::Vector3d::Zero();  ///< end-effector target p_{e,d}, earth frame
  double distance = 0.2;  ///< the platform stops when the hanging end effector is this far short of the target (along y_b)
  double arm_height_b = 0.2;  ///< z_b of the extended end effector: the arm's working pose below the body (m)
};

/// One joint's seeded random motion, q(t) = centre + sum_m c_m sin(omega_m t + phase_m).
struct JointSinusoids {
  double centre = 0.0;                    ///< rad
  std::array<double, 3> omega{}, c{}, phase{};  ///< rad/s, rad, rad
};

/// Everything the planner needs. Kinds (checked by MotionPlanner): joint motion under platform steps
/// (no end_effector, no approach), an end-effector ramp under platform steps, or the approach.
struct PlannerConfig {
  std::string file;  ///< where the mission came from, named in the planner's constructor messages only
  Eigen::Vector3d p0 = Eigen::Vector3d(0, 0, -1);  ///< initial platform position, earth frame
  double psi0 = 0.0;
  std::array<double, kMaxArmDof> q0{};              ///< initial (hanging) joint angles
  std::vector<PlatformStep> platform;               ///< sorted by t; the first applies from t = 0; not empty
  JointMotion joints = JointMotion::hold;
  std::array<JointSinusoids, kMaxArmDof> random{};  ///< JointMotion::random, per joint
  std::optional<EndEffectorRamp> end_effector;      ///< a body-frame ramp placed at the platform's reference
  std::optional<Approach> approach;
};

/// The platform reference at time t (the last step with step.t <= t); zero velocity.
VehicleReference platform_reference(const PlannerConfig& c, double t);

/// Joint references (q_d, qd_d, qdd_d of the first dof joints) at time t: hold (q0), eq. (42), or the
/// random sinusoids.
ArmReference joint_reference(const PlannerConfig& c, int dof, double t);

/// The cubic s(tau) = 3 tau^2 - 2 tau^3, tau = clamp((t - t_start) / t_ramp, 0, 1), of a ramp:
/// p = start + s d, pd = s' d, pdd = s'' d with d = target - start (zero rate outside the ramp).
void end_effector_reference(const EndEffectorRamp& ramp, double t, Eigen::Vector3d& p, Eigen::Vector3d& pd,
                            Eigen::Vector3d& pdd);

}  // namespace amcgen
