#include "amcgen/model/spec.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "amcgen/model/yaml_read.h"
#include "amcgen/numerics/state_space.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

constexpr double kDegToRad = kPi / 180.0;

double read_positive(const YamlField& f) {
  const double x = yaml_scalar(f);
  if (!(x > 0.0)) yaml_fail(f, fmt::format("must be positive, got {}", x));
  return x;
}

double read_nonnegative(const YamlField& f) {
  const double x = yaml_scalar(f);
  if (!(x >= 0.0)) yaml_fail(f, fmt::format("must be nonnegative, got {}", x));
  return x;
}

std::vector<double> to_std(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

// A rational num(s)/den(s) that state_space's transfer_function accepts: den has a nonzero
// leading coefficient (its degree is its length - 1) and deg num <= deg den once num's leading
// zeros are dropped.
TransferFunctionSpec read_transfer_function(const YamlField& f) {
  yaml_check_keys(f, {"num", "den"});
  const YamlField num_f = yaml_get(f, "num");
  const YamlField den_f = yaml_get(f, "den");
  const Eigen::VectorXd num = yaml_vector(num_f);
  const Eigen::VectorXd den = yaml_vector(den_f);
  if (num.size() == 0) yaml_fail(num_f, "numerator needs at least one coefficient");
  if (den.size() == 0) yaml_fail(den_f, "denominator needs at least one coefficient");
  if (den(0) == 0.0)
    yaml_fail(den_f, "leading denominator coefficient must be nonzero (coefficients are in descending powers of s)");
  Eigen::Index lead = 0;
  while (lead < num.size() && num(lead) == 0.0) ++lead;
  const Eigen::Index deg_num = lead == num.size() ? 0 : num.size() - 1 - lead;
  const Eigen::Index deg_den = den.size() - 1;
  if (deg_num > deg_den)
    yaml_fail(num_f, fmt::format("improper: deg num = {} > deg den = {}", deg_num, deg_den));
  return TransferFunctionSpec{to_std(num), to_std(den)};
}

DiskMarginSpec read_disk_margin(const YamlField& f) {
  yaml_check_keys(f, {"gain_db", "phase_deg"});
  DiskMarginSpec m;
  m.gain_db = read_positive(yaml_get(f, "gain_db"));
  const YamlField ph = yaml_get(f, "phase_deg");
  m.phase_deg = read_positive(ph);
  // A disk margin's phase is 2 atan(alpha / 2) < 90 deg for the balanced disk.
  if (m.phase_deg >= 90.0) yaml_fail(ph, fmt::format("must be below 90 deg, got {}", m.phase_deg));
  return m;
}

// A symmetric positive definite 3 x 3 inertia about the centre of mass. Its principal moments
// must obey J1 <= J2 + J3 (a rigid body's second moments are sums of squared distances).
Eigen::Matrix3d read_inertia(const YamlField& f) {
  const Eigen::Matrix3d J = yaml_matrix(f, 3, 3);
  yaml_require_spd(f, J);
  const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(J, Eigen::EigenvaluesOnly).eigenvalues();
  // lambda is ascending; the eigensolver's error is a few eps * lambda(2).
  if (lambda(2) > lambda(0) + lambda(1) + 8.0 * std::numeric_limits<double>::epsilon() * lambda(2))
    yaml_fail(f, fmt::format("principal moments {}, {}, {} violate the triangle inequality (no rigid body has them)",
                             lambda(0), lambda(1), lambda(2)));
  return J;
}

// A number k is k times the 3 x 3 identity; otherwise a 3 x 3 matrix. Either way SPD.
Eigen::Matrix3d read_gain3(const YamlField& f) {
  if (f.node.IsScalar()) return read_positive(f) * Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d K = yaml_matrix(f, 3, 3, "task-space x, y, z");
  yaml_require_spd(f, K);
  return K;
}

// The Hautus (PBH) test of stabilisability: every eigenvalue lambda of A with Re lambda >= 0 must
// have rank [A - lambda I, B] = n. The rank is numerical: sigma_min([A - lambda I, B]) below
// sqrt(eps) ||[A B]||_F means a stabilising gain would need to be of order 1/sqrt(eps) ~ 7e7 times
// the model's entries, which no identified model supports; an exactly unreachable mode (a zero row of
// B on a decoupled state) gives sigma_min at round-off, a weakly coupled one (the identified model's
// 1e-3 entries) far above it. The same sqrt(eps) ||A||_F decides "Re lambda >= 0": a multiple
// eigenvalue at 0 (an integrator chain, psi' = r) is computed only to about sqrt(eps) ||A||.
void require_stabilisable(const YamlField& B_f, const HoverModel& h) {
  const auto n = h.A.rows(), m = h.B.cols();
  Eigen::MatrixXd AB(n, n + m);
  AB << h.A, h.B;
  const double tol = std::sqrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, AB.norm());
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(h.A, false).eigenvalues();
  for (Eigen::Index k = 0; k < n; ++k) {
    if (lambda(k).real() < -tol) continue;
    Eigen::MatrixXcd M = AB.cast<std::complex<double>>();
    M.leftCols(n).diagonal().array() -= lambda(k);
    const Eigen::JacobiSVD<Eigen::MatrixXcd> svd(M, Eigen::ComputeFullU);
    const double sigma_min = svd.singularValues()(n - 1);
    if (sigma_min > tol) continue;
    // The left singular vector is the mode B cannot reach (w^H [A - lambda I, B] ~ 0): name its states.
    const Eigen::VectorXcd w = svd.matrixU().col(n - 1);
    std::string mode;
    for (Eigen::Index i = 0; i < n; ++i)
      if (std::abs(w(i)) > 0.1)
        mode += fmt::format("{}{}", mode.empty() ? "" : ", ", h.states[static_cast<std::size_t>(i)]);
    yaml_fail(
        B_f, fmt::format("the model is not stabilisable: the eigenvalue {:.6g}{:+.6g}i of A (Re >= 0) is not reachable "
                         "from the inputs (PBH: sigma_min([A - lambda I, B]) = {:.3g} <= sqrt(eps) ||[A B]||_F = "
                         "{:.3g}; mode in states [{}]), so no inner loop u = -K eta can make A - B K Hurwitz",
                         lambda(k).real(), lambda(k).imag(), sigma_min, tol, mode));
  }
}

