#include "amcgen/sim/scenario.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>
#include <set>

#include "amcgen/model/yaml_read.h"

namespace amcgen {
namespace {

double deg(double x) { return x * M_PI / 180.0; }

Eigen::Vector3d vec3(const YamlField& f) { return yaml_vector(f, 3); }

double positive(const YamlField& f) {
  const double x = yaml_scalar(f);
  if (!(x > 0.0)) yaml_fail(f, fmt::format("must be > 0, got {}", x));
  return x;
}
double nonnegative(const YamlField& f) {
  const double x = yaml_scalar(f);
  if (!(x >= 0.0)) yaml_fail(f, fmt::format("must be >= 0, got {}", x));
  return x;
}

// The three seeded sinusoids of joint i: frequencies (Hz), phases and weights.
struct RandomJoint {
  std::array<double, 3> f, phase, weight;
};

RandomJoint random_joint(const Scenario& sc, int i) {
  std::mt19937_64 rng(sc.joint_seed * 1000003ULL + static_cast<std::uint64_t>(i));
  std::uniform_real_distribution<double> F(sc.freq_lo_hz, sc.freq_hi_hz), P(0.0, 2.0 * M_PI), W(0.3, 1.0);
  RandomJoint r;
  for (std::size_t k = 0; k < 3; ++k) {
    r.f[k] = F(rng);
    r.phase[k] = P(rng);
    r.weight[k] = W(rng);
  }
  return r;
}

bool ends_with_yaml(const std::string& s) { return s.size() > 5 && s.compare(s.size() - 5, 5, ".yaml") == 0; }

// The folders load_scenario looks in, in order (the shipped scenarios come after them).
// (A spec in the checkout's design/specs/ names ./design/scenarios both ways: listed once.)
std::vector<std::filesystem::path> scenario_folders(const std::string& spec_file) {
  std::vector<std::filesystem::path> dirs;
  if (!spec_file.empty())
    dirs.push_back((std::filesystem::path(spec_file).parent_path() / ".." / "scenarios").lexically_normal());
  const std::filesystem::path tree = std::filesystem::path("design") / "scenarios";
  if (dirs.empty() || dirs.front() != tree) dirs.push_back(tree);
  return dirs;
}

// NAME.yaml in the folders, or the shipped one; throws listing every known name when there is none.
YamlField find_scenario(const std::string& name, const std::string& spec_file) {
  YAML::Node text(name);
  const std::string safe = yaml_safe_name(YamlField{text, name, "scenario", 0});
  const std::vector<std::filesystem::path> dirs = scenario_folders(spec_file);
  std::error_code ec;
  for (const auto& d : dirs)
    if (std::filesystem::is_regular_file(d / (safe + ".yaml"), ec))
      return yaml_load_file((d / (safe + ".yaml")).string());
  const auto& shipped = embedded_scenarios();
  if (auto it = shipped.find(safe + ".yaml"); it != shipped.end())
    return yaml_load_text(it->second, "<shipped>/" + it->first);
  std::set<std::string> known;
  for (const auto& kv : shipped) known.insert(kv.first.substr(0, kv.first.size() - 5));
  std::string where;
  for (const auto& d : dirs) {
    where += d.string() + ", ";
    for (const auto& e : std::filesystem::directory_iterator(d, ec))
      if (ends_with_yaml(e.path().filename().string())) known.insert(e.path().stem().string());
  }
  std::string names;
  for (const auto& k : known) names += (names.empty() ? "" : ", ") + k;
  throw InputError(name, 0, "scenario",
                   fmt::format("no scenario {}.yaml in {}or the shipped scenarios; known names: {} (or give a path "
                               "ending in .yaml)",
                               name, where, names));
}

// The sweep key (sweep.h): channels by name, a frequency range, and sweeps that fit the duration.
SweepSpec read_sweep(const YamlField& w, double duration) {
  yaml_check_keys(w, {"channels", "omega_rad_s", "duration", "amplitude", "start", "gap"});
  SweepSpec s;
  const YamlField ch = yaml_get(w, "channels");
  const std::vector<std::string>& names = sweep_channel_names();
  for (const std::string& c : yaml_name_list(ch)) {
    const auto it = std::find(names.begin(), names.end(), c);
    if (it == names.end()) yaml_fail(ch, fmt::format("unknown channel '{}'; allowed: alt, rol, pit, yaw", c));
    s.channels.push_back(static_cast<int>(it - names.begin()));
  }
  if (s.channels.empty()) yaml_fail(ch, "name at least one channel");
  const YamlField om = yaml_get(w, "omega_rad_s");
  const Eigen::VectorXd o = yaml_vector(om, 2);
  if (!(o(0) > 0.0 && o(1) > o(0))) yaml_fail(om, "expected [lo, hi] with 0 < lo < hi");
  s.omega_lo = o(0);
  s.omega_hi = o(1);
  const YamlField d = yaml_get(w, "duration");
  s.duration = positive(d);
  if (s.duration <= 4.0 * M_PI / s.omega_lo)
    yaml_fail(d, fmt::format("a sweep must be longer than its two lead periods at the lowest frequency, "
                             "4 pi / lo = {:.4g} s", 4.0 * M_PI / s.omega_lo));
  const YamlField a = yaml_get(w, "amplitude");
  const bool per_channel = a.node.IsSequence();
  if (per_channel && yaml_size(a) != s.channels.size())
    yaml_fail(a, fmt::format("one amplitude or one per channel: {} given for {} channels", yaml_size(a),
                             s.channels.size()));
  for (std::size_t k = 0; k < s.channels.size(); ++k) {
    const YamlField ak = per_channel ? yaml_at(a, k) : a;
    s.amplitude.push_back(positive(ak));
    if (s.amplitude.back() > 1.0) yaml_fail(ak, "the amplitude is in units of u_b, whose range is [-1, 1]: at most 1");
  }
  if (auto v = yaml_find(w, "start")) s.start = nonnegative(*v);
  if (auto v = yaml_find(w, "gap")) s.gap = nonnegative(*v);
  if (s.end() > duration)
    yaml_fail(w, fmt::format("the sweeps end at {:.6g} s, after the scenario's duration {:.6g} s", s.end(), duration));
  return s;
}

}  // namespace

Scenario load_scenario(const std::string& name_or_path, const std::string& spec_file) {
  const YamlField root =
      ends_with_yaml(name_or_path) ? yaml_load_file(name_or_path) : find_scenario(name_or_path, spec_file);
  const std::string& path = root.file;
  yaml_check_keys(root, {"name", "duration", "initial", "platform", "joints", "end_effector", "approach", "wall",
                         "noise", "description", "sweep"});
  Scenario sc;
  sc.file = path;
  sc.name = yaml_safe_name(yaml_get(root, "name"));
  sc.duration = positive(yaml_get(root, "duration"));
  if (auto init = yaml_find(root, "initial")) {
    yaml_check_keys(*init, {"position", "psi_deg", "q_deg"});
    if (auto p = yaml_find(*init, "position")) sc.p0 = vec3(*p);
    if (auto p = yaml_find(*init, "psi_deg")) sc.psi0 = deg(yaml_scalar(*p));
    if (auto q = yaml_find(*init, "q_deg")) {
      const Eigen::VectorXd v = yaml_vector(*q);
      if (v.size() > kMaxArmDof) yaml_fail(*q, fmt::format("at most {} joints", kMaxArmDof));
      sc.q0_line = q->line;
      for (Eigen::Index i = 0; i < v.size(); ++i) {
        sc.q0[static_cast<std::size_t>(i)] = deg(v(i));
        sc.q0_lines.push_back(yaml_at(*q, static_cast<std::size_t>(i)).line);
      }
    }
  }
  if (auto steps = yaml_find(root, "platform")) {
    yaml_expect_sequence(*steps);
    double last_t = -1.0;
    for (std::size_t i = 0; i < yaml_size(*steps); ++i) {
      const YamlField s = yaml_at(*steps, i);
      yaml_check_keys(s, {"t", "position", "psi_deg"});
      PlatformStep st;
      const YamlField t = yaml_get(s, "t");
      st.t = nonnegative(t);
      if (st.t <= last_t) yaml_fail(t, fmt::format("steps must be in increasing time, {} after {}", st.t, last_t));
      last_t = st.t;
      st.p = vec3(yaml_get(s, "position"));
      if (auto p = yaml_find(s, "psi_deg")) st.psi = deg(yaml_scalar(*p));
      sc.platform.push_back(st);
    }
  }
  if (sc.platform.empty()) sc.platform.push_back({0.0, sc.p0, sc.psi0});
  if (auto j = yaml_find(root, "joints")) {
    yaml_check_keys(*j, {"motion", "seed", "amplitude", "frequency_hz"});
    const YamlField m = yaml_get(*j, "motion");
    const std::string motion = yaml_string(m);
    if (motion == "hold") sc.joints = JointMotion::hold;
    else if (motion == "eq42") sc.joints = JointMotion::eq42;
    else if (motion == "random") sc.joints = JointMotion::random;
    else yaml_fail(m, fmt::format("unknown motion '{}' (hold, eq42, random)", motion));
    if (auto s = yaml_find(*j, "seed")) sc.joint_seed = static_cast<std::uint64_t>(yaml_int(*s));
    if (auto a = yaml_find(*j, "amplitude")) {
      sc.joint_amplitude = yaml_scalar(*a);
      if (!(sc.joint_amplitude > 0.0 && sc.joint_amplitude <= 1.0))
        yaml_fail(*a, fmt::format("must be in (0, 1], got {}", sc.joint_amplitude));
    }
    if (auto f = yaml_find(*j, "frequency_hz")) {
      const Eigen::VectorXd v = yaml_vector(*f, 2);
      if (!(v(0) > 0.0 && v(1) >= v(0))) yaml_fail(*f, "needs 0 < lo <= hi");
      sc.freq_lo_hz = v(0);
      sc.freq_hi_hz = v(1);
    }
  }
  if (auto e = yaml_find(root, "end_effector")) {
    yaml_check_keys(*e, {"start_b", "target_b", "t_start", "t_ramp"});
    EndEffectorRamp r;
    r.start_b = vec3(yaml_get(*e, "start_b"));
    r.target_b = vec3(yaml_get(*e, "target_b"));
    r.t_start = nonnegative(yaml_get(*e, "t_start"));
    r.t_ramp = positive(yaml_get(*e, "t_ramp"));
    sc.end_effector = r;
  }
  if (auto a = yaml_find(root, "approach")) {
    yaml_check_keys(*a, {"target_n", "distance", "arm_height_b"});
    Approach ap;
    ap.target_n = vec3(yaml_get(*a, "target_n"));
    if (auto d = yaml_find(*a, "distance")) ap.distance = positive(*d);
    if (auto h = yaml_find(*a, "arm_height_b")) ap.arm_height_b = yaml_scalar(*h);
    sc.approach = ap;
  }
  if (auto w = yaml_find(root, "wall")) {
    yaml_check_keys(*w, {"y", "k", "damping", "vanish_at"});
    WallSpec ws;
    ws.y = yaml_scalar(yaml_get(*w, "y"));
    if (auto k = yaml_find(*w, "k")) ws.k = positive(*k);
    if (auto c = yaml_find(*w, "damping")) ws.damping = nonnegative(*c);
    if (auto v = yaml_find(*w, "vanish_at")) ws.vanish_at = nonnegative(*v);
    sc.wall = ws;
  }
  if (auto n = yaml_find(root, "noise")) {
    yaml_check_keys(*n, {"seed", "position_sd", "attitude_sd_deg", "rate_sd_deg", "velocity_sd", "joint_sd_deg"});
    if (auto s = yaml_find(*n, "seed")) sc.noise.seed = static_cast<std::uint64_t>(yaml_int(*s));
    if (auto s = yaml_find(*n, "position_sd")) sc.noise.position_sd = nonnegative(*s);
    if (auto s = yaml_find(*n, "attitude_sd_deg")) sc.noise.attitude_sd = deg(nonnegative(*s));
    if (auto s = yaml_find(*n, "rate_sd_deg")) sc.noise.rate_sd = deg(nonnegative(*s));
    if (auto s = yaml_find(*n, "velocity_sd")) sc.noise.velocity_sd = nonnegative(*s);
    if (auto s = yaml_find(*n, "joint_sd_deg")) sc.noise.joint_sd = deg(nonnegative(*s));
  }
  if (auto w = yaml_find(root, "sweep")) sc.sweep = read_sweep(*w, sc.duration);
  return sc;
}

void check_scenario_arm(const Scenario& sc, const ArmModel& arm) {
  const int n = arm.dof();
  const int given = static_cast<int>(sc.q0_lines.size());
  if (sc.q0_line > 0 && given != n)
    throw InputError(
        sc.file, sc.q0_line, "initial.q_deg",
        fmt::format("gives {} joint angle(s), the spec's arm has {} joint(s): give one per joint", given, n));
  for (int i = 0; i < n && i < kMaxArmDof; ++i) {
    const ArmLink& L = arm.links[static_cast<std::size_t>(i)];
    const double q = sc.q0[static_cast<std::size_t>(i)];
    // Degrees become radians here as x pi / 180 and in the spec as x (pi / 180): the two may differ
    // in the last bits, so a pose written at a limit (the hanging arm's q3 = 0) sits within 4 ulps of it.
    const double slack =
        4.0 * std::numeric_limits<double>::epsilon() * std::max({1.0, std::abs(L.q_min), std::abs(L.q_max)});
    if (q >= L.q_min - slack && q <= L.q_max + slack) continue;
    const double to_deg = 180.0 / M_PI;
    const std::string range = fmt::format("joint {}'s range [{:.6g}, {:.6g}] deg of the spec's arm", i + 1,
                                          L.q_min * to_deg, L.q_max * to_deg);
    if (sc.q0_line == 0)
      throw InputError(sc.file, 1, "initial.q_deg",
                       fmt::format("not given, and the default pose q = 0 is outside {}: give initial.q_deg", range));
    throw InputError(sc.file, sc.q0_lines[static_cast<std::size_t>(i)], fmt::format("initial.q_deg[{}]", i),
                     fmt::format("{:.6g} deg is outside {}", q * to_deg, range));
  }
}

PlannerConfig planner_config(const Scenario& sc, const ArmModel& arm) {
  check_scenario_arm(sc, arm);
  PlannerConfig c;
  c.file = sc.file;
  c.p0 = sc.p0;
  c.psi0 = sc.psi0;
  c.q0 = sc.q0;
  c.platform = sc.platform;
  c.joints = sc.joints;
  if (sc.joints == JointMotion::random) {
    for (int i = 0; i < arm.dof() && i < kMaxArmDof; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const ArmLink& L = arm.links[k];
      const RandomJoint rj = random_joint(sc, i);
      const double half = 0.5 * (L.q_max - L.q_min) * sc.joint_amplitude;
      const double wsum = rj.weight[0] + rj.weight[1] + rj.weight[2];
      JointSinusoids& j = c.random[k];
      j.centre = 0.5 * (L.q_min + L.q_max);
      for (std::size_t m = 0; m < 3; ++m) {
        j.omega[m] = 2.0 * M_PI * rj.f[m];
        j.c[m] = half * rj.weight[m] / wsum;
        j.phase[m] = rj.phase[m];
      }
    }
  }
  c.end_effector = sc.end_effector;
  c.approach = sc.approach;
  return c;
}

}  // namespace amcgen
