#include "codegen/error_bound.h"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "codegen/formats.h"
#include "codegen/interpret.h"
#include "codegen/linearise.h"

namespace amcgen::codegen {
namespace {

double unit_roundoff(Numeric n) { return n == Numeric::float32 ? std::ldexp(1.0, -24) : std::ldexp(1.0, -53); }
double gamma(double m, double u) { return m * u / (1.0 - m * u); }

// rho_k at the operands' values v (float/double).
double rounding_at(const Op& op, const std::vector<double>& v, double u) {
  auto V = [&](int s) { return std::fabs(v[static_cast<std::size_t>(s)]); };
  switch (op.kind) {
    case OpKind::sum: {
      // n - 1 additions, one multiplication per term and the coefficient's own rounding: gamma_{n+1}.
      double T = std::fabs(op.bias);
      for (const Term& t : op.terms) T += t.b < 0 ? std::fabs(t.coef) * V(t.a) : V(t.a) * V(t.b);
      const double n = static_cast<double>(op.terms.size()) + (op.bias != 0.0 ? 1.0 : 0.0);
      return gamma(n + 1.0, u) * T;
    }
    case OpKind::div:
    case OpKind::sqrt: return u * V(op.y);
    // Cody-Waite reduction with exact k P1, k P2, the kernel's Horner rounding and its truncation: at
    // most 4 u in the kernel plus 2 u per radian of the angle (tests/unit/gen/float_primitives_test.cc).
    case OpKind::sin:
    case OpKind::cos: return u * (4.0 + 2.0 * V(op.a));
    case OpKind::wrap: return 2.0 * u * (V(op.a) + M_PI);  // fmod is exact; + pi and - pi round
    default: return 0.0;
  }
}

// rho_k from the Q formats (fixed32, formats.h): the result rounded half up once; each term shifted
// right to the accumulator's fraction F loses less than 2^-F; the bias and the coefficients are
// quantised (their recorded errors, a coefficient's times its operand's range).
double rounding_fixed(const Program& p, const Op& op, const FixedOp& f) {
  const double lsb = std::ldexp(1.0, -p[op.y].frac);
  switch (op.kind) {
    case OpKind::sum: {
      if (f.constant) return std::fabs(op.bias - std::ldexp(static_cast<double>(f.value), -p[op.y].frac));
      double e = 0.5 * lsb + f.bias_error;
      for (std::size_t k = 0; k < f.terms.size(); ++k) {
        const FixedTerm& t = f.terms[k];
        if (t.shift > 0) e += std::ldexp(1.0, -f.acc_frac);
        if (!t.product) e += t.coef_error * p[op.terms[k].a].range.max_abs();
      }
      return e;
    }
    case OpKind::div:
    case OpKind::sqrt: return lsb;  // truncated / floored
    case OpKind::sin:
    case OpKind::cos: return 0.5 * lsb + 2.5e-10 + std::ldexp(1.0, -(31 + p[op.a].frac));
    case OpKind::wrap:
    case OpKind::min:
    case OpKind::max:
    case OpKind::select: return p[op.y].type == SignalType::flag ? 0.0 : 0.5 * lsb;  // an operand into y's format
    default: return 0.0;
  }
}

// Signed reverse-mode derivatives d target / d signal at the point v.
std::vector<double> adjoint(const Program& p, const std::vector<double>& v, int target) {
  std::vector<double> adj(p.signals.size(), 0.0);
  adj[static_cast<std::size_t>(target)] = 1.0;
  auto V = [&](int s) { return v[static_cast<std::size_t>(s)]; };
  auto add = [&](int s, double g) { adj[static_cast<std::size_t>(s)] += g; };
  for (auto it = p.ops.rbegin(); it != p.ops.rend(); ++it) {
    const Op& op = *it;
    const double g = adj[static_cast<std::size_t>(op.y)];
    if (g == 0.0 || p[op.y].type == SignalType::flag) continue;
    switch (op.kind) {
      case OpKind::sum:
        for (const Term& t : op.terms) {
          if (t.b < 0) {
            add(t.a, g * t.coef);
          } else {
            add(t.a, g * t.coef * V(t.b));
            add(t.b, g * t.coef * V(t.a));
          }
        }
        break;
      case OpKind::div:
        add(op.a, g / V(op.b));
        add(op.b, -g * V(op.y) / V(op.b));
        break;
      case OpKind::sqrt:
        if (V(op.y) > 0.0) add(op.a, g / (2.0 * V(op.y)));
        break;
      case OpKind::sin: add(op.a, g * std::cos(V(op.a))); break;
      case OpKind::cos: add(op.a, -g * std::sin(V(op.a))); break;
      case OpKind::wrap: add(op.a, g); break;
      case OpKind::min: add(V(op.b) < V(op.a) ? op.b : op.a, g); break;
      case OpKind::max: add(V(op.a) < V(op.b) ? op.b : op.a, g); break;
      case OpKind::select: add(V(op.c) != 0.0 ? op.a : op.b, g); break;
      default: break;
    }
  }
  return adj;
}

// The values of one step with the states at their starting values (the interpreter commits them).
std::vector<double> step_values(Interpreter<double>& I, const Program& p, const std::vector<double>& in) {
  const std::vector<double> x0 = I.states();
  I.step(in);
  std::vector<double> v = I.values();
  for (std::size_t i = 0; i < p.states.size(); ++i) v[static_cast<std::size_t>(p.states[i])] = x0[i];
  return v;
}

struct Trajectory {
  std::vector<double> rho_max;  // per signal: the largest rounding of its op over the vectors
  std::vector<double> E;        // per output: the largest within-step error
};

// The reference's (the double model's) run on the vectors: the magnitudes for the running bound.
Trajectory trajectory(const Program& p, Numeric n, const std::vector<VectorSet>& vectors) {
  const double u = unit_roundoff(n);
  Trajectory tr;
  tr.rho_max.assign(p.signals.size(), 0.0);
  tr.E.assign(p.outputs.size(), 0.0);
  std::vector<double> rho(p.signals.size(), 0.0);
  if (n == Numeric::fixed32) {
    const std::vector<FixedOp> plan = fixed_plan(p);
    for (std::size_t i = 0; i < p.ops.size(); ++i)
      rho[static_cast<std::size_t>(p.ops[i].y)] = rounding_fixed(p, p.ops[i], plan[i]);
  }
  Interpreter<double> I(p);
  for (const VectorSet& set : vectors)
    for (const VectorRecord& rec : set.records) {
      if (rec.kind == 'R') I.init();
      if (rec.kind == 'S') I.set_states(rec.values);
      if (rec.kind != 'I') continue;
      const std::vector<double> v = step_values(I, p, rec.values);
      if (I.status() & 0x3u) continue;  // a refused step: zero outputs, no state change, nothing to round
      if (n != Numeric::fixed32)
        for (const Op& op : p.ops) rho[static_cast<std::size_t>(op.y)] = rounding_at(op, v, u);
      for (std::size_t k = 0; k < rho.size(); ++k) tr.rho_max[k] = std::max(tr.rho_max[k], rho[k]);
      for (std::size_t o = 0; o < p.outputs.size(); ++o) {
        const std::vector<double> a = adjoint(p, v, p.outputs[o]);
        double E = 0.0;
        for (std::size_t k = 0; k < a.size(); ++k) E += std::fabs(a[k]) * rho[k];
        tr.E[o] = std::max(tr.E[o], E);
      }
    }
  return tr;
}

// The linearisation point: the hover at zero, the predictor started, a mode pair.
std::vector<double> nominal_inputs(const Program& p, bool adaptive, bool impedance) {
  std::vector<double> in;
  for (int s : p.inputs) {
    const std::string& nm = p[s].name;
    const Range& r = p[s].range;
    double x = std::clamp(0.0, r.lo, r.hi);
    if (nm == "adaptive") x = adaptive ? 1.0 : 0.0;
    if (nm == "impedance") x = impedance ? 1.0 : 0.0;
    in.push_back(x);
  }
  return in;
}

// sum_{m<W} sum_k |C_o J^m G_k| rho_k + |C_o J^W| e_0 for each output, at one mode pair.
std::vector<double> accumulated(const Program& p, const std::vector<double>& rho, const Eigen::VectorXd& e0, int W,
                                bool adaptive, bool impedance, double& growth) {
  const std::size_t ns = p.states.size(), no = p.outputs.size();
  std::vector<double> x0(ns, 0.0);
  x0[0] = 1.0;  // started
  const std::vector<double> in = nominal_inputs(p, adaptive, impedance);
  const StateJacobians L = linearise_states(p, in, x0);
  Interpreter<double> I(p);
  I.set_states(x0);
  const std::vector<double> v = step_values(I, p, in);
  // G: the rows d next_j / d y over every signal, signed; only the ops that round matter.
  std::vector<int> rounding;
  for (const Op& op : p.ops)
    if (rho[static_cast<std::size_t>(op.y)] > 0.0) rounding.push_back(op.y);
  Eigen::MatrixXd G(static_cast<Eigen::Index>(ns), static_cast<Eigen::Index>(rounding.size()));
  for (std::size_t j = 0; j < ns; ++j) {
    const std::vector<double> a = adjoint(p, v, p[p.states[j]].next);
    for (std::size_t k = 0; k < rounding.size(); ++k)
      G(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k)) = a[static_cast<std::size_t>(rounding[k])];
  }
  Eigen::VectorXd r(static_cast<Eigen::Index>(rounding.size()));
  for (std::size_t k = 0; k < rounding.size(); ++k) r(static_cast<Eigen::Index>(k)) = rho[static_cast<std::size_t>(rounding[k])];
  std::vector<double> out(no, 0.0);
  Eigen::MatrixXd CJ = L.outputs;  // C J^m, outputs x states
  Eigen::MatrixXd Jm = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(ns), static_cast<Eigen::Index>(ns));
  for (int m = 0; m < W; ++m) {
    const Eigen::VectorXd add = (CJ * G).cwiseAbs() * r;
    for (std::size_t o = 0; o < no; ++o) out[o] += add(static_cast<Eigen::Index>(o));
    growth = std::max(growth, Jm.cwiseAbs().rowwise().sum().maxCoeff());
    CJ = CJ * L.next;
    Jm = L.next * Jm;
  }
  const Eigen::VectorXd sync = CJ.cwiseAbs() * e0;
  for (std::size_t o = 0; o < no; ++o) out[o] += sync(static_cast<Eigen::Index>(o));
  return out;
}

}  // namespace