HoverModel read_hover_model(const YamlField& f) {
  yaml_check_keys(f, {"A", "B", "states", "inputs", "outputs", "identified_on"});
  HoverModel h;
  if (auto r = yaml_find(f, "identified_on")) {
    const std::string v = yaml_string(*r);
    if (v == "platform")
      h.identified_on = HoverReading::platform;
    else if (v != "vehicle")
      yaml_fail(*r, fmt::format("must be vehicle or platform (the body eq. (5)'s accelerations are those of), got '{}'", v));
  }
  const YamlField states = yaml_get(f, "states");
  const YamlField inputs = yaml_get(f, "inputs");
  h.states = yaml_name_list(states);
  h.inputs = yaml_name_list(inputs);
  if (h.states.empty()) yaml_fail(states, "needs at least one state");
  if (h.inputs.empty()) yaml_fail(inputs, "needs at least one input");
  const auto n = static_cast<Eigen::Index>(h.states.size());
  const auto m = static_cast<Eigen::Index>(h.inputs.size());
  h.A = yaml_matrix(yaml_get(f, "A"), n, n, "rows and columns = states");
  const YamlField B_f = yaml_get(f, "B");
  h.B = yaml_matrix(B_f, n, m, "rows = states, columns = inputs");
  require_stabilisable(B_f, h);
  const YamlField outputs = yaml_get(f, "outputs");
  h.outputs = yaml_name_list(outputs);
  for (std::size_t i = 0; i < h.outputs.size(); ++i)
    if (std::find(h.states.begin(), h.states.end(), h.outputs[i]) == h.states.end())
      yaml_fail(yaml_at(outputs, i), fmt::format("output '{}' is not a state", h.outputs[i]));
  if (h.outputs.size() != h.inputs.size())
    yaml_fail(outputs, fmt::format("needs as many outputs as inputs ({}) so that H_b(s) of eq. (22) is square, got {}",
                                   h.inputs.size(), h.outputs.size()));
  return h;
}

