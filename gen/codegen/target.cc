#include "codegen/target.h"

#include <yaml-cpp/yaml.h>

#include "amcgen/model/error.h"
#include "amcgen/model/yaml_read.h"

namespace amcgen::codegen {

std::vector<std::string> target_names() {
  std::vector<std::string> names;
  for (const auto& [path, text] : embedded_targets()) {
    const std::size_t slash = path.find('/');
    if (slash != std::string::npos && path.substr(slash + 1) == "target.yaml") names.push_back(path.substr(0, slash));
  }
  return names;
}

YamlField embedded_target_yaml(const std::string& path) {
  YamlField root;
  root.file = "targets/" + path;
  root.line = 1;
  try {
    root.node = YAML::Load(embedded_targets().at(path));
  } catch (const YAML::Exception& e) {
    throw InputError(root.file, e.mark.line + 1, "<document>", std::string("YAML syntax error: ") + e.msg);
  }
  return root;
}

namespace {

void read_ranges(const YamlField& f, InputRanges& r) {
  yaml_check_keys(f, {"position_m", "velocity_mps", "rate_radps", "yaw_rad", "joint_margin_rad", "joint_rate_radps",
                      "accel_mps2"});
  auto pos = [&](const char* key, double& x) {
    x = yaml_scalar(yaml_get(f, key));
    if (!(x > 0.0)) yaml_fail(yaml_get(f, key), "must be > 0");
  };
  pos("position_m", r.position_m);
  pos("velocity_mps", r.velocity_mps);
  pos("rate_radps", r.rate_radps);
  pos("yaw_rad", r.yaw_rad);
  pos("joint_margin_rad", r.joint_margin_rad);
  pos("joint_rate_radps", r.joint_rate_radps);
  pos("accel_mps2", r.accel_mps2);
}

}  // namespace

Target load_target(const std::string& name) {
  const auto& files = embedded_targets();
  const auto it = files.find(name + "/target.yaml");
  if (it == files.end()) {
    std::string known;
    for (const auto& n : target_names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("--target", 0, "target", "unknown target '" + name + "' (known: " + known + ")");
  }
  const YamlField root = embedded_target_yaml(it->first);
  yaml_check_keys(root, {"name", "cpu", "cpu_hz", "abi", "toolchain", "emulator", "control_rate_hz", "numeric",
                         "pwm_outputs", "imu", "input_ranges", "resolution"});
  Target t;
  t.name = yaml_string(yaml_get(root, "name"));
  t.cpu = yaml_string(yaml_get(root, "cpu"));
  t.cpu_hz = yaml_scalar(yaml_get(root, "cpu_hz"));
  t.abi = yaml_string(yaml_get(root, "abi"));
  t.control_rate_hz = yaml_scalar(yaml_get(root, "control_rate_hz"));
  t.default_numeric = yaml_string(yaml_get(root, "numeric"));
  const YamlField tc = yaml_get(root, "toolchain");
  if (!tc.node.IsNull()) {
    const auto tf = files.find(name + "/" + yaml_string(tc));
    if (tf == files.end()) yaml_fail(tc, "no such file in targets/" + name);
    t.toolchain = tf->second;
  }
  const YamlField em = yaml_get(root, "emulator");
  if (!em.node.IsNull())
    for (std::size_t i = 0; i < yaml_size(em); ++i) t.emulator.push_back(yaml_string(yaml_at(em, i)));
  read_ranges(yaml_get(root, "input_ranges"), t.ranges);
  const YamlField res = yaml_get(root, "resolution");
  yaml_check_keys(res, {"u_b", "tau_Nm"});
  t.resolution_u_b = yaml_scalar(yaml_get(res, "u_b"));
  t.resolution_tau = yaml_scalar(yaml_get(res, "tau_Nm"));
  return t;
}

}  // namespace amcgen::codegen
