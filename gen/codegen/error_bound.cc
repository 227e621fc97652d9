#include "codegen/error_bound.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <stdexcept>

#include "codegen/formats.h"
#include "codegen/interpret.h"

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
    case OpKind::min:
    case OpKind::max: return lsb;  // the choice into y's format toward zero (fx::min, fx::max)
    case OpKind::wrap:
    case OpKind::select: return p[op.y].type == SignalType::flag ? 0.0 : 0.5 * lsb;  // an operand into y's format
    default: return 0.0;
  }
}

// The local partial derivatives of op at the point v: (operand, d y / d operand).
int partials(const Program& p, const Op& op, const std::vector<double>& v, std::pair<int, double>* d) {
  auto V = [&](int s) { return v[static_cast<std::size_t>(s)]; };
  int n = 0;
  switch (op.kind) {
    case OpKind::sum:
      for (const Term& t : op.terms) {
        if (t.b < 0) {
          d[n++] = {t.a, t.coef};
        } else {
          d[n++] = {t.a, t.coef * V(t.b)};
          d[n++] = {t.b, t.coef * V(t.a)};
        }
      }
      break;
    case OpKind::div:
      d[n++] = {op.a, 1.0 / V(op.b)};
      d[n++] = {op.b, -V(op.y) / V(op.b)};
      break;
    case OpKind::sqrt:
      if (V(op.y) > 0.0) d[n++] = {op.a, 1.0 / (2.0 * V(op.y))};
      break;
    case OpKind::sin: d[n++] = {op.a, std::cos(V(op.a))}; break;
    case OpKind::cos: d[n++] = {op.a, -std::sin(V(op.a))}; break;
    case OpKind::wrap: d[n++] = {op.a, 1.0}; break;
    case OpKind::min: d[n++] = {V(op.b) < V(op.a) ? op.b : op.a, 1.0}; break;
    case OpKind::max: d[n++] = {V(op.a) < V(op.b) ? op.b : op.a, 1.0}; break;
    case OpKind::select: d[n++] = {V(op.c) != 0.0 ? op.a : op.b, 1.0}; break;
    default: break;
  }
  (void)p;
  return n;
}

// One step of the reference since the last re-synchronisation: its values, its ops' roundings, and the
// ops' local partial derivatives at those values (computed once: every later step of the window sweeps
// back through this one again).
struct StepPoint {
  std::vector<double> v, rho;
  std::vector<std::pair<int, double>> d;  ///< (operand, d y / d operand) of every op, in op order
  std::vector<std::size_t> first;         ///< op i's partials are d[first[i]] .. d[first[i + 1]]
};

// The partials of every op at pt.v (none for the flags', whose rounding is no error).
void local_partials(const Program& p, StepPoint& pt) {
  std::vector<std::pair<int, double>> buf(2 * 64 + 4);
  pt.first.assign(p.ops.size() + 1, 0);
  pt.d.clear();
  for (std::size_t i = 0; i < p.ops.size(); ++i) {
    const Op& op = p.ops[i];
    if (p[op.y].type != SignalType::flag) {
      if (buf.size() < 2 * op.terms.size() + 4) buf.resize(2 * op.terms.size() + 4);
      const int n = partials(p, op, pt.v, buf.data());
      pt.d.insert(pt.d.end(), buf.begin(), buf.begin() + n);
    }
    pt.first[i + 1] = pt.d.size();
  }
}

// Signed reverse-mode derivatives at the step pt, L lanes at once: on entry adj[s * L + l] holds lane l's
// seed on signal s (d target_l / d s where s is a target); on return, d target_l / d s for every signal.
void adjoint(const Program& p, const StepPoint& pt, std::size_t L, std::vector<double>& adj) {
  for (std::size_t i = p.ops.size(); i-- > 0;) {
    if (pt.first[i] == pt.first[i + 1]) continue;
    const double* g = &adj[static_cast<std::size_t>(p.ops[i].y) * L];
    bool any = false;
    for (std::size_t l = 0; l < L; ++l) any = any || g[l] != 0.0;
    if (!any) continue;
    for (std::size_t k = pt.first[i]; k < pt.first[i + 1]; ++k) {
      double* a = &adj[static_cast<std::size_t>(pt.d[k].first) * L];
      const double f = pt.d[k].second;
      for (std::size_t l = 0; l < L; ++l) a[l] += f * g[l];  // (a and g never alias: an op never reads its own y)
    }
  }
}

// The values of one step with the states at their starting values (the interpreter commits them).
std::vector<double> step_values(Interpreter<double>& I, const Program& p, const std::vector<double>& in) {
  const std::vector<double> x0 = I.states();
  I.step(in);
  std::vector<double> v = I.values();
  for (std::size_t i = 0; i < p.states.size(); ++i) v[static_cast<std::size_t>(p.states[i])] = x0[i];
  return v;
}

// For every output at the window's last step: `all`, the sum over the window's steps i of
// sum_k |d y_o / d y_k(i)| rho_k(i), plus sum_m |d y_o / d x_m(start)| e0_m, by reverse sweeps from the
// last step back to the window's start (the adjoint of a step's starting states seeds the adjoint of
// the previous step's next states); `one`, the one-step bound E_o from the exact state: the last
// step's term alone, the first of those sweeps.
struct WindowBound {
  std::vector<double> one, all;
};