InnerLoopSpec read_inner_loop(const YamlField& f, const HoverModel& h) {
  yaml_expect_map(f);
  const auto n = static_cast<Eigen::Index>(h.states.size());
  const auto m = static_cast<Eigen::Index>(h.inputs.size());
  InnerLoopSpec s;
  const YamlField method = yaml_get(f, "method");
  const std::string name = yaml_string(method);
  if (name == "import") {
    s.method = InnerLoopMethod::import;
    yaml_check_keys(f, {"method", "K"});
    s.K = yaml_matrix(yaml_get(f, "K"), m, n, "rows = inputs, columns = states");
  } else if (name == "lqr") {
    s.method = InnerLoopMethod::lqr;
    yaml_check_keys(f, {"method", "Q", "R"});
    const YamlField Q = yaml_get(f, "Q");
    s.Q = yaml_matrix(Q, n, n, "rows and columns = states");
    yaml_require_psd(Q, s.Q);
    const YamlField R = yaml_get(f, "R");
    s.R = yaml_matrix(R, m, m, "rows and columns = inputs");
    yaml_require_spd(R, s.R);
  } else if (name == "hinf") {
    s.method = InnerLoopMethod::hinf;
    yaml_check_keys(f, {"method", "weights", "margins"});
    const YamlField w = yaml_get(f, "weights");
    yaml_expect_map(w);
    if (w.node.size() == 0) yaml_fail(w, "needs at least one weight");
    std::vector<std::string> keys;
    for (auto it = w.node.begin(); it != w.node.end(); ++it) {
      if (!it->first.IsScalar()) yaml_fail(w, "weight names must be scalars");
      keys.push_back(it->first.Scalar());
    }
    // Only the channels hinf_synthesis knows (amcgen/hinf_synthesis.h); also rejects repeated names.
    yaml_check_keys(w, hinf_weight_names());
    for (const auto& k : keys) {
      const YamlField wk = yaml_get(w, k);
      if (wk.node.IsScalar())
        s.weights[k] = TransferFunctionSpec{{yaml_scalar(wk)}, {1.0}};
      else
        s.weights[k] = read_transfer_function(wk);
      // A weighted channel has an H-infinity norm only if its weight is stable.
      const StateSpace ws = transfer_function(s.weights[k].num, s.weights[k].den);
      if (!is_stable(ws))
        yaml_fail(wk, fmt::format("weight must be stable (den Hurwitz), has a pole with Re = {}", spectral_abscissa(ws.A)));
    }
    s.margins = read_disk_margin(yaml_get(f, "margins"));
  } else {
    yaml_fail(method, fmt::format("unknown method '{}'; allowed: import, lqr, hinf", name));
  }
  return s;
}

ArmLink read_link(const YamlField& f) {
  yaml_check_keys(f, {"a", "alpha_deg", "d", "theta_offset_deg", "q_min_deg", "q_max_deg", "mass", "com",
                      "inertia", "tau_max", "qd_max", "qdd_max", "armature"});
  ArmLink l;
  l.a = yaml_scalar(yaml_get(f, "a"));
  l.alpha = kDegToRad * yaml_scalar(yaml_get(f, "alpha_deg"));
  l.d = yaml_scalar(yaml_get(f, "d"));
  l.theta_offset = kDegToRad * yaml_scalar(yaml_get(f, "theta_offset_deg"));
  const double q_min_deg = yaml_scalar(yaml_get(f, "q_min_deg"));
  const YamlField q_max = yaml_get(f, "q_max_deg");
  const double q_max_deg = yaml_scalar(q_max);
  if (!(q_min_deg < q_max_deg))
    yaml_fail(q_max, fmt::format("q_max_deg = {} must exceed q_min_deg = {}", q_max_deg, q_min_deg));
  l.q_min = kDegToRad * q_min_deg;
  l.q_max = kDegToRad * q_max_deg;
  l.mass = read_positive(yaml_get(f, "mass"));
  l.com = yaml_vector(yaml_get(f, "com"), 3);
  l.inertia = read_inertia(yaml_get(f, "inertia"));
  l.tau_max = read_positive(yaml_get(f, "tau_max"));
  l.qd_max = read_positive(yaml_get(f, "qd_max"));
  l.qdd_max = read_positive(yaml_get(f, "qdd_max"));
  if (auto a = yaml_find(f, "armature")) {
    l.armature = yaml_scalar(*a);
    if (!(l.armature >= 0.0)) yaml_fail(*a, fmt::format("must be >= 0, got {}", l.armature));
  }
  return l;
}

ArmModel read_arm(const YamlField& f) {
  yaml_check_keys(f, {"base_rotation_z_deg", "base_offset", "links"});
  ArmModel arm;
  arm.base_rotation_z = kDegToRad * yaml_scalar(yaml_get(f, "base_rotation_z_deg"));
  if (auto off = yaml_find(f, "base_offset")) arm.base_offset = yaml_vector(*off, 3);
  const YamlField links = yaml_get(f, "links");
  const std::size_t k = yaml_size(links);
  if (k == 0) yaml_fail(links, "needs at least one link");
  if (k > static_cast<std::size_t>(kMaxArmDof))
    yaml_fail(links,
              fmt::format("at most {} links (the flight code's joint arrays are fixed-size), got {}", kMaxArmDof, k));
  for (std::size_t i = 0; i < k; ++i) arm.links.push_back(read_link(yaml_at(links, i)));
  return arm;
}

