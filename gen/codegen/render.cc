#include "codegen/render.h"

#include <cmath>
#include <cstdio>
#include <kainjow/mustache.hpp>
#include <set>
#include <type_traits>
#include <stdexcept>

#include "codegen/formats.h"
#include "codegen/runtime_target.h"
#include "partials/primitives.hpp"

namespace amcgen::codegen {

namespace mstch = kainjow::mustache;

std::string numeric_name(Numeric n) {
  switch (n) {
    case Numeric::float64: return "double";
    case Numeric::float32: return "float32";
    case Numeric::fixed32: return "fixed32";
  }
  return "?";
}

Numeric numeric_from_name(const std::string& s) {
  if (s == "double") return Numeric::float64;
  if (s == "float32") return Numeric::float32;
  if (s == "fixed32") return Numeric::fixed32;
  throw std::invalid_argument("unknown numeric type '" + s + "' (known: double, float32, fixed32)");
}

namespace {

// A mustache context that refuses a name it cannot resolve: a template never renders a missing value
// as an empty string. Names are plain (no dotted paths).
class StrictContext : public mstch::basic_context<std::string> {
 public:
  StrictContext(const mstch::data* root, std::string name) : name_(std::move(name)) { push(root); }
  void push(const mstch::data* d) override { items_.insert(items_.begin(), d); }
  void pop() override { items_.erase(items_.begin()); }
  const mstch::data* get(const std::string& name) const override {
    if (name == ".") return items_.front();
    for (const auto* item : items_)
      if (const auto* v = item->get(name)) return v;
    throw std::runtime_error("template " + name_ + ": no value for '" + name + "'");
  }
  const mstch::data* get_partial(const std::string& name) const override { return get(name); }