WindowBound window_bound(const Program& p, const std::vector<StepPoint>& w, const std::vector<double>& e0) {
  const std::size_t L = p.outputs.size(), ns = p.states.size();
  std::vector<double> total(L, 0.0), adj(p.signals.size() * L), seed(ns * L, 0.0);
  WindowBound b;
  for (std::size_t i = w.size(); i-- > 0;) {
    std::fill(adj.begin(), adj.end(), 0.0);
    if (i + 1 == w.size()) {
      for (std::size_t o = 0; o < L; ++o) adj[static_cast<std::size_t>(p.outputs[o]) * L + o] = 1.0;
    } else {
      for (std::size_t j = 0; j < ns; ++j)
        for (std::size_t o = 0; o < L; ++o) adj[static_cast<std::size_t>(p[p.states[j]].next) * L + o] += seed[j * L + o];
    }
    adjoint(p, w[i], L, adj);
    for (std::size_t k = 0; k < p.signals.size(); ++k)
      if (w[i].rho[k] > 0.0)
        for (std::size_t o = 0; o < L; ++o) total[o] += std::fabs(adj[k * L + o]) * w[i].rho[k];
    if (i + 1 == w.size()) b.one = total;
    for (std::size_t j = 0; j < ns; ++j)
      for (std::size_t o = 0; o < L; ++o) seed[j * L + o] = adj[static_cast<std::size_t>(p.states[j]) * L + o];
  }
  for (std::size_t j = 0; j < ns; ++j)
    for (std::size_t o = 0; o < L; ++o) total[o] += std::fabs(seed[j * L + o]) * e0[j];
  b.all = std::move(total);
  return b;
}

// The reference's (the double model's) run on the vectors, window by window ('R' and 'S' start one):
// the bound at every step, the largest kept per output.
void trajectory_bound(const Program& p, Numeric n, const std::vector<VectorSet>& vectors, const std::vector<double>& e0,
                      ErrorBound& b) {
  const double u = unit_roundoff(n);
  std::vector<double> rho_fixed;
  if (n == Numeric::fixed32) {
    rho_fixed.assign(p.signals.size(), 0.0);
    const std::vector<FixedOp> plan = fixed_plan(p);
    for (std::size_t i = 0; i < p.ops.size(); ++i)
      rho_fixed[static_cast<std::size_t>(p.ops[i].y)] = rounding_fixed(p, p.ops[i], plan[i]);
  }
  Interpreter<double> I(p);
  std::vector<StepPoint> w;
  for (const VectorSet& set : vectors)
    for (const VectorRecord& rec : set.records) {
      if (rec.kind == 'R') I.init();
      if (rec.kind == 'S') I.set_states(rec.values);
      if (rec.kind != 'I') {
        w.clear();
        continue;
      }
      StepPoint pt;
      pt.v = step_values(I, p, rec.values);
      pt.rho = rho_fixed;
      if (I.status() & 0x3u) continue;  // a refused step: zero outputs, no state change, nothing to round
      if (n != Numeric::fixed32) {
        pt.rho.assign(p.signals.size(), 0.0);
        for (const Op& op : p.ops) pt.rho[static_cast<std::size_t>(op.y)] = rounding_at(op, pt.v, u);
      }
      // The inputs themselves, converted to the package's type (the reference takes them in double).
      for (int in : p.inputs)
        if (p[in].type != SignalType::flag && n != Numeric::float64)
          pt.rho[static_cast<std::size_t>(in)] = n == Numeric::fixed32 ? std::ldexp(0.5, -p[in].frac)
                                                 : u * std::fabs(pt.v[static_cast<std::size_t>(in)]);
      local_partials(p, pt);
      w.push_back(std::move(pt));
      b.window = std::max(b.window, static_cast<int>(w.size()));
      const WindowBound wb = window_bound(p, w, e0);
      for (std::size_t o = 0; o < p.outputs.size(); ++o) {
        b.one_step[o] = std::max(b.one_step[o], wb.one[o]);
        b.tolerance[o] = std::max(b.tolerance[o], wb.all[o]);
      }
    }
}

}  // namespace

ErrorBound derive_error_bound(const Program& p, Numeric n, const std::vector<VectorSet>& vectors) {
  // The re-synchronised state is the reference's, converted to the package's type.
  std::vector<double> e0(p.states.size(), 0.0);
  const double u = unit_roundoff(n);
  for (std::size_t j = 0; j < p.states.size(); ++j) {
    const Signal& s = p[p.states[j]];
    e0[j] = n == Numeric::fixed32 ? std::ldexp(0.5, -s.frac) : n == Numeric::float32 ? u * s.range.max_abs() : 0.0;
  }
  ErrorBound b;
  b.one_step.assign(p.outputs.size(), 0.0);
  b.tolerance.assign(p.outputs.size(), 0.0);
  trajectory_bound(p, n, vectors, e0, b);
  return b;
}

}  // namespace amcgen::codegen