AdaptiveSpec read_adaptive(const YamlField& f, const HoverModel& h) {
  yaml_check_keys(f, {"gamma", "epsilon_mu", "bound_relaxation", "predictor_gain", "filter"});
  AdaptiveSpec a;
  a.gamma = read_positive(yaml_get(f, "gamma"));
  a.epsilon_mu = read_positive(yaml_get(f, "epsilon_mu"));
  if (auto r = yaml_find(f, "bound_relaxation")) {
    a.bound_relaxation = yaml_scalar(*r);
    if (!(a.bound_relaxation >= 1.0))
      yaml_fail(*r, fmt::format("must be at least 1 (it enlarges the disturbance bound), got {}", a.bound_relaxation));
  }
  if (auto k = yaml_find(f, "predictor_gain")) a.predictor_gain = read_nonnegative(*k);
  const YamlField filter = yaml_get(f, "filter");
  const std::size_t m = h.inputs.size();
  if (filter.node.IsScalar()) {
    if (filter.node.Scalar() != "auto")
      yaml_fail(filter, fmt::format("expected {{num, den}}, {{channels: [...]}} or auto, got '{}'", filter.node.Scalar()));
    a.filter_auto = true;
  } else if (filter.node.IsMap() && yaml_find(filter, "channels")) {
    yaml_check_keys(filter, {"channels"});
    const YamlField ch = yaml_get(filter, "channels");
    const std::size_t k = yaml_size(ch);
    if (k != m) yaml_fail(ch, fmt::format("needs one channel per input ({}), got {}", m, k));
    for (std::size_t i = 0; i < k; ++i) {
      TransferFunctionSpec tf = read_transfer_function(yaml_at(ch, i));
      a.filter_num.push_back(std::move(tf.num));
      a.filter_den.push_back(std::move(tf.den));
    }
  } else if (filter.node.IsMap()) {
    const TransferFunctionSpec tf = read_transfer_function(filter);
    a.filter_num.assign(m, tf.num);  // C(s) = c(s) I_m as in eq. (36)
    a.filter_den.assign(m, tf.den);
  } else {
    yaml_fail(filter, "expected {num, den}, {channels: [...]} or auto");
  }
  return a;
}

// The farthest any pose of the arm puts its end effector from Sigma_0's origin: each D-H step
// translates by Rz(.) [a cos, a sin, d]-like vectors of length sqrt(a^2 + d^2) (arm_model.h).
double arm_reach(const ArmModel& arm) {
  double r = 0.0;
  for (const ArmLink& l : arm.links) r += std::hypot(l.a, l.d);
  return r;
}

ImpedanceSpec read_impedance(const YamlField& f, const ArmModel& arm) {
  yaml_check_keys(f, {"K_P", "K_D", "tune", "contact_b"});
  ImpedanceSpec s;
  if (auto c = yaml_find(f, "contact_b")) {
    s.contact_b = yaml_vector(*c, 3);
    s.contact_b_line = c->line;
    // A necessary condition only (joint ranges may still exclude the pose): the design's inverse
    // kinematics refuses the rest (design_impedance).
    const double dist = (s.contact_b - arm.base_offset).norm();
    if (dist > arm_reach(arm))
      yaml_fail(*c, fmt::format("out of the arm's reach: {:.4g} m from the arm's base (arm.base_offset), and the arm "
                                "reaches at most {:.4g} m (the sum of its links' sqrt(a^2 + d^2))",
                                dist, arm_reach(arm)));
  }
  auto tune = yaml_find(f, "tune");
  auto kp = yaml_find(f, "K_P");
  auto kd = yaml_find(f, "K_D");
  if (kp || kd || !tune) {
    s.K_P = read_gain3(yaml_get(f, "K_P"));
    s.K_D = read_gain3(yaml_get(f, "K_D"));
    s.has_gains = true;
  }
  if (tune) {
    yaml_check_keys(*tune, {"F_max", "zeta_min", "zeta_max", "approach_speed", "settling_time_max", "K_P_max",
                            "K_D_max"});
    ImpedanceTune t;
    auto opt = [&](const char* key, std::optional<double>& out) {
      if (auto v = yaml_find(*tune, key)) out = read_positive(*v);
    };
    opt("F_max", t.F_max);
    opt("zeta_min", t.zeta_min);
    opt("zeta_max", t.zeta_max);
    opt("approach_speed", t.approach_speed);
    opt("settling_time_max", t.settling_time_max);
    opt("K_P_max", t.K_P_max);
    opt("K_D_max", t.K_D_max);
    if (t.zeta_min && t.zeta_max && *t.zeta_max < *t.zeta_min)
      yaml_fail(yaml_get(*tune, "zeta_max"), fmt::format("zeta_max = {} is below zeta_min = {}", *t.zeta_max, *t.zeta_min));
    s.tune = t;
  }
  return s;
}