 private:
  std::vector<const mstch::data*> items_;
  std::string name_;
};

}  // namespace

std::string render_strict(const std::string& template_name, const std::string& text, const void* data) {
  mstch::mustache tmpl(text);
  if (!tmpl.is_valid()) throw std::runtime_error("template " + template_name + ": " + tmpl.error_message());
  tmpl.set_custom_escape([](const std::string& s) { return s; });  // C++, not HTML
  StrictContext ctx(static_cast<const mstch::data*>(data), template_name);
  std::string out = tmpl.render(ctx);
  if (!tmpl.is_valid()) throw std::runtime_error("template " + template_name + ": " + tmpl.error_message());
  return out;
}

Program prune_program(const Program& p) {
  std::vector<bool> live(p.signals.size(), false);
  auto mark = [&](int s) {
    if (s >= 0) live[static_cast<std::size_t>(s)] = true;
  };
  for (int s : p.outputs) mark(s);
  for (const auto& b : p.status) mark(b.flag);
  for (int s : p.states) mark(p[s].next);
  for (auto it = p.ops.rbegin(); it != p.ops.rend(); ++it) {
    if (!live[static_cast<std::size_t>(it->y)]) continue;
    for (const Term& t : it->terms) {
      mark(t.a);
      mark(t.b);
    }
    mark(it->a);
    mark(it->b);
    mark(it->c);
    for (int s : it->args) mark(s);
  }
  Program q = p;
  q.ops.clear();
  std::string pending;
  for (const Op& op : p.ops) {
    if (!live[static_cast<std::size_t>(op.y)]) {
      if (!op.section.empty()) pending = op.section;  // keep the heading for the next live op
      continue;
    }
    Op o = op;
    if (o.section.empty() && !pending.empty()) o.section = pending;
    pending.clear();
    q.ops.push_back(o);
  }
  check_program(q);
  return q;
}

namespace {

std::string literal(double c, Numeric n) {
  char buf[64];
  if (n == Numeric::float32) {
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(static_cast<float>(c)));
  } else {
    std::snprintf(buf, sizeof buf, "%.17g", c);
  }
  std::string s = buf;
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  if (n == Numeric::float32) s += "f";
  return s;
}

// A field of a C struct: consecutive signals base_0, base_1, ... form an array.
struct Field {
  std::string field;
  int count = 1;
  bool is_array = false;
  std::vector<int> signals;
};

std::vector<Field> fields(const Program& p, const std::vector<int>& sigs) {
  std::vector<Field> out;
  for (int s : sigs) {
    const std::string& n = p[s].name;
    const std::size_t us = n.find_last_of('_');
    const bool indexed = us != std::string::npos && us + 1 < n.size() &&
                         n.find_first_not_of("0123456789", us + 1) == std::string::npos;
    const std::string base = indexed ? n.substr(0, us) : n;
    const int index = indexed ? std::stoi(n.substr(us + 1)) : -1;
    if (indexed && !out.empty() && out.back().is_array && out.back().field == base && index == out.back().count) {
      out.back().count++;
      out.back().signals.push_back(s);
      continue;
    }
    Field f;
    f.field = base;
    f.is_array = indexed && index == 0;
    if (indexed && index != 0) f.field = n;  // an index without its predecessors: a scalar of its own
    f.signals = {s};
    out.push_back(f);
  }
  return out;
}

std::string describe(const std::string& field) {
  static const std::map<std::string, std::string> d = {
      {"p_n", "platform position, earth frame (NED), m"},
      {"Phi", "ZYX Euler angles phi, theta, psi, rad"},
      {"v_b", "body-frame velocity u, v, w, m/s"},
      {"w_b", "body rates p, q, r, rad/s"},
      {"q", "joint angles, rad"},
      {"qd", "joint rates, rad/s"},
      {"p_d", "platform position reference, earth frame, m"},
      {"v_d", "platform velocity feed-forward, earth frame, m/s"},
      {"psi_d", "yaw reference, rad"},
      {"q_d", "joint angle reference (joint PID), rad"},
      {"qd_d", "joint rate reference (joint PID), rad/s"},
      {"p_e_d", "end-effector reference: earth-frame target (arm_earth) or body frame, m"},
      {"pd_e_d", "its rate, m/s"},
      {"pdd_e_d", "body-frame acceleration feed-forward, m/s^2"},
      {"adaptive", "1: the adaptive loop of Sec. 3.2; 0: the basic loop"},
      {"impedance", "1: the impedance law (38); 0: the joint PID"},
      {"arm_earth", "1: p_e_d, pd_e_d are an earth-frame target (drift compensation applied)"},
      {"arm_ref_held", "1: the mission holds its last reachable arm reference (status bit ARM_REF_HELD)"},
      {"u_b", "u_alt, u_rol, u_pit, u_yaw in [-1, 1]"},
      {"tau", "joint torques, N m"},
      {"started", "the predictor has been started from a measurement"},
      {"eta_hat", "state predictor eta_hat, eq. (16)"},
      {"mu_hat", "disturbance estimate mu_hat, eqs. (18)-(20)"},
      {"x_ck", "state of (C K_des)_d"},
      {"x_cf", "state of (C F)_d"},
      {"pid_integral", "joint PID integral, rad s"},
  };
  const auto it = d.find(field);
  return it == d.end() ? "" : it->second;
}

const std::set<std::string>& reserved() {
  static const std::set<std::string> r = {"s", "in", "out", "i", "o", "x", "status", "amc_real"};
  return r;
}

mstch::list struct_list(const std::vector<Field>& fs) {
  mstch::list l;
  for (const Field& f : fs) {
    mstch::data d;
    d.set("field", f.field);
    d.set("is_array", f.is_array);
    d.set("count", std::to_string(f.count));
    d.set("comment", describe(f.field));
    l.push_back(d);
  }
  return l;
}

// One entry per scalar of the fields: access, flat index, the signal's name, its format.
mstch::list scalar_list(const Program& p, const std::vector<Field>& fs, Numeric n, bool with_state) {
  mstch::list l;
  int flat = 0;
  for (const Field& f : fs)
    for (std::size_t k = 0; k < f.signals.size(); ++k) {
      const Signal& s = p[f.signals[k]];
      mstch::data d;
      d.set("field", f.field);
      d.set("is_array", f.is_array);
      d.set("index", std::to_string(k));
      d.set("flat", std::to_string(flat++));
      d.set("name", s.name);
      d.set("frac", std::to_string(s.frac));
      if (with_state) {
        d.set("init", n == Numeric::fixed32 ? std::to_string(amc::fx::from_f64(s.init, s.frac)) : literal(s.init, n));
        d.set("next", p[s.next].name);
      }
      l.push_back(d);
    }
  return l;
}

// The fixed32 branch of an operation: raw constants, shifts and fractions (formats.h).
void fixed_item(mstch::data& d, const Program& p, const Op& op, const FixedOp& f) {
  const char* kinds[] = {"fx_sum", "fx_const", "fx_div", "fx_sqrt", "fx_angle", "fx_finite", "fx_minmax",
                         "fx_select", "fx_select_flag", "fx_less"};
  for (const char* k : kinds) d.set(k, false);
  d.set("fa", std::to_string(f.fa));
  d.set("fb", std::to_string(f.fb));
  d.set("fy", std::to_string(f.fy));
  d.set("shift", std::to_string(f.shift));
  d.set("round_shift", std::to_string(f.round_shift));
  d.set("value", p[op.y].type == SignalType::flag ? (f.value != 0 ? "true" : "false") : std::to_string(f.value));
  mstch::list terms;
  auto term = [&](const std::string& lead) {
    mstch::data t;
    t.set("lead", lead);
    for (const char* k : {"is_bias", "is_lin", "is_mul"}) t.set(k, false);
    for (const char* k : {"bias", "coef", "a", "b", "shift", "fn"}) t.set(k, "");
    return t;
  };
  if (op.kind == OpKind::sum && !f.constant) {
    if (f.bias != 0) {
      mstch::data t = term("");
      t.set("is_bias", true);
      t.set("bias", std::to_string(static_cast<long long>(f.bias)) + "LL");
      terms.push_back(t);
    }
    for (std::size_t k = 0; k < op.terms.size(); ++k) {
      const FixedTerm& ft = f.terms[k];
      mstch::data t = term(terms.empty() ? "" : " + ");
      t.set(ft.product ? "is_mul" : "is_lin", true);
      t.set("fn", ft.coef > 0 ? "mul" : "nmul");
      t.set("coef", std::to_string(ft.coef));
      t.set("a", p[op.terms[k].a].name);
      t.set("b", op.terms[k].b >= 0 ? p[op.terms[k].b].name : "");
      t.set("shift", std::to_string(ft.shift));
      terms.push_back(t);
    }
  }
  d.set("fx_terms", terms);
  switch (op.kind) {
    case OpKind::sum: d.set("fx_sum", true); d.set("fx_const", f.constant); break;
    case OpKind::div: d.set("fx_div", true); break;
    case OpKind::sqrt: d.set("fx_sqrt", true); break;
    case OpKind::sin:
    case OpKind::cos:
    case OpKind::wrap: d.set("fx_angle", true); break;
    case OpKind::finite: d.set("fx_finite", true); break;
    case OpKind::min:
    case OpKind::max: d.set("fx_minmax", true); break;
    case OpKind::select: d.set(p[op.y].type == SignalType::flag ? "fx_select_flag" : "fx_select", true); break;
    case OpKind::less: d.set("fx_less", true); break;
    case OpKind::all:
    case OpKind::any: break;
  }
}

mstch::data op_item(const Program& p, const Op& op, Numeric n, const FixedOp* fixed) {
  mstch::data d;
  const char* kinds[] = {"is_sum", "is_unary", "is_binary", "is_div", "is_select", "is_less", "is_all", "is_any"};
  for (const char* k : kinds) d.set(k, false);
  d.set("has_section", !op.section.empty());
  d.set("section", op.section);
  const Signal& y = p[op.y];
  d.set("y", y.name);
  d.set("decl", y.type == SignalType::flag ? "bool" : "amc_real");
  auto name = [&](int s) { return s >= 0 ? p[s].name : std::string(); };
  d.set("a", name(op.a));
  d.set("b", name(op.b));
  d.set("c", name(op.c));
  d.set("has_b", op.b >= 0);
  d.set("fn", "");
  mstch::list args;
  for (std::size_t k = 0; k < op.args.size(); ++k) {
    mstch::data a;
    a.set("name", p[op.args[k]].name);
    a.set("first", k == 0);
    args.push_back(a);
  }
  d.set("args", args);
  mstch::list terms;
  switch (op.kind) {
    case OpKind::sum: {
      d.set("is_sum", true);
      const bool lead_bias = op.bias != 0.0 || op.terms.empty();
      if (lead_bias) {
        mstch::data t;
        t.set("lead", "");
        t.set("has_coef", false);
        t.set("coef", "");
        t.set("a", y.type == SignalType::flag ? (op.bias != 0.0 ? "true" : "false") : literal(op.bias, n));
        t.set("has_b", false);
        t.set("b", "");
        terms.push_back(t);
      }
      for (std::size_t k = 0; k < op.terms.size(); ++k) {
        const Term& tm = op.terms[k];
        const bool first = k == 0 && !lead_bias;
        const bool neg = tm.coef < 0.0;
        mstch::data t;
        t.set("lead", first ? (neg ? "-" : "") : (neg ? " - " : " + "));
        const double mag = std::fabs(tm.coef);
        const bool unit = mag == 1.0;
        // A negative first linear term keeps its coefficient's sign in the literal, (-c) * x, which is
        // bit-identical to -(c * x).
        t.set("has_coef", !unit);
        t.set("coef", unit ? "" : literal(mag, n));
        t.set("a", p[tm.a].name);
        t.set("has_b", tm.b >= 0);
        t.set("b", tm.b >= 0 ? p[tm.b].name : "");
        terms.push_back(t);
      }
      break;
    }
    case OpKind::div: d.set("is_div", true); break;
    case OpKind::sqrt: d.set("is_unary", true); d.set("fn", "sqrt_nonneg"); break;
    case OpKind::sin: d.set("is_unary", true); d.set("fn", "sin"); break;
    case OpKind::cos: d.set("is_unary", true); d.set("fn", "cos"); break;
    case OpKind::wrap: d.set("is_unary", true); d.set("fn", "wrap"); break;
    case OpKind::finite: d.set("is_unary", true); d.set("fn", "isfinite"); d.set("decl", "bool"); break;
    case OpKind::min: d.set("is_binary", true); d.set("fn", "min"); break;
    case OpKind::max: d.set("is_binary", true); d.set("fn", "max"); break;
    case OpKind::select: d.set("is_select", true); break;
    case OpKind::less: d.set("is_less", true); break;
    case OpKind::all: d.set("is_all", true); break;
    case OpKind::any: d.set("is_any", true); break;
  }
  d.set("terms", terms);
  if (fixed) fixed_item(d, p, op, *fixed);
  return d;
}

std::string upper(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

std::string banner(const RenderContext& c, const std::string& tmpl, const std::string& prefix) {
  return prefix + " Generated by " + c.generator + " from template " + tmpl + ", design sha256 " + c.design->sha256 +
         ".\n" + prefix + " Do not edit: change the design or the template and run `amcgen generate` again.";
}

mstch::data root_data(const RenderContext& c) {
  const Program& p = *c.program;
  for (const Signal& s : p.signals)
    if (reserved().count(s.name)) throw std::logic_error("render: signal name '" + s.name + "' is reserved");
  mstch::data r;
  r.set("numeric", numeric_name(c.numeric));
  r.set("fixed", c.numeric == Numeric::fixed32);
  r.set("real_c_type", c.numeric == Numeric::float64 ? "double" : c.numeric == Numeric::float32 ? "float" : "int32_t");
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.17g", c.design->rate_hz);
  r.set("rate_hz", std::string(rate));
  r.set("design_sha256", c.design->sha256);
  r.set("target", c.target);
  const auto fi = fields(p, p.inputs), fo = fields(p, p.outputs), fs = fields(p, p.states);
  r.set("n_inputs", std::to_string(p.inputs.size()));
  r.set("n_outputs", std::to_string(p.outputs.size()));
  r.set("n_states", std::to_string(p.states.size()));
  r.set("inputs", struct_list(fi));
  r.set("outputs", struct_list(fo));
  r.set("states", struct_list(fs));
  r.set("input_fields", scalar_list(p, fi, c.numeric, false));
  r.set("output_fields", scalar_list(p, fo, c.numeric, false));
  r.set("state_fields", scalar_list(p, fs, c.numeric, true));
  // Loads of the inputs and states the step reads.
  std::vector<bool> used(p.signals.size(), false);
  for (const Op& op : p.ops) {
    for (const Term& t : op.terms) {
      if (t.a >= 0) used[static_cast<std::size_t>(t.a)] = true;
      if (t.b >= 0) used[static_cast<std::size_t>(t.b)] = true;
    }
    for (int s : {op.a, op.b, op.c})
      if (s >= 0) used[static_cast<std::size_t>(s)] = true;
    for (int s : op.args) used[static_cast<std::size_t>(s)] = true;
  }
  auto loads = [&](const std::vector<Field>& fsx) {
    mstch::list l;
    for (const Field& f : fsx)
      for (std::size_t k = 0; k < f.signals.size(); ++k) {
        if (!used[static_cast<std::size_t>(f.signals[k])]) continue;
        mstch::data d;
        d.set("name", p[f.signals[k]].name);
        d.set("field", f.field);
        d.set("is_array", f.is_array);
        d.set("index", std::to_string(k));
        l.push_back(d);
      }
    return l;
  };
  r.set("input_loads", loads(fi));
  r.set("state_loads", loads(fs));
  mstch::list ops;
  const bool fixed = c.numeric == Numeric::fixed32;
  const std::vector<FixedOp> plan = fixed ? fixed_plan(p) : std::vector<FixedOp>();
  for (std::size_t k = 0; k < p.ops.size(); ++k)
    ops.push_back(op_item(p, p.ops[k], c.numeric, fixed ? &plan[k] : nullptr));
  r.set("ops", ops);
  mstch::list fracs;
  using Set = std::pair<const char*, const std::vector<int>*>;
  for (const auto& [set, sigs] : {Set{"IN_", &p.inputs}, Set{"OUT_", &p.outputs}, Set{"STATE_", &p.states}})
    for (int s : *sigs) {
      mstch::data d;
      d.set("macro", upper(std::string(set) + p[s].name));
      d.set("frac", std::to_string(p[s].frac));
      fracs.push_back(d);
    }
  r.set("frac_defines", fracs);
  mstch::list status;
  for (std::size_t i = 0; i < p.status.size(); ++i) {
    const auto& b = p.status[i];
    mstch::data d;
    d.set("upper", upper(b.name));
    d.set("bit", std::to_string(b.bit));
    d.set("mask", std::to_string(1u << b.bit));
    d.set("flag", p[b.flag].name);
    d.set("last", i + 1 == p.status.size());
    status.push_back(d);
  }
  r.set("status", status);
  r.set("primitives", mstch::partial([] { return embedded_templates().at("partials/primitives.hpp"); }));
  return r;
}


// A double as a C++ literal that reads back exactly ("%.17g", ".0" when it looks like an integer).
std::string real_literal(double x) { return literal(x, Numeric::float64); }

template <class T>
std::string joined(const std::vector<T>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += ", ";
    if constexpr (std::is_floating_point_v<T>) s += real_literal(v[i]);
    else s += std::to_string(v[i]);
  }
  return s;
}

// The values of templates/runtime/config.hpp.mustache (runtime_target.h).
void runtime_data(mstch::data& r, const RuntimeTarget& t) {
  r.set("priority", std::to_string(t.priority));
  r.set("cpu", std::to_string(t.cpu));
  r.set("state_timeout_ns", std::to_string(std::llround(t.state_timeout_s * 1e9)) + "LL");
  r.set("overrun_tolerance_ns", std::to_string(std::llround(t.overrun_tolerance_s * 1e9)) + "LL");
  r.set("n_mix", std::to_string(t.mixer.size()));
  r.set("n_joints", std::to_string(t.dxl_ids.size()));
  mstch::list mixer;
  for (const MixerOutput& m : t.mixer) {
    mstch::data d;
    d.set("name", m.name);
    d.set("esc", m.esc ? "true" : "false");
    d.set("channel", std::to_string(m.channel));
    d.set("trim", real_literal(m.trim));
    d.set("min", real_literal(m.min));
    d.set("max", real_literal(m.max));
    for (int k = 0; k < 4; ++k) d.set("u" + std::to_string(k), real_literal(m.u[static_cast<std::size_t>(k)]));
    mixer.push_back(d);
  }
  r.set("mixer", mixer);
  mstch::list joints;
  for (std::size_t j = 0; j < t.dxl_ids.size(); ++j) {
    mstch::data d;
    d.set("j", std::to_string(j));
    joints.push_back(d);
  }
  r.set("joints", joints);
  r.set("pwm_chip", t.pwm_chip);
  r.set("esc_period_ns", std::to_string(t.esc_period_ns) + "LL");
  r.set("esc_min_us", real_literal(t.esc_min_us));
  r.set("esc_max_us", real_literal(t.esc_max_us));
  r.set("esc_disarmed_us", real_literal(t.esc_disarmed_us));
  r.set("esc_idle", real_literal(t.esc_idle));
  r.set("servo_period_ns", std::to_string(t.servo_period_ns) + "LL");
  r.set("servo_min_us", real_literal(t.servo_min_us));
  r.set("servo_max_us", real_literal(t.servo_max_us));
  r.set("rc_dir", t.rc_dir);
  r.set("rc_arm_channel", std::to_string(t.rc_arm_channel));
  r.set("rc_mode_channel", std::to_string(t.rc_mode_channel));
  r.set("rc_arm_us", real_literal(t.rc_arm_us));
  r.set("rc_mode_us", real_literal(t.rc_mode_us));
  r.set("rc_valid_min_us", real_literal(t.rc_valid_min_us));
  r.set("rc_valid_max_us", real_literal(t.rc_valid_max_us));
  r.set("dxl_port", t.dxl_port);
  r.set("dxl_baud", std::to_string(t.dxl_baud));
  r.set("dxl_ids", joined(t.dxl_ids));
  r.set("dxl_timeout_ns", std::to_string(std::llround(t.dxl_timeout_s * 1e9)) + "LL");
  r.set("dxl_current_unit", real_literal(t.dxl_current_unit_A));
  r.set("dxl_torque_constant", real_literal(t.dxl_torque_constant));
  r.set("dxl_current_limit", joined(t.dxl_current_limit));
  r.set("dxl_position_unit", real_literal(t.dxl_position_unit));
  r.set("dxl_velocity_unit", real_literal(t.dxl_velocity_unit));
  r.set("dxl_zero", joined(t.dxl_zero));
  r.set("dxl_sign", joined(t.dxl_sign));
  r.set("hold_pose", joined(t.hold_pose));
  r.set("hold_kp", joined(t.hold_kp));
  r.set("hold_kd", joined(t.hold_kd));
  r.set("state_udp_port", std::to_string(t.state_udp_port));
}

// The flight application's files (templates/runtime/), one template each.
const std::vector<std::pair<std::string, std::string>>& runtime_files() {
  static const std::vector<std::pair<std::string, std::string>> f = {
      {"include/amc/runtime/config.hpp", "runtime/config.hpp.mustache"},
      {"include/amc/runtime/hal.hpp", "runtime/hal.hpp.mustache"},
      {"include/amc/runtime/clock.hpp", "runtime/clock.hpp.mustache"},
      {"include/amc/runtime/mixer.hpp", "runtime/mixer.hpp.mustache"},
      {"include/amc/runtime/pwm_sysfs.hpp", "runtime/pwm_sysfs.hpp.mustache"},
      {"include/amc/runtime/dynamixel.hpp", "runtime/dynamixel.hpp.mustache"},
      {"include/amc/runtime/state_udp.hpp", "runtime/state_udp.hpp.mustache"},
      {"include/amc/runtime/flight.hpp", "runtime/flight.hpp.mustache"},
      {"include/amc/runtime/log.hpp", "runtime/log.hpp.mustache"},
      {"include/amc/runtime/mission.hpp", "runtime/mission.hpp.mustache"},
      {"include/amc/runtime/navio2_hal.hpp", "runtime/navio2_hal.hpp.mustache"},
      {"include/amc/runtime/sitl_hal.hpp", "runtime/sitl_hal.hpp.mustache"},
      {"src/runtime/clock.cpp", "runtime/clock.cpp.mustache"},
      {"src/runtime/mixer.cpp", "runtime/mixer.cpp.mustache"},
      {"src/runtime/pwm_sysfs.cpp", "runtime/pwm_sysfs.cpp.mustache"},
      {"src/runtime/dynamixel.cpp", "runtime/dynamixel.cpp.mustache"},
      {"src/runtime/state_udp.cpp", "runtime/state_udp.cpp.mustache"},
      {"src/runtime/flight.cpp", "runtime/flight.cpp.mustache"},
      {"src/runtime/log.cpp", "runtime/log.cpp.mustache"},
      {"src/runtime/mission.cpp", "runtime/mission.cpp.mustache"},
      {"src/runtime/navio2_hal.cpp", "runtime/navio2_hal.cpp.mustache"},
      {"src/runtime/sitl_hal.cpp", "runtime/sitl_hal.cpp.mustache"},
      {"src/runtime/main.cpp", "runtime/main.cpp.mustache"},
  };
  return f;
}

}  // namespace

