#include "codegen/error_bound.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "codegen/linearise.h"

namespace amcgen::codegen {
namespace {

double unit_roundoff(Numeric n) { return n == Numeric::float32 ? std::ldexp(1.0, -24) : std::ldexp(1.0, -53); }
double gamma(double m, double u) { return m * u / (1.0 - m * u); }

double X(const Program& p, int s) { return p[s].range.max_abs(); }

// The magnitude of a sum's terms over the ranges: |bias| + sum |c| X + sum X_a X_b.
double term_magnitude(const Program& p, const Op& op) {
  double T = std::fabs(op.bias);
  for (const Term& t : op.terms) T += t.b < 0 ? std::fabs(t.coef) * X(p, t.a) : X(p, t.a) * X(p, t.b);
  return T;
}

// rho_k: how far one operation's computed result can be from the exact value of the same operation on
// the same (computed) operands.
double rounding_float(const Program& p, const Op& op, double u) {
  switch (op.kind) {
    case OpKind::sum: {
      const double n = static_cast<double>(op.terms.size()) + (op.bias != 0.0 ? 1.0 : 0.0);
      // n - 1 additions, one multiplication per term and the coefficient's own rounding: gamma_{n+1}
      // (Higham, Accuracy and Stability, Sec. 3.1, applied to fl(sum c_k x_k)).
      return gamma(n + 1.0, u) * term_magnitude(p, op);
    }
    case OpKind::div:
    case OpKind::sqrt: return u * X(p, op.y);
    // Cody-Waite reduction (exact products k P1, k P2), the kernel's Horner rounding and its
    // truncation: at most 4 u absolute in the kernel plus u per radian of reduced angle
    // (tests/unit/gen/float_primitives_test.cc checks it on a dense grid).
    case OpKind::sin:
    case OpKind::cos: return u * (4.0 + 2.0 * X(p, op.a));
    case OpKind::wrap: return 2.0 * u * (X(p, op.a) + M_PI);  // fmod is exact; + pi and - pi round
    default: return 0.0;
  }
}

double rounding_fixed(const Program& p, const Op& op) {
  const double lsb = std::ldexp(1.0, -p[op.y].frac);
  switch (op.kind) {
    case OpKind::sum: {
      // Rounded half up once; each term shifted right to the accumulator's fraction (at least the
      // result's, formats.h) loses less than one accumulator LSB <= one result LSB; the coefficients'
      // quantisation is half an LSB of each coefficient's own format times the operand's range.
      double e = 0.5 * lsb + static_cast<double>(op.terms.size()) * lsb;
      for (const Term& t : op.terms)
        if (t.b < 0) {
          const double c = std::fabs(t.coef);
          const double cf = c > 0.0 ? std::ldexp(1.0, -(30 - static_cast<int>(std::ceil(std::log2(c))))) : 0.0;
          e += 0.5 * cf * X(p, t.a);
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
    case OpKind::select: return 0.5 * lsb;  // an operand brought to the result's format
    default: return 0.0;
  }
}

// Backward pass of derivative magnitudes: adj[s] bounds |d target / d s| over the ranges.
std::vector<double> sensitivity(const Program& p, int target) {
  std::vector<double> adj(p.signals.size(), 0.0);
  adj[static_cast<std::size_t>(target)] = 1.0;
  auto add = [&](int s, double g) {
    if (s >= 0 && p[s].type == SignalType::real) adj[static_cast<std::size_t>(s)] += g;
  };
  for (auto it = p.ops.rbegin(); it != p.ops.rend(); ++it) {
    const Op& op = *it;
    const double g = adj[static_cast<std::size_t>(op.y)];
    if (g == 0.0) continue;
    switch (op.kind) {
      case OpKind::sum:
        for (const Term& t : op.terms) {
          if (t.b < 0) {
            add(t.a, g * std::fabs(t.coef));
          } else {
            add(t.a, g * X(p, t.b));
            add(t.b, g * X(p, t.a));
          }
        }
        break;
      case OpKind::div: {
        const double bmin = p[op.b].range.min_abs;
        add(op.a, g / bmin);
        add(op.b, g * X(p, op.a) / (bmin * bmin));
        break;
      }
      case OpKind::sqrt: {
        const Range& r = p[op.a].range;
        const double amin = std::max(r.lo, r.min_abs);
        if (!(amin > 0.0))
          throw std::logic_error("error bound: the square root of '" + p[op.a].name +
                                 "' has an argument range reaching 0: its sensitivity is unbounded");
        add(op.a, g / (2.0 * std::sqrt(amin)));
        break;
      }
      case OpKind::sin:
      case OpKind::cos:
      case OpKind::wrap: add(op.a, g); break;
      case OpKind::min:
      case OpKind::max:
      case OpKind::select:
        add(op.a, g);
        add(op.b, g);
        break;
      default: break;
    }
  }
  return adj;
}

struct OneStep {
  std::vector<double> E;                 // per target
  std::vector<std::vector<double>> S;    // per target, per state
};

OneStep one_step(const Program& p, Numeric n, const std::vector<int>& targets) {
  const double u = unit_roundoff(n);
  std::vector<double> rho(p.signals.size(), 0.0);
  for (const Op& op : p.ops)
    rho[static_cast<std::size_t>(op.y)] = n == Numeric::fixed32 ? rounding_fixed(p, op) : rounding_float(p, op, u);
  OneStep r;
  for (int t : targets) {
    const std::vector<double> adj = sensitivity(p, t);
    double E = 0.0;
    for (std::size_t s = 0; s < adj.size(); ++s) E += adj[s] * rho[s];
    r.E.push_back(E);
    std::vector<double> S;
    for (int st : p.states) S.push_back(adj[static_cast<std::size_t>(st)]);
    r.S.push_back(S);
  }
  return r;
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
    if (nm.rfind("q_", 0) == 0 || (nm.size() == 3 && nm.rfind("q_", 0) == 0)) x = 0.5 * (r.lo + r.hi);
    in.push_back(x);
  }
  return in;
}

}  // namespace

ErrorBound derive_error_bound(const Program& p, Numeric n, int window) {
  std::vector<int> targets = p.outputs;
  for (int s : p.states) targets.push_back(p[s].next);
  const OneStep os = one_step(p, n, targets);
  const std::size_t no = p.outputs.size(), ns = p.states.size();
  const auto ens = static_cast<Eigen::Index>(ns);
  Eigen::VectorXd E_next(ens), e0(ens);
  const double u = unit_roundoff(n);
  for (std::size_t j = 0; j < ns; ++j) {
    E_next(static_cast<Eigen::Index>(j)) = os.E[no + j];
    // The re-synchronised state is the reference's, converted to the package's type.
    const Signal& s = p[p.states[j]];
    e0(static_cast<Eigen::Index>(j)) = n == Numeric::fixed32 ? std::ldexp(0.5, -s.frac)
                                       : n == Numeric::float32 ? u * s.range.max_abs() : 0.0;
  }
  ErrorBound b;
  b.window = window;
  b.one_step.assign(os.E.begin(), os.E.begin() + static_cast<long>(no));
  b.tolerance = b.one_step;
  // The modes with states: the adaptive loop (with the impedance arm), and the joint PID (basic loop).
  for (const auto& [a, i] : std::vector<std::pair<bool, bool>>{{true, true}, {false, false}}) {
    std::vector<double> x0(ns, 0.0);
    x0[0] = 1.0;  // started
    const StateJacobians J = linearise_states(p, nominal_inputs(p, a, i), x0);
    Eigen::MatrixXd Jk = Eigen::MatrixXd::Identity(ens, ens);
    Eigen::VectorXd acc = Eigen::VectorXd::Zero(ens);  // sum_{i<k} |J^i| E_next
    for (int k = 0; k <= window; ++k) {
      const Eigen::VectorXd e = Jk.cwiseAbs() * e0 + acc;
      for (std::size_t o = 0; o < no; ++o) {
        double t = os.E[o];
        for (std::size_t j = 0; j < ns; ++j) t += os.S[o][j] * e(static_cast<Eigen::Index>(j));
        b.tolerance[o] = std::max(b.tolerance[o], t);
      }
      b.state_growth = std::max(b.state_growth, Jk.cwiseAbs().rowwise().sum().maxCoeff());
      acc += Jk.cwiseAbs() * E_next;
      Jk = J.next * Jk;
    }
  }
  return b;
}

}  // namespace amcgen::codegen
