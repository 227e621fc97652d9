// Compiled with -ffp-contract=off (gen/CMakeLists.txt): a fused multiply-add here would break the bit
// equality with the generated code.
#include "codegen/interpret.h"

#include "partials/primitives.hpp"

namespace amcgen::codegen {

template <class Real>
Interpreter<Real>::Interpreter(const Program& p) : p_(p), v_(p.signals.size(), Real(0)) {
  init();
}

template <class Real>
void Interpreter<Real>::init() {
  for (int s : p_.states) v_[static_cast<std::size_t>(s)] = constant_as<Real>(p_[s].init);
}

namespace {

// The renderer writes y = [bias +] t0 + t1 + ...: the same left-to-right evaluation.
template <class Real>
Real eval_sum(const Op& op, const std::vector<Real>& v) {
  auto term = [&](const Term& t) -> Real {
    const Real a = v[static_cast<std::size_t>(t.a)];
    if (t.b >= 0) {
      const Real p = a * v[static_cast<std::size_t>(t.b)];
      return t.coef < 0.0 ? -p : p;
    }
    if (t.coef == 1.0) return a;
    if (t.coef == -1.0) return -a;
    return constant_as<Real>(t.coef) * a;
  };
  std::size_t k = 0;
  Real acc;
  if (op.bias != 0.0 || op.terms.empty()) {
    acc = constant_as<Real>(op.bias);
  } else {
    acc = term(op.terms[0]);
    k = 1;
  }
  for (; k < op.terms.size(); ++k) acc = acc + term(op.terms[k]);
  return acc;
}

}  // namespace

template <class Real>
void Interpreter<Real>::step(const std::vector<Real>& inputs) {
  for (std::size_t i = 0; i < p_.inputs.size(); ++i) v_[static_cast<std::size_t>(p_.inputs[i])] = inputs[i];
  auto at = [&](int s) { return v_[static_cast<std::size_t>(s)]; };
  auto flag = [](bool b) { return b ? Real(1) : Real(0); };
  for (const Op& op : p_.ops) {
    Real y = Real(0);
    switch (op.kind) {
      case OpKind::sum: y = eval_sum(op, v_); break;
      case OpKind::div: y = at(op.a) / at(op.b); break;
      case OpKind::sqrt: y = amc::prim::sqrt_nonneg(at(op.a)); break;
      case OpKind::sin: y = amc::prim::sin(at(op.a)); break;
      case OpKind::cos: y = amc::prim::cos(at(op.a)); break;
      case OpKind::wrap: y = amc::prim::wrap(at(op.a)); break;
      case OpKind::min: y = amc::prim::min(at(op.a), at(op.b)); break;
      case OpKind::max: y = amc::prim::max(at(op.a), at(op.b)); break;
      case OpKind::select: y = at(op.c) != Real(0) ? at(op.a) : at(op.b); break;
      case OpKind::less: y = flag(at(op.a) < at(op.b)); break;
      case OpKind::finite: y = flag(amc::prim::isfinite(at(op.a))); break;
      case OpKind::all: {
        bool r = true;
        for (int s : op.args) r = r && at(s) != Real(0);
        y = flag(r);
        break;
      }
      case OpKind::any: {
        bool r = false;
        for (int s : op.args) r = r || at(s) != Real(0);
        y = flag(r);
        break;
      }
    }
    v_[static_cast<std::size_t>(op.y)] = y;
  }
  for (int s : p_.states) v_[static_cast<std::size_t>(s)] = at(p_[s].next);
}

template <class Real>
std::vector<Real> Interpreter<Real>::outputs() const {
  std::vector<Real> y;
  for (int s : p_.outputs) y.push_back(v_[static_cast<std::size_t>(s)]);
  return y;
}

template <class Real>
std::uint32_t Interpreter<Real>::status() const {
  std::uint32_t w = 0;
  for (const auto& b : p_.status)
    if (v_[static_cast<std::size_t>(b.flag)] != Real(0)) w |= 1u << b.bit;
  return w;
}

template <class Real>
std::vector<Real> Interpreter<Real>::states() const {
  std::vector<Real> x;
  for (int s : p_.states) x.push_back(v_[static_cast<std::size_t>(s)]);
  return x;
}

template <class Real>
void Interpreter<Real>::set_states(const std::vector<Real>& x) {
  for (std::size_t i = 0; i < p_.states.size(); ++i) v_[static_cast<std::size_t>(p_.states[i])] = x[i];
}

template class Interpreter<double>;
template class Interpreter<float>;

}  // namespace amcgen::codegen
