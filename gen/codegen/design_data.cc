#include "codegen/design_data.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "amcgen/model/error.h"
#include "codegen/sha256.h"

namespace amcgen::codegen {
namespace {

using nlohmann::json;

// The JSON reader keeps no positions: the line of a key is that of its first spelling "key": in the
// text after its parent's (good enough to jump to; 0 when not found).
struct Reader {
  std::string file, text;

  int line_of(const std::string& path) const {
    std::size_t pos = 0;
    std::size_t start = 0;
    while (start <= path.size()) {
      const std::size_t dot = path.find('.', start);
      const std::string leaf = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      const std::size_t at = text.find("\"" + leaf + "\"", pos);
      if (at == std::string::npos) return 0;
      pos = at;
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
  }
  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw InputError(file, line_of(key), key, why);
  }
  const json& at(const json& j, const std::string& parent, const std::string& key) const {
    const std::string path = parent.empty() ? key : parent + "." + key;
    if (!j.is_object() || !j.contains(key)) fail(path, "missing (design.json written by another amcgen version?)");
    return j.at(key);
  }
  double number(const json& j, const std::string& path) const {
    if (!j.is_number()) fail(path, "is not a number");
    const double x = j.get<double>();
    if (!std::isfinite(x)) fail(path, "is not finite");
    return x;
  }
  double num(const json& j, const std::string& parent, const std::string& key) const {
    return number(at(j, parent, key), parent.empty() ? key : parent + "." + key);
  }
  Mat matrix(const json& j, const std::string& path, long rows = -1, long cols = -1) const {
    if (!j.is_array()) fail(path, "is not a matrix (a list of rows)");
    Mat m;
    for (const json& r : j) {
      if (!r.is_array()) fail(path, "is not a matrix (a list of rows)");
      std::vector<double> row;
      for (const json& x : r) row.push_back(number(x, path));
      if (!m.empty() && row.size() != m[0].size()) fail(path, "has rows of different lengths");
      m.push_back(row);
    }
    if ((rows >= 0 && static_cast<long>(m.size()) != rows) ||
        (cols >= 0 && (m.empty() ? 0 : static_cast<long>(m[0].size())) != cols))
      fail(path, "is " + std::to_string(m.size()) + " x " + std::to_string(m.empty() ? 0 : m[0].size()) +
                     ", expected " + std::to_string(rows) + " x " + std::to_string(cols));
    return m;
  }
  Mat mat(const json& j, const std::string& parent, const std::string& key, long rows = -1, long cols = -1) const {
    return matrix(at(j, parent, key), parent + "." + key, rows, cols);
  }
  template <std::size_t N>
  std::array<double, N> vec(const json& j, const std::string& parent, const std::string& key) const {
    const json& v = at(j, parent, key);
    const std::string path = parent + "." + key;
    if (!v.is_array() || v.size() != N) fail(path, "is not a list of " + std::to_string(N) + " numbers");
    std::array<double, N> a{};
    for (std::size_t i = 0; i < N; ++i) a[i] = number(v[i], path);
    return a;
  }
  std::vector<std::string> names(const json& j, const std::string& key) const {
    const json& v = at(j, "", key);
    if (!v.is_array()) fail(key, "is not a list of names");
    std::vector<std::string> out;
    for (const json& x : v) {
      if (!x.is_string()) fail(key, "is not a list of names");
      out.push_back(x.get<std::string>());
    }
    return out;
  }
  Realisation realisation(const json& j, const std::string& path, long inputs, long outputs) const {
    Realisation r;
    r.A = matrix(at(j, path, "A"), path + ".A");
    const long n = static_cast<long>(r.A.size());
    if (n > 0 && static_cast<long>(r.A[0].size()) != n) fail(path + ".A", "is not square");
    r.B = mat(j, path, "B", n, inputs);
    r.C = mat(j, path, "C", outputs, n);
    r.D = mat(j, path, "D", outputs, inputs);
    return r;
  }
};

std::string failed_checks(const json& j) {
  std::string s;
  if (j.contains("conditions") && j["conditions"].is_array())
    for (const json& c : j["conditions"])
      if (c.is_object() && c.value("holds", true) == false)
        s += "\n  " + c.value("name", std::string("?")) + " (" + c.value("channel", std::string("?")) + "): " +
             c.value("why", std::string());
  return s;
}

void read_platform(const Reader& r, const json& j, DesignData& d) {
  d.states = r.names(j, "states");
  d.inputs = r.names(j, "inputs");
  d.outputs = r.names(j, "outputs");
  if (d.states.size() != 9 || d.inputs.size() != 4 || d.outputs.size() != 4)
    r.fail("states", "the generator needs the hover model of eq. (5): 9 states, 4 inputs, 4 outputs");
  for (std::size_t i = 0; i < d.outputs.size(); ++i) {
    const auto it = std::find(d.states.begin(), d.states.end(), d.outputs[i]);
    if (it == d.states.end()) r.fail("outputs", "'" + d.outputs[i] + "' is not a state");
    d.output_index.push_back(static_cast<int>(it - d.states.begin()));
  }
  const long n = 9, m = 4;
  d.K = r.mat(r.at(j, "", "inner_loop"), "inner_loop", "K", m, n);
  d.K_des = r.matrix(r.at(j, "", "K_des"), "K_des", m, m);
  d.P = r.mat(r.at(j, "", "lyapunov"), "lyapunov", "P", n, n);
  d.Gamma = r.num(r.at(j, "", "adaptive"), "adaptive", "gamma");
  d.epsilon_mu = r.num(r.at(j, "", "adaptive"), "adaptive", "epsilon_mu");
  d.M = r.num(r.at(j, "", "disturbance_bound"), "disturbance_bound", "M");
  const json& im = r.at(j, "", "implementation");
  d.Ts = r.num(im, "implementation", "Ts");
  d.rate_hz = 1.0 / d.Ts;
  d.Phi = r.mat(im, "implementation", "Phi", n, n);
  d.G_u = r.mat(im, "implementation", "G_u", n, m);
  d.G_mu = r.mat(im, "implementation", "G_mu", n, n);
  // Written since the predictor's error feedback (eq. (16) with -k_sp (eta_hat - eta)); a design.json from
  // before it has the paper's predictor, G_eta = 0.
  d.G_eta = im.contains("G_eta") ? r.mat(im, "implementation", "G_eta", n, n)
                                 : Mat(static_cast<std::size_t>(n), std::vector<double>(static_cast<std::size_t>(n), 0.0));
  d.CK_d = r.realisation(r.at(im, "implementation", "CK_d"), "implementation.CK_d", m, m);
  d.CF_d = r.realisation(r.at(im, "implementation", "CF_d"), "implementation.CF_d", n, m);
  const json& ol = r.at(im, "implementation", "outer_loop");
  d.K_p = r.vec<3>(ol, "implementation.outer_loop", "K_p");
  d.K_d = r.vec<3>(ol, "implementation.outer_loop", "K_d");
  d.K_psi = r.num(ol, "implementation.outer_loop", "K_psi");
}

std::array<std::array<double, 3>, 3> mat3(const Reader& r, const json& j, const std::string& parent,
                                          const std::string& key) {
  const Mat m = r.mat(j, parent, key, 3, 3);
  std::array<std::array<double, 3>, 3> a{};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) a[i][k] = m[i][k];
  return a;
}

void read_arm(const Reader& r, const json& j, DesignData& d) {
  const json& arm = r.at(j, "", "arm");
  d.base_rotation_z = r.num(arm, "arm", "base_rotation_z");
  d.base_offset = r.vec<3>(arm, "arm", "base_offset");
  const json& links = r.at(arm, "arm", "links");
  if (!links.is_array() || links.size() != 3)
    r.fail("arm.links", "the impedance law of eq. (38) needs a 3-DOF arm");
  for (std::size_t i = 0; i < links.size(); ++i) {
    const std::string p = "arm.links";
    LinkData L;
    L.a = r.num(links[i], p, "a");
    L.alpha = r.num(links[i], p, "alpha");
    L.d = r.num(links[i], p, "d");
    L.theta_offset = r.num(links[i], p, "theta_offset");
    L.q_min = r.num(links[i], p, "q_min");
    L.q_max = r.num(links[i], p, "q_max");
    L.mass = r.num(links[i], p, "mass");
    L.tau_max = r.num(links[i], p, "tau_max");
    L.qd_max = r.num(links[i], p, "qd_max");
    L.armature = r.num(links[i], p, "armature");
    L.com = r.vec<3>(links[i], p, "com");
    L.inertia = mat3(r, links[i], p, "inertia");
    d.links.push_back(L);
  }
  const json& imp = r.at(j, "", "impedance");
  d.K_P = mat3(r, imp, "impedance", "K_P");
  d.K_D = mat3(r, imp, "impedance", "K_D");
  const json& law = r.at(j, "", "impedance_law");
  d.dls_w0 = r.num(law, "impedance_law", "dls_w0");
  d.dls_lambda_max = r.num(law, "impedance_law", "dls_lambda_max");
  d.stop_stiffness = r.num(law, "impedance_law", "stop_stiffness");
  const json& pid = r.at(j, "", "joint_pid");
  d.pid_K_p = r.vec<3>(pid, "joint_pid", "K_p");
  d.pid_K_i = r.vec<3>(pid, "joint_pid", "K_i");
  d.pid_K_d = r.vec<3>(pid, "joint_pid", "K_d");
  d.gravity = r.num(r.at(j, "", "frames"), "frames", "gravity");
}

}  // namespace

