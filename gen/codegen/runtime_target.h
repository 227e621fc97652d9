#pragma once
// The flight application's hardware of a target (targets/<name>/runtime.yaml): the loop's priority and
// watchdog limits, the mixer of the paper's Section 2.1, the PWM endpoints, the RC switches, the
// Dynamixel servos and the state's UDP port. The templates under templates/runtime/ lay these values out
// (include/amc/runtime/config.hpp); a target without the file (the host) gets no application.
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace amcgen::codegen {

struct MixerOutput {
  std::string name;
  bool esc = true;  ///< esc (command in [0, 1]) or servo (in [-1, 1])
  int channel = 0;  ///< pwmchip channel
  double trim = 0.0, min = 0.0, max = 1.0;
  std::array<double, 4> u{};  ///< the row of M: command = trim + M u_b
};

struct RuntimeTarget {
  int priority = 0, cpu = -1;
  double state_timeout_s = 0.0, overrun_tolerance_s = 0.0;
  std::vector<MixerOutput> mixer;
  std::string pwm_chip;
  long esc_period_ns = 0, servo_period_ns = 0;
  double esc_min_us = 0, esc_max_us = 0, esc_disarmed_us = 0, esc_idle = 0, servo_min_us = 0, servo_max_us = 0;
  std::string rc_dir;
  int rc_arm_channel = 0, rc_mode_channel = 0;
  double rc_arm_us = 0, rc_mode_us = 0, rc_valid_min_us = 0, rc_valid_max_us = 0;
  std::string dxl_port;
  int dxl_baud = 0;
  std::vector<int> dxl_ids, dxl_current_limit, dxl_zero;
  double dxl_timeout_s = 0, dxl_current_unit_A = 0, dxl_torque_constant = 0, dxl_position_unit = 0,
         dxl_velocity_unit = 0;
  std::vector<double> dxl_sign, hold_pose, hold_kp, hold_kd;
  int state_udp_port = 0;
};

/// targets/<name>/runtime.yaml, or nullopt when the target has none. Throws amcgen::InputError (file, line,
/// key) for a bad file: unknown keys, a mixer row without 4 gains, a PWM channel used twice, endpoints out
/// of order, per-joint lists whose lengths differ from the ids'.
std::optional<RuntimeTarget> load_runtime_target(const std::string& name);

}  // namespace amcgen::codegen