std::map<std::string, std::string> render_package(const RenderContext& c) {
  const auto& T = embedded_templates();
  std::map<std::string, std::string> files;
  const std::vector<std::pair<std::string, std::string>> cpp = {
      {"include/amc/controller.hpp", "controller.hpp.mustache"},
      {"include/amc/numeric.hpp", "numeric.hpp.mustache"},
      {"src/controller.cpp", "controller.cpp.mustache"},
      {"test/equiv_runner.cpp", "equiv_runner.cpp.mustache"},
      {"CMakeLists.txt", "package_CMakeLists.txt.mustache"},
  };
  mstch::data root = root_data(c);
  // The flight application, for a target with a runtime.yaml (templates/runtime/).
  const std::optional<RuntimeTarget> rt = load_runtime_target(c.target);
  root.set("runtime", rt.has_value());
  if (rt) {
    runtime_data(root, *rt);
    for (const auto& [path, name] : runtime_files()) {
      root.set("banner", banner(c, "templates/" + name, "//"));
      files[path] = render_strict(name, T.at(name), &root);
    }
  }
  for (const auto& [path, name] : cpp) {
    const bool cmake = path == "CMakeLists.txt";
    root.set("banner", banner(c, "templates/" + name, cmake ? "#" : "//"));
    files[path] = render_strict(name, T.at(name), &root);
  }
  root.set("toolchain", c.toolchain);
  root.set("banner", banner(c, "templates/toolchain.cmake.mustache with targets/" + c.target + "/toolchain.cmake", "#"));
  files["cmake/toolchain.cmake"] = render_strict("toolchain.cmake.mustache", T.at("toolchain.cmake.mustache"), &root);
  return files;
}

}  // namespace amcgen::codegen
