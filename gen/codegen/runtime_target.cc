#include "codegen/runtime_target.h"

#include <yaml-cpp/yaml.h>

#include <set>

#include "amcgen/model/error.h"
#include "amcgen/model/yaml_read.h"
#include "codegen/target.h"

namespace amcgen::codegen {

namespace {

std::vector<double> numbers(const YamlField& f) {
  std::vector<double> v;
  for (std::size_t i = 0; i < yaml_size(f); ++i) v.push_back(yaml_scalar(yaml_at(f, i)));
  return v;
}

std::vector<int> ints(const YamlField& f) {
  std::vector<int> v;
  for (std::size_t i = 0; i < yaml_size(f); ++i) v.push_back(yaml_int(yaml_at(f, i)));
  return v;
}

void read_loop(const YamlField& f, RuntimeTarget& r) {
  yaml_check_keys(f, {"priority", "cpu", "state_timeout_s", "overrun_tolerance_s"});
  r.priority = yaml_int(yaml_get(f, "priority"));
  if (r.priority < 1 || r.priority > 99) yaml_fail(yaml_get(f, "priority"), "SCHED_FIFO priorities are 1-99");
  r.cpu = yaml_int(yaml_get(f, "cpu"));
  r.state_timeout_s = yaml_scalar(yaml_get(f, "state_timeout_s"));
  r.overrun_tolerance_s = yaml_scalar(yaml_get(f, "overrun_tolerance_s"));
  if (!(r.state_timeout_s > 0.0)) yaml_fail(yaml_get(f, "state_timeout_s"), "must be > 0");
  if (!(r.overrun_tolerance_s >= 0.0)) yaml_fail(yaml_get(f, "overrun_tolerance_s"), "must be >= 0");
}

void read_mixer(const YamlField& f, RuntimeTarget& r) {
  yaml_check_keys(f, {"outputs"});
  const YamlField outs = yaml_get(f, "outputs");
  std::set<int> channels;
  for (std::size_t i = 0; i < yaml_size(outs); ++i) {
    const YamlField o = yaml_at(outs, i);
    yaml_check_keys(o, {"name", "kind", "channel", "trim", "min", "max", "u"});
    MixerOutput m;
    m.name = yaml_string(yaml_get(o, "name"));
    const std::string kind = yaml_string(yaml_get(o, "kind"));
    if (kind != "esc" && kind != "servo") yaml_fail(yaml_get(o, "kind"), "esc or servo");
    m.esc = kind == "esc";
    m.channel = yaml_int(yaml_get(o, "channel"));
    if (!channels.insert(m.channel).second) yaml_fail(yaml_get(o, "channel"), "channel used twice");
    m.trim = yaml_scalar(yaml_get(o, "trim"));
    m.min = yaml_scalar(yaml_get(o, "min"));
    m.max = yaml_scalar(yaml_get(o, "max"));
    const double lo = m.esc ? 0.0 : -1.0;
    if (!(lo <= m.min && m.min <= m.trim && m.trim <= m.max && m.max <= 1.0))
      yaml_fail(o, "needs " + std::string(m.esc ? "0" : "-1") + " <= min <= trim <= max <= 1");
    const std::vector<double> u = numbers(yaml_get(o, "u"));
    if (u.size() != 4) yaml_fail(yaml_get(o, "u"), "4 gains: u_alt, u_rol, u_pit, u_yaw");
    for (std::size_t k = 0; k < 4; ++k) m.u[k] = u[k];
    r.mixer.push_back(m);
  }
}

void read_pwm(const YamlField& f, RuntimeTarget& r) {
  yaml_check_keys(f, {"chip", "esc", "servo"});
  r.pwm_chip = yaml_string(yaml_get(f, "chip"));
  const YamlField esc = yaml_get(f, "esc"), servo = yaml_get(f, "servo");
  yaml_check_keys(esc, {"period_ns", "min_us", "max_us", "disarmed_us", "idle"});
  yaml_check_keys(servo, {"period_ns", "min_us", "max_us"});
  r.esc_period_ns = yaml_int(yaml_get(esc, "period_ns"));
  r.esc_min_us = yaml_scalar(yaml_get(esc, "min_us"));
  r.esc_max_us = yaml_scalar(yaml_get(esc, "max_us"));
  r.esc_disarmed_us = yaml_scalar(yaml_get(esc, "disarmed_us"));
  r.esc_idle = yaml_scalar(yaml_get(esc, "idle"));
  r.servo_period_ns = yaml_int(yaml_get(servo, "period_ns"));
  r.servo_min_us = yaml_scalar(yaml_get(servo, "min_us"));
  r.servo_max_us = yaml_scalar(yaml_get(servo, "max_us"));
  if (!(r.esc_disarmed_us <= r.esc_min_us && r.esc_min_us < r.esc_max_us && r.esc_max_us * 1000 < r.esc_period_ns))
    yaml_fail(esc, "needs disarmed_us <= min_us < max_us < period");
  if (!(r.servo_min_us < r.servo_max_us && r.servo_max_us * 1000 < r.servo_period_ns))
    yaml_fail(servo, "needs min_us < max_us < period");
  if (!(r.esc_idle >= 0.0 && r.esc_idle < 1.0)) yaml_fail(yaml_get(esc, "idle"), "in [0, 1)");
}

void read_rc(const YamlField& f, RuntimeTarget& r) {
  yaml_check_keys(f, {"dir", "arm_channel", "mode_channel", "arm_threshold_us", "mode_threshold_us", "valid_us"});
  r.rc_dir = yaml_string(yaml_get(f, "dir"));
  r.rc_arm_channel = yaml_int(yaml_get(f, "arm_channel"));
  r.rc_mode_channel = yaml_int(yaml_get(f, "mode_channel"));
  r.rc_arm_us = yaml_scalar(yaml_get(f, "arm_threshold_us"));
  r.rc_mode_us = yaml_scalar(yaml_get(f, "mode_threshold_us"));
  const std::vector<double> v = numbers(yaml_get(f, "valid_us"));
  if (v.size() != 2 || !(v[0] < v[1])) yaml_fail(yaml_get(f, "valid_us"), "[min, max] with min < max");
  r.rc_valid_min_us = v[0];
  r.rc_valid_max_us = v[1];
}

void read_dynamixel(const YamlField& f, RuntimeTarget& r) {
  yaml_check_keys(f, {"port", "baud", "ids", "timeout_s", "current_unit_A", "torque_constant_NmpA", "current_limit",
                      "position_unit_rad", "velocity_unit_radps", "zero_position", "sign", "hold_pose_rad",
                      "hold_kp", "hold_kd"});
  r.dxl_port = yaml_string(yaml_get(f, "port"));
  r.dxl_baud = yaml_int(yaml_get(f, "baud"));
  r.dxl_ids = ints(yaml_get(f, "ids"));
  r.dxl_timeout_s = yaml_scalar(yaml_get(f, "timeout_s"));
  r.dxl_current_unit_A = yaml_scalar(yaml_get(f, "current_unit_A"));
  r.dxl_torque_constant = yaml_scalar(yaml_get(f, "torque_constant_NmpA"));
  r.dxl_position_unit = yaml_scalar(yaml_get(f, "position_unit_rad"));
  r.dxl_velocity_unit = yaml_scalar(yaml_get(f, "velocity_unit_radps"));
  const std::size_t n = r.dxl_ids.size();
  auto same = [&](const char* key, std::size_t size) {
    if (size != n) yaml_fail(yaml_get(f, key), "one per servo of ids (" + std::to_string(n) + ")");
  };
  r.dxl_current_limit = ints(yaml_get(f, "current_limit"));
  same("current_limit", r.dxl_current_limit.size());
  r.dxl_zero = ints(yaml_get(f, "zero_position"));
  same("zero_position", r.dxl_zero.size());
  r.dxl_sign = numbers(yaml_get(f, "sign"));
  same("sign", r.dxl_sign.size());
  r.hold_pose = numbers(yaml_get(f, "hold_pose_rad"));
  same("hold_pose_rad", r.hold_pose.size());
  r.hold_kp = numbers(yaml_get(f, "hold_kp"));
  same("hold_kp", r.hold_kp.size());
  r.hold_kd = numbers(yaml_get(f, "hold_kd"));
  same("hold_kd", r.hold_kd.size());
  for (int id : r.dxl_ids)
    if (id < 0 || id > 252) yaml_fail(yaml_get(f, "ids"), "Dynamixel IDs are 0-252");
  for (int c : r.dxl_current_limit)
    if (c <= 0 || c > 32767) yaml_fail(yaml_get(f, "current_limit"), "in 1-32767 units");
}

}  // namespace

std::optional<RuntimeTarget> load_runtime_target(const std::string& name) {
  const auto& files = embedded_targets();
  const auto it = files.find(name + "/runtime.yaml");
  if (it == files.end()) return std::nullopt;
  const YamlField root = embedded_target_yaml(it->first);
  yaml_check_keys(root, {"loop", "mixer", "pwm", "rc", "dynamixel", "state_udp"});
  RuntimeTarget r;
  read_loop(yaml_get(root, "loop"), r);
  read_mixer(yaml_get(root, "mixer"), r);
  read_pwm(yaml_get(root, "pwm"), r);
  read_rc(yaml_get(root, "rc"), r);
  read_dynamixel(yaml_get(root, "dynamixel"), r);
  const YamlField udp = yaml_get(root, "state_udp");
  yaml_check_keys(udp, {"port"});
  r.state_udp_port = yaml_int(yaml_get(udp, "port"));
  return r;
}

}  // namespace amcgen::codegen
