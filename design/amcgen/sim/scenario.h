#pragma once
// Simulation scenarios as data (design/scenarios/*.yaml): the paper's Sections 3.4 and 4.
//
// Keys (all lengths in m, angles in degrees in the file, radians here, earth frame NED):
//   name, duration
//   initial: {position: [x, y, z], psi_deg, q_deg: [..]}
//   platform: [{t, position: [x, y, z], psi_deg}, ...]   piecewise-constant steps (Sec. 3.4.1)
//   joints: {motion: hold | eq42 | random, seed, amplitude, frequency_hz: [lo, hi]}
//   end_effector: {start_b: [..], target_b: [..], t_start, t_ramp}   a body-frame reference ^b p_{e,d}
//              (contact scenarios: the arm extends sideways, Sec. 3.4.2)
//   approach: {target_n: [..], distance: 0.2, arm_height_b: 0.2}   scenario 3: the planner flies the
//              platform until the hanging end effector is `distance` short of the target along the
//              body y axis, then the arm extends to it (Sec. 4.3; planner.h)
//   wall: {y: .., k: .., damping: .., vanish_at: ..}   eq. (14); k defaults to the spec's k_wall
//   noise: {seed, position_sd, attitude_sd_deg, rate_sd_deg, velocity_sd, joint_sd_deg}
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "amcgen/control/controllers.h"
#include "amcgen/control/mission.h"
#include "amcgen/model/arm_model.h"

namespace amcgen {

struct WallSpec {
  double y = 0.0;        ///< wall plane y_wall, earth frame
  double k = 0.0;        ///< N/m (0: the spec's environment.k_wall)
  double damping = 0.0;  ///< N s/m
  double vanish_at = std::numeric_limits<double>::infinity();  ///< s
};

struct NoiseSpec {
  std::uint64_t seed = 0;
  double position_sd = 0.0, attitude_sd = 0.0, rate_sd = 0.0, velocity_sd = 0.0, joint_sd = 0.0;
  bool any() const { return position_sd + attitude_sd + rate_sd + velocity_sd + joint_sd > 0.0; }
};

struct Scenario {
  std::string name, file;
  double duration = 10.0;
  Eigen::Vector3d p0 = Eigen::Vector3d(0, 0, -1);
  double psi0 = 0.0;
  std::array<double, kMaxArmDof> q0{};
  std::vector<PlatformStep> platform;  ///< sorted by t; the first applies from t = 0
  JointMotion joints = JointMotion::hold;
  std::uint64_t joint_seed = 1;
  double joint_amplitude = 0.5;  ///< random motion: fraction of each joint's half range
  double freq_lo_hz = 0.05, freq_hi_hz = 0.3;
  std::optional<EndEffectorRamp> end_effector;
  std::optional<Approach> approach;
  std::optional<WallSpec> wall;
  NoiseSpec noise;
};

/// Loads design/scenarios/NAME.yaml (or a path ending in .yaml). Throws InputError (file, line, key).
Scenario load_scenario(const std::string& name_or_path);
/// The folder of the shipped scenarios.
std::string scenario_dir();

/// The planner's mission of a scenario on an arm: the scenario's initial pose, platform steps, joint
/// motion (the random motion's sinusoids drawn here: three per joint with seeded frequencies in
/// [freq_lo, freq_hi] and phases, scaled to amplitude * half-range about the range's centre, so it
/// stays inside the joint range), end-effector ramp and approach, and the file name for messages.
PlannerConfig planner_config(const Scenario& sc, const ArmModel& arm);

}  // namespace amcgen
