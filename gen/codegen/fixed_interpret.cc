#include "codegen/fixed_interpret.h"

#include <stdexcept>

#include "partials/primitives.hpp"

namespace amcgen::codegen {

namespace fx = amc::fx;

FixedInterpreter::FixedInterpreter(const Program& p) : p_(p), plan_(fixed_plan(p)), v_(p.signals.size(), 0) { init(); }

void FixedInterpreter::init() {
  for (int s : p_.states) v_[static_cast<std::size_t>(s)] = fx::from_f64(p_[s].init, p_[s].frac);
}

namespace {

// The generated code writes bias + t_0 + t_1 + ...: exact integer additions, so the order is free.
std::int32_t eval_sum(const FixedOp& f, const Op& op, const std::vector<std::int32_t>& v) {
  if (f.constant) return f.value;
  fx::acc a = fx::bias(f.bias);
  for (std::size_t k = 0; k < op.terms.size(); ++k) {
    const Term& t = op.terms[k];
    const FixedTerm& ft = f.terms[k];
    const std::int32_t x = v[static_cast<std::size_t>(t.a)];
    if (!ft.product) a = a + fx::lin(ft.coef, x, ft.shift);
    else if (ft.coef > 0) a = a + fx::mul(x, v[static_cast<std::size_t>(t.b)], ft.shift);
    else a = a + fx::nmul(x, v[static_cast<std::size_t>(t.b)], ft.shift);
  }
  return fx::round_sat(a, f.round_shift);
}

}  // namespace

void FixedInterpreter::step(const std::vector<std::int32_t>& inputs) {
  if (inputs.size() != p_.inputs.size()) throw std::invalid_argument("FixedInterpreter::step: wrong number of inputs");
  for (std::size_t i = 0; i < p_.inputs.size(); ++i) v_[static_cast<std::size_t>(p_.inputs[i])] = inputs[i];
  auto at = [&](int s) { return v_[static_cast<std::size_t>(s)]; };
  for (std::size_t k = 0; k < p_.ops.size(); ++k) {
    const Op& op = p_.ops[k];
    const FixedOp& f = plan_[k];
    std::int32_t y = 0;
    switch (op.kind) {
      case OpKind::sum: y = eval_sum(f, op, v_); break;
      case OpKind::div: y = fx::div(at(op.a), at(op.b), f.shift); break;
      case OpKind::sqrt: y = fx::sqrt(at(op.a), f.shift); break;
      case OpKind::sin: y = fx::sin(at(op.a), f.fa, f.fy); break;
      case OpKind::cos: y = fx::cos(at(op.a), f.fa, f.fy); break;
      case OpKind::wrap: y = fx::wrap(at(op.a), f.fa, f.fy); break;
      case OpKind::min: y = fx::min(at(op.a), f.fa, at(op.b), f.fb, f.fy); break;
      case OpKind::max: y = fx::max(at(op.a), f.fa, at(op.b), f.fb, f.fy); break;
      case OpKind::select:
        if (p_[op.y].type == SignalType::flag) y = at(op.c) != 0 ? at(op.a) : at(op.b);
        else y = at(op.c) != 0 ? fx::conv(at(op.a), f.fa, f.fy) : fx::conv(at(op.b), f.fb, f.fy);
        break;
      case OpKind::less: y = fx::less(at(op.a), f.fa, at(op.b), f.fb) ? 1 : 0; break;
      case OpKind::finite: y = fx::isfinite(at(op.a)) ? 1 : 0; break;
      case OpKind::all: {
        bool r = true;
        for (int s : op.args) r = r && at(s) != 0;
        y = r ? 1 : 0;
        break;
      }
      case OpKind::any: {
        bool r = false;
        for (int s : op.args) r = r || at(s) != 0;
        y = r ? 1 : 0;
        break;
      }
    }
    v_[static_cast<std::size_t>(op.y)] = y;
  }
  for (int s : p_.states) v_[static_cast<std::size_t>(s)] = at(p_[s].next);
}

std::vector<std::int32_t> FixedInterpreter::outputs() const {
  std::vector<std::int32_t> y;
  for (int s : p_.outputs) y.push_back(v_[static_cast<std::size_t>(s)]);
  return y;
}

std::uint32_t FixedInterpreter::status() const {
  std::uint32_t w = 0;
  for (const auto& b : p_.status)
    if (v_[static_cast<std::size_t>(b.flag)] != 0) w |= 1u << b.bit;
  return w;
}

std::vector<std::int32_t> FixedInterpreter::states() const {
  std::vector<std::int32_t> x;
  for (int s : p_.states) x.push_back(v_[static_cast<std::size_t>(s)]);
  return x;
}

void FixedInterpreter::set_states(const std::vector<std::int32_t>& x) {
  if (x.size() != p_.states.size()) throw std::invalid_argument("FixedInterpreter::set_states: wrong number of states");
  for (std::size_t i = 0; i < p_.states.size(); ++i) v_[static_cast<std::size_t>(p_.states[i])] = x[i];
}

std::vector<std::int32_t> to_raw(const Program& p, const std::vector<int>& signals, const std::vector<double>& x) {
  if (x.size() != signals.size()) throw std::invalid_argument("to_raw: wrong number of values");
  std::vector<std::int32_t> r;
  for (std::size_t i = 0; i < x.size(); ++i) r.push_back(fx::from_f64(x[i], p[signals[i]].frac));
  return r;
}

std::vector<double> to_double(const Program& p, const std::vector<int>& signals, const std::vector<std::int32_t>& raw) {
  if (raw.size() != signals.size()) throw std::invalid_argument("to_double: wrong number of values");
  std::vector<double> x;
  for (std::size_t i = 0; i < raw.size(); ++i) x.push_back(fx::to_f64(raw[i], p[signals[i]].frac));
  return x;
}

}  // namespace amcgen::codegen
