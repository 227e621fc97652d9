#include "codegen/linearise.h"

#include <cmath>

#include "codegen/interpret.h"

namespace amcgen::codegen {

namespace {

// d y for one op, given the values v and the tangents t of its operands.
double tangent(const Op& op, const std::vector<double>& v, const std::vector<double>& t) {
  auto V = [&](int s) { return v[static_cast<std::size_t>(s)]; };
  auto T = [&](int s) { return t[static_cast<std::size_t>(s)]; };
  switch (op.kind) {
    case OpKind::sum: {
      double d = 0.0;
      for (const Term& tm : op.terms)
        d += tm.b < 0 ? tm.coef * T(tm.a) : tm.coef * (T(tm.a) * V(tm.b) + V(tm.a) * T(tm.b));
      return d;
    }
    case OpKind::div: return (T(op.a) - V(op.y) * T(op.b)) / V(op.b);
    case OpKind::sqrt: return V(op.y) > 0.0 ? T(op.a) / (2.0 * V(op.y)) : 0.0;
    case OpKind::sin: return std::cos(V(op.a)) * T(op.a);
    case OpKind::cos: return -std::sin(V(op.a)) * T(op.a);
    case OpKind::wrap: return T(op.a);
    case OpKind::min: return V(op.b) < V(op.a) ? T(op.b) : T(op.a);
    case OpKind::max: return V(op.a) < V(op.b) ? T(op.b) : T(op.a);
    case OpKind::select: return V(op.c) != 0.0 ? T(op.a) : T(op.b);
    default: return 0.0;  // flags
  }
}

}  // namespace

StateJacobians linearise_states(const Program& p, const std::vector<double>& inputs, const std::vector<double>& states) {
  Interpreter<double> I(p);
  I.set_states(states);
  I.step(inputs);
  // The values of this step (the interpreter committed the states: restore the starting ones).
  std::vector<double> v = I.values();
  for (std::size_t i = 0; i < p.states.size(); ++i) v[static_cast<std::size_t>(p.states[i])] = states[i];
  const auto ns = static_cast<Eigen::Index>(p.states.size());
  StateJacobians J;
  J.next = Eigen::MatrixXd::Zero(ns, ns);
  J.outputs = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p.outputs.size()), ns);
  std::vector<double> t(p.signals.size());
  for (Eigen::Index j = 0; j < ns; ++j) {
    std::fill(t.begin(), t.end(), 0.0);
    t[static_cast<std::size_t>(p.states[static_cast<std::size_t>(j)])] = 1.0;
    for (const Op& op : p.ops) t[static_cast<std::size_t>(op.y)] = tangent(op, v, t);
    for (Eigen::Index i = 0; i < ns; ++i) J.next(i, j) = t[static_cast<std::size_t>(p[p.states[static_cast<std::size_t>(i)]].next)];
    for (std::size_t o = 0; o < p.outputs.size(); ++o)
      J.outputs(static_cast<Eigen::Index>(o), j) = t[static_cast<std::size_t>(p.outputs[o])];
  }
  return J;
}

}  // namespace amcgen::codegen