DesignData read_design(const std::string& path) {
  Reader r;
  r.file = path;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot read the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  r.text = ss.str();
  json j;
  try {
    j = json::parse(r.text);
  } catch (const json::parse_error& e) {
    const std::size_t at = std::min<std::size_t>(e.byte, r.text.size());
    const int line = 1 + static_cast<int>(std::count(r.text.begin(), r.text.begin() + static_cast<long>(at), '\n'));
    throw InputError(path, line, "", std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) r.fail("", "is not a JSON object");
  const json& verdict = r.at(j, "", "verdict");
  if (!verdict.is_string()) r.fail("verdict", "is not \"pass\" or \"fail\"");
  if (verdict.get<std::string>() != "pass")
    throw DesignFailed(path + ": the design's verdict is \"" + verdict.get<std::string>() +
                       "\": no code is generated from a design that fails its checks" + failed_checks(j));
  DesignData d;
  d.file = path;
  d.sha256 = sha256_hex(r.text);
  const json& spec = r.at(j, "", "spec");
  if (!r.at(spec, "spec", "name").is_string()) r.fail("spec.name", "is not a string");
  d.name = spec["name"].get<std::string>();
  d.text = r.text;
  if (!r.at(spec, "spec", "text").is_string()) r.fail("spec.text", "is not a string");
  d.spec_text = spec["text"].get<std::string>();
  read_platform(r, j, d);
  read_arm(r, j, d);
  return d;
}

}  // namespace amcgen::codegen