ErrorBound derive_error_bound(const Program& p, Numeric n, int window, const std::vector<VectorSet>& vectors) {
  const Trajectory tr = trajectory(p, n, vectors);
  const std::size_t ns = p.states.size();
  // The re-synchronised state is the reference's, converted to the package's type.
  Eigen::VectorXd e0(static_cast<Eigen::Index>(ns));
  const double u = unit_roundoff(n);
  for (std::size_t j = 0; j < ns; ++j) {
    const Signal& s = p[p.states[j]];
    e0(static_cast<Eigen::Index>(j)) = n == Numeric::fixed32 ? std::ldexp(0.5, -s.frac)
                                       : n == Numeric::float32 ? u * s.range.max_abs() : 0.0;
  }
  ErrorBound b;
  b.window = window;
  b.one_step = tr.E;
  b.tolerance.assign(p.outputs.size(), 0.0);
  for (const auto& [a, i] : std::vector<std::pair<bool, bool>>{{true, true}, {false, false}}) {
    const std::vector<double> acc = accumulated(p, tr.rho_max, e0, window, a, i, b.state_growth);
    for (std::size_t o = 0; o < p.outputs.size(); ++o) b.tolerance[o] = std::max(b.tolerance[o], tr.E[o] + acc[o]);
  }
  return b;
}

}  // namespace amcgen::codegen
