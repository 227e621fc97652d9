#pragma once
// Simulation scenarios as data (design/scenarios/*.yaml): the paper's Sections 3.4 and 4.
//
// Keys (all lengths in m, angles in degrees in the file, radians here, earth frame NED):
//   name (a safe name: letters, digits, '_', '-', '.'; it becomes part of file names), duration
//   initial: {position: [x, y, z], psi_deg, q_deg: [..]}   q_deg: one angle per joint of the spec's arm,
//              inside its range (checked where the spec and the scenario meet: check_scenario_arm)
//   platform: [{t, position: [x, y, z], psi_deg}, ...]   piecewise-constant steps (Sec. 3.4.1)
//   joints: {motion: hold | eq42 | random, seed, amplitude, frequency_hz: [lo, hi]}
//   end_effector: {start_b: [..], target_b: [..], t_start, t_ramp}   a body-frame reference ^b p_{e,d}
//              (contact scenarios: the arm extends sideways, Sec. 3.4.2)
//   approach: {target_n: [..], distance: 0.2, arm_height_b: 0.2}   scenario 3: the planner flies the
//              platform until the hanging end effector is `distance` short of the target along the
//              body y axis, then the arm extends to it (Sec. 4.3; planner.h)
//   wall: {y: .., k: .., damping: .., vanish_at: ..}   eq. (14); k defaults to the spec's k_wall
//   noise: {seed, position_sd, attitude_sd_deg, rate_sd_deg, velocity_sd, joint_sd_deg}
//   sweep: {channels: [alt, rol, pit, yaw], omega_rad_s: [lo, hi], duration, amplitude, start, gap}
//              (amplitude: one for every channel, or a list of one per channel)
//              chirps added to u_b one channel at a time, for re-identification (sweep.h); the sweeps
//              must end within the scenario's duration
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "amcgen/control/controllers.h"
#include "amcgen/control/mission.h"
#include "amcgen/model/arm_model.h"
#include "amcgen/sim/sweep.h"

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
  int q0_line = 0;            ///< the line of initial.q_deg (0: not given, q0 = 0), for check_scenario_arm
  std::vector<int> q0_lines;  ///< the line of each angle initial.q_deg gives
  std::vector<PlatformStep> platform;  ///< sorted by t; the first applies from t = 0
  JointMotion joints = JointMotion::hold;
  std::uint64_t joint_seed = 1;
  double joint_amplitude = 0.5;  ///< random motion: fraction of each joint's half range
  double freq_lo_hz = 0.05, freq_hi_hz = 0.3;
  std::optional<EndEffectorRamp> end_effector;
  std::optional<Approach> approach;
  std::optional<WallSpec> wall;
  NoiseSpec noise;
  std::optional<SweepSpec> sweep;
};

/// Finds and loads a scenario. A name_or_path ending in .yaml is a path, used as given; anything else
/// is a scenario NAME (a safe name, yaml_read.h), and NAME.yaml is the first that exists of:
///   1. SPEC_DIR/../scenarios/NAME.yaml, beside the spec (when spec_file is given): a spec and its
///      scenarios travel together, and the run does not depend on the working directory;
///   2. ./design/scenarios/NAME.yaml, in the working tree: edited scenarios of a checkout;
///   3. the shipped design/scenarios/NAME.yaml compiled into the binary (embedded_scenarios()), so that an
///      installed or relocated binary has them; messages name it "<shipped>/NAME.yaml".
/// Throws InputError (file, line, key) for a bad file, and InputError(name, 0, "scenario", ...) listing
/// the places looked in and the known names when there is no such scenario.
Scenario load_scenario(const std::string& name_or_path, const std::string& spec_file = "");

/// The shipped scenarios: design/scenarios/*.yaml by file name (NAME.yaml), compiled into the library
/// by cmake/EmbedTemplates.cmake.
const std::map<std::string, std::string>& embedded_scenarios();

/// Requires the scenario's initial arm pose to fit the arm: initial.q_deg gives one angle per joint, each
/// inside the joint's range [q_min, q_max] (to a few ulps of the degree conversion); without q_deg the
/// pose q = 0 must be inside the ranges. Throws InputError(sc.file, line, "initial.q_deg" or
/// "initial.q_deg[i]", why).
void check_scenario_arm(const Scenario& sc, const ArmModel& arm);

/// The planner's mission of a scenario on an arm (check_scenario_arm first: throws its InputError): the scenario's
/// initial pose, platform steps, joint motion (the random motion's sinusoids drawn here: three per joint with seeded
/// frequencies in [freq_lo, freq_hi] and phases, scaled to amplitude * half-range about the range's centre, so it stays
/// inside the joint range), end-effector ramp and approach, and the file name for messages.
PlannerConfig planner_config(const Scenario& sc, const ArmModel& arm);

}  // namespace amcgen