Environment read_environment(const YamlField& f) {
  yaml_check_keys(f, {"k_wall", "wall_damping"});
  Environment e;
  e.k_wall = read_positive(yaml_get(f, "k_wall"));
  if (auto c = yaml_find(f, "wall_damping")) e.wall_damping = read_nonnegative(*c);
  return e;
}

VehicleParams read_vehicle(const YamlField& f) {
  yaml_check_keys(f, {"m_total", "m_b", "I_b", "p_cd", "duct_radius", "blades_per_disc", "blade_chord",
                      "blade_root_attack_deg", "max_grasp_mass"});
  VehicleParams v;
  v.m_total = read_positive(yaml_get(f, "m_total"));
  const YamlField mb = yaml_get(f, "m_b");
  v.m_b = read_positive(mb);
  if (!(v.m_b < v.m_total))
    yaml_fail(mb, fmt::format("platform mass m_b = {} must be below m_total = {}", v.m_b, v.m_total));
  v.I_b = read_inertia(yaml_get(f, "I_b"));
  if (auto x = yaml_find(f, "p_cd")) v.p_cd = read_positive(*x);
  if (auto x = yaml_find(f, "duct_radius")) v.duct_radius = read_positive(*x);
  if (auto x = yaml_find(f, "blades_per_disc")) {
    v.blades_per_disc = yaml_int(*x);
    if (v.blades_per_disc < 1) yaml_fail(*x, fmt::format("must be positive, got {}", v.blades_per_disc));
  }
  if (auto x = yaml_find(f, "blade_chord")) v.blade_chord = read_positive(*x);
  if (auto x = yaml_find(f, "blade_root_attack_deg")) v.blade_root_attack = kDegToRad * yaml_scalar(*x);
  if (auto x = yaml_find(f, "max_grasp_mass")) v.max_grasp_mass = read_nonnegative(*x);
  return v;
}

Requirements read_requirements(const YamlField& f) {
  yaml_check_keys(f, {"disk_margin", "time_delay_margin_s", "spectral_abscissa_max"});
  Requirements r;
  r.disk_margin = read_disk_margin(yaml_get(f, "disk_margin"));
  if (auto x = yaml_find(f, "time_delay_margin_s")) r.time_delay_margin_s = read_positive(*x);
  if (auto x = yaml_find(f, "spectral_abscissa_max")) {
    const double a = yaml_scalar(*x);
    if (!(a < 0.0)) yaml_fail(*x, fmt::format("must be negative (a stability margin), got {}", a));
    r.spectral_abscissa_max = a;
  }
  return r;
}

Implementation read_implementation(const YamlField& f) {
  yaml_check_keys(f, {"rate_hz", "input_delay_s", "plant_rate_hz"});
  Implementation im;
  im.rate_hz = read_positive(yaml_get(f, "rate_hz"));
  if (auto x = yaml_find(f, "input_delay_s")) im.input_delay_s = read_nonnegative(*x);
  const YamlField pr = yaml_get(f, "plant_rate_hz");
  im.plant_rate_hz = read_positive(pr);
  if (im.plant_rate_hz < im.rate_hz)
    yaml_fail(pr, fmt::format("plant_rate_hz = {} is below the controller's rate_hz = {}", im.plant_rate_hz, im.rate_hz));
  return im;
}

Frames read_frames(const YamlField& f) {
  yaml_check_keys(f, {"earth", "body", "gravity"});
  Frames fr;
  // A_b of eq. (5) (g enters u' as -g theta and v' as +g phi) is written in these frames.
  if (auto x = yaml_find(f, "earth")) {
    fr.earth = yaml_string(*x);
    if (fr.earth != "NED") yaml_fail(*x, fmt::format("only NED is supported, got '{}'", fr.earth));
  }
  if (auto x = yaml_find(f, "body")) {
    fr.body = yaml_string(*x);
    if (fr.body != "FRD") yaml_fail(*x, fmt::format("only FRD is supported, got '{}'", fr.body));
  }
  if (auto x = yaml_find(f, "gravity")) fr.gravity = read_positive(*x);
  return fr;
}

// hover_model: the section, or the name of a file holding it under its own key hover_model (relative
// to the spec's folder; *included set to its path). An error in that file is reported at the spec's
// line that names it, with the file's own file:line: key in the message.
HoverModel read_hover_model_or_file(const YamlField& f, const std::string& spec_path, std::string* included) {
  if (!f.node.IsScalar()) return read_hover_model(f);
  std::filesystem::path p(yaml_string(f));
  if (p.is_relative()) p = std::filesystem::path(spec_path).parent_path() / p;
  try {
    const YamlField root = yaml_load_file(p.string());
    yaml_check_keys(root, {"hover_model"});
    const YamlField h = yaml_get(root, "hover_model");
    if (h.node.IsScalar()) yaml_fail(h, "the included file must hold the section itself, not name another file");
    *included = p.string();
    return read_hover_model(h);
  } catch (const InputError& e) {
    yaml_fail(f, fmt::format("in the included file: {}", e.what()));
  }
}

}  // namespace

Spec load_spec(const std::string& path) {
  const YamlField root = yaml_load_file(path);
  if (root.node.IsNull()) throw InputError(path, 0, "<document>", "empty document: expected a map of spec sections");
  yaml_check_keys(root, {"name", "hover_model", "inner_loop", "arm", "adaptive", "impedance", "environment",
                         "vehicle", "requirements", "implementation", "frames"});
  Spec s;
  s.file = path;
  if (auto x = yaml_find(root, "name")) s.name = yaml_safe_name(*x);
  s.hover_model = read_hover_model_or_file(yaml_get(root, "hover_model"), path, &s.hover_model_file);
  s.inner_loop = read_inner_loop(yaml_get(root, "inner_loop"), s.hover_model);
  const YamlField arm = yaml_get(root, "arm");
  s.arm = read_arm(arm);
  s.adaptive = read_adaptive(yaml_get(root, "adaptive"), s.hover_model);
  s.impedance = read_impedance(yaml_get(root, "impedance"), s.arm);
  s.environment = read_environment(yaml_get(root, "environment"));
  s.vehicle = read_vehicle(yaml_get(root, "vehicle"));
  s.requirements = read_requirements(yaml_get(root, "requirements"));
  s.implementation = read_implementation(yaml_get(root, "implementation"));
  if (auto x = yaml_find(root, "frames")) s.frames = read_frames(*x);

  // Mass bookkeeping of Table 1: the arm is everything that is not the platform.
  double arm_mass = 0.0;
  for (const auto& l : s.arm.links) arm_mass += l.mass;
  const double expected = s.vehicle.m_total - s.vehicle.m_b;
  // 1e-9 m_total: far above the round-off of summing a few decimals, far below any real mass.
  if (std::abs(arm_mass - expected) > 1e-9 * s.vehicle.m_total)
    yaml_fail(yaml_get(arm, "links"),
              fmt::format("link masses sum to {} kg but vehicle.m_total - vehicle.m_b = {} kg", arm_mass, expected));
  return s;
}

const char* to_string(HoverReading r) { return r == HoverReading::vehicle ? "vehicle" : "platform"; }

std::vector<int> output_indices(const HoverModel& model) {
  std::vector<int> idx;
  idx.reserve(model.outputs.size());
  for (const auto& name : model.outputs) {
    const auto it = std::find(model.states.begin(), model.states.end(), name);
    if (it == model.states.end())
      throw std::invalid_argument(fmt::format("output_indices: output '{}' is not a state", name));
    idx.push_back(static_cast<int>(it - model.states.begin()));
  }
  return idx;
}

Eigen::MatrixXd output_matrix(const HoverModel& model) {
  const std::vector<int> idx = output_indices(model);
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(idx.size()),
                                            static_cast<Eigen::Index>(model.states.size()));
  for (std::size_t i = 0; i < idx.size(); ++i) C(static_cast<Eigen::Index>(i), idx[i]) = 1.0;
  return C;
}

}  // namespace amcgen
