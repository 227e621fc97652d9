// The fixed32 model (fixed_interpret.h) of the composite controller against the double model
// (interpret.h), on the fixture design (gen_fixture.h).
//
// One step, from identical inputs and states (the double model gets the fixed values), is bounded op by
// op: for every signal y,
//   |y_fixed - y_double| <= E_y = (the fixed op's own error: its rounding, the floors of the shifted
//                                  terms, the coefficients' quantisation)
//                               + (the operands' E propagated through the op: sum |c| E_x,
//                                  |a| E_b + |b| E_a + E_a E_b, (E_a + |y| E_b) / (|b| - E_b), ...)
//                               + (the double op's own rounding: gamma_n sum |terms| for a sum)
// with the fixed primitives' stated bounds (templates/partials/primitives.hpp). A comparison whose
// operands are closer than their E may decide differently; what depends on it is not bounded (and
// counted). Nothing is loosened: each E is derived from the formats of this very program.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "codegen/fixed_interpret.h"
#include "codegen/interpret.h"
#include "gen_fixture.h"
#include "partials/primitives.hpp"
#include "amcgen/numerics/constants.h"

namespace amcgen::codegen {
namespace {

using test::fixture_program;
using test::random_inputs;

constexpr double kU = 1.1102230246251565e-16;  // the unit round-off of double

struct OneStep {
  long checked = 0, unbounded = 0, flips = 0, saturated = 0;
  double worst_ratio = 0.0;  // max |diff| / E over the bounded signals
};

// E of every signal for the step just taken by both models (from identical inputs and states).
class FixedErrorBound {
 public:
  FixedErrorBound(const Program& p, const std::vector<FixedOp>& plan) : p_(p), plan_(plan) {}

  OneStep check(const std::vector<std::int32_t>& fx, const std::vector<double>& db) {
    OneStep r;
    std::vector<double> E(p_.signals.size(), 0.0);
    std::vector<bool> same_flag(p_.signals.size(), true);
    auto val = [&](int s) { return amc::fx::to_f64(fx[static_cast<std::size_t>(s)], p_[s].frac); };
    auto d = [&](int s) { return db[static_cast<std::size_t>(s)]; };
    auto e = [&](int s) { return E[static_cast<std::size_t>(s)]; };
    const std::vector<bool> live = live_signals(fx, db);
    for (std::size_t k = 0; k < p_.ops.size(); ++k) {
      const Op& op = p_.ops[k];
      const FixedOp& f = plan_[k];
      const Signal& y = p_[op.y];
      const auto yi = static_cast<std::size_t>(op.y);
      if (y.type == SignalType::flag) {
        same_flag[yi] = (fx[yi] != 0) == (d(op.y) != 0.0);
        if (!same_flag[yi]) {
          ++r.flips;
          if (std::getenv("AMCGEN_DEBUG_FLIPS")) std::printf("flip %s\n", y.name.c_str());
          // A flip is allowed only where the operands are within their bounds of each other (or an
          // operand's bound is unknown: an operand that lost its precision, counted as unbounded).
          const bool ok = op.kind == OpKind::less ? !(std::fabs(d(op.a) - d(op.b)) > e(op.a) + e(op.b))
                          : op.kind == OpKind::select ? !same_flag[static_cast<std::size_t>(op.c)] ||
                                                            !same_flag[static_cast<std::size_t>(op.a)] ||
                                                            !same_flag[static_cast<std::size_t>(op.b)]
                          : op.kind == OpKind::finite ? false
                                                      : !same_flag[static_cast<std::size_t>(op.a)] ||
                                                            !same_flag[static_cast<std::size_t>(op.b)];
          EXPECT_TRUE(ok) << "flag '" << y.name << "' differs where its operands are far apart";
        }
        continue;
      }
      const double lsb = std::ldexp(1.0, -y.frac);
      double bound = own_and_propagated(op, f, val, d, e, same_flag, lsb);
      if (std::fabs(static_cast<double>(fx[yi])) >= 2147483647.0) {
        // Counted where the analysis claims a bound: a quotient whose divisor is within its own error
        // of zero is unbounded already (the mu clip's M / |mu_raw| with |mu_raw| in a format sized for
        // its analytic range, a few fraction bits: why fixed32 packages narrow it, simulated_ranges.h).
        if (live[yi] && std::isfinite(bound)) ++r.saturated;
        bound = kInf;
      }
      E[yi] = bound;
      if (!std::isfinite(bound)) {
        ++r.unbounded;
        continue;
      }
      ++r.checked;
      const double diff = std::fabs(val(op.y) - d(op.y));
      r.worst_ratio = std::max(r.worst_ratio, bound > 0.0 ? diff / bound : (diff > 0.0 ? kInf : 0.0));
      EXPECT_LE(diff, bound) << "'" << y.name << "': fixed " << val(op.y) << " double " << d(op.y);
    }
    return r;
  }

 private:
  // The signals this step's outputs and next states depend on, as both models decided its selects: an
  // untaken branch may saturate harmlessly (the mu clip's M / |mu_raw| while the clip is inactive, where
  // |mu_raw| = M sits in a format sized for mu_raw's analytic range).
  std::vector<bool> live_signals(const std::vector<std::int32_t>& fx, const std::vector<double>& db) const {
    std::vector<bool> live(p_.signals.size(), false);
    auto mark = [&](int s) {
      if (s >= 0) live[static_cast<std::size_t>(s)] = true;
    };
    for (int o : p_.outputs) mark(o);
    for (int s : p_.states) mark(p_[s].next);
    for (auto it = p_.ops.rbegin(); it != p_.ops.rend(); ++it) {
      const Op& op = *it;
      if (!live[static_cast<std::size_t>(op.y)]) continue;
      if (op.kind == OpKind::select) {
        const auto c = static_cast<std::size_t>(op.c);
        mark(op.c);
        mark(fx[c] != 0 ? op.a : op.b);
        mark(db[c] != 0.0 ? op.a : op.b);
        continue;
      }
      for (const Term& t : op.terms) {
        mark(t.a);
        mark(t.b);
      }
      for (int a : op.args) mark(a);
      mark(op.a);
      mark(op.b);
      mark(op.c);
    }
    return live;
  }

  template <class Val, class D, class Err>
  double own_and_propagated(const Op& op, const FixedOp& f, Val val, D d, Err e, const std::vector<bool>& same,
                            double lsb) const {
    switch (op.kind) {
      case OpKind::sum: {
        // A constant: rounded to nearest (half an LSB), or toward zero when it is a clamp limit (an LSB).
        if (f.constant) return op.bias == 0.0 ? 0.0 : lsb;
        double own = (f.round_shift > 0 ? 0.5 * lsb : 0.0) + f.bias_error, prop = 0.0, mag = std::fabs(op.bias);
        const double floor_unit = std::ldexp(1.0, -f.acc_frac);
        for (std::size_t k = 0; k < op.terms.size(); ++k) {
          const Term& t = op.terms[k];
          const FixedTerm& ft = f.terms[k];
          if (ft.shift > 0) own += floor_unit;
          if (t.b < 0) {
            own += ft.coef_error * std::fabs(val(t.a));
            prop += std::fabs(t.coef) * e(t.a);
            mag += std::fabs(t.coef * d(t.a));
          } else {
            prop += std::fabs(d(t.a)) * e(t.b) + std::fabs(d(t.b)) * e(t.a) + e(t.a) * e(t.b);
            mag += std::fabs(d(t.a) * d(t.b));
          }
        }
        const double n = static_cast<double>(op.terms.size() + 1);
        return own + prop + 1.01 * n * kU * mag;
      }
      case OpKind::div: {
        const double b = std::fabs(d(op.b));
        if (!(b > e(op.b))) return kInf;
        return lsb + (e(op.a) + std::fabs(d(op.y)) * e(op.b)) / (b - e(op.b)) + kU * std::fabs(d(op.y));
      }
      case OpKind::sqrt: {
        const double a = std::max(d(op.a), 0.0), E = e(op.a);
        const double prop = a > 0.0 ? std::min(std::sqrt(E), E / std::sqrt(a)) : std::sqrt(E);
        return lsb + prop + kU * std::fabs(d(op.y));
      }
      case OpKind::sin:
      case OpKind::cos:
        // amc::fx::sin's bound; amc::prim::sin<double> is within 1e-14 for these |a| < 64.
        return 0.5 * lsb + 2.5e-10 + std::ldexp(1.0, -33 - f.fa) + e(op.a) + 1e-14;
      case OpKind::wrap: {
        // Near +-pi wrap jumps: unbounded there. |k| <= |a| / (2 pi) + 1 turns of the modulus' error.
        const double a = std::fabs(d(op.a)), G = std::min(f.fa + 32, 59);
        const double own = 0.5 * lsb + (a / (2 * M_PI) + 1.0) * std::ldexp(1.0, -static_cast<int>(G));
        if (M_PI - std::fabs(d(op.y)) <= e(op.a) + own + 1e-12) return kInf;
        return own + e(op.a) + 4 * kU * (a + M_PI);
      }
      case OpKind::min:
      case OpKind::max:
        // 1-Lipschitz in the larger operand error; the conversion to y's format truncates once.
        return std::max(e(op.a), e(op.b)) + lsb;
      case OpKind::select: {
        if (!same[static_cast<std::size_t>(op.c)]) return kInf;
        const int s = val(op.c) != 0.0 ? op.a : op.b;
        return e(s) + (p_[s].frac > p_[op.y].frac ? 0.5 * lsb : 0.0);
      }
      default:
        return kInf;
    }
  }

  const Program& p_;
  const std::vector<FixedOp>& plan_;
};

// Both models take the same step: the double model gets the fixed inputs and states as doubles. The
// values a step read from the states are the ones before its commit.
OneStep step_both(const Program& p, FixedInterpreter& fx, Interpreter<double>& db, FixedErrorBound& eb,
                  const std::vector<double>& x) {
  const std::vector<std::int32_t> raw = to_raw(p, p.inputs, x), s_fx = fx.states();
  const std::vector<double> s_db = to_double(p, p.states, s_fx);
  db.set_states(s_db);
  fx.step(raw);
  db.step(to_double(p, p.inputs, raw));
  std::vector<std::int32_t> v_fx = fx.values();
  std::vector<double> v_db = db.values();
  for (std::size_t i = 0; i < p.states.size(); ++i) {
    v_fx[static_cast<std::size_t>(p.states[i])] = s_fx[i];
    v_db[static_cast<std::size_t>(p.states[i])] = s_db[i];
  }
  return eb.check(v_fx, v_db);
}

TEST(FixedInterpreter, EveryValueWithinItsDerivedBoundOfTheDoubleModel) {
  const Program& p = fixture_program();
  FixedInterpreter fx(p);
  Interpreter<double> db(p);
  FixedErrorBound eb(p, fx.plan());
  std::mt19937_64 rng(2024);
  OneStep total;
  for (int mode = 0; mode < 8; ++mode) {
    fx.init();
    for (int k = 0; k < 40; ++k) {
      const OneStep r = step_both(p, fx, db, eb, random_inputs(p, rng, mode & 1, mode & 2, mode & 4));
      total.checked += r.checked;
      total.unbounded += r.unbounded;
      total.flips += r.flips;
      total.saturated += r.saturated;
      total.worst_ratio = std::max(total.worst_ratio, r.worst_ratio);
    }
  }
  std::printf("one step: %ld values within their bound (worst |diff| / E = %.3f), %ld unbounded (%ld flags flipped)\n",
              total.checked, total.worst_ratio, total.unbounded, total.flips);
  // Inside the declared ranges nothing that reaches an output or a state saturates: every format holds
  // twice its signal's range.
  EXPECT_EQ(total.saturated, 0);
  EXPECT_GT(total.checked, 0);
}

TEST(FixedInterpreter, NonFiniteInputCommitsNothingAndWritesZeros) {
  const Program& p = fixture_program();
  FixedInterpreter fx(p);
  std::mt19937_64 rng(3);
  fx.step(to_raw(p, p.inputs, random_inputs(p, rng, true, true, false)));
  const std::vector<std::int32_t> before = fx.states();
  std::vector<double> x = random_inputs(p, rng, true, true, false);
  x[4] = std::numeric_limits<double>::infinity();
  fx.step(to_raw(p, p.inputs, x));
  EXPECT_EQ(fx.states(), before);
  for (std::int32_t y : fx.outputs()) EXPECT_EQ(y, 0);
  EXPECT_EQ(fx.status() & (1u << kNonFiniteInput), 1u << kNonFiniteInput);
}

TEST(FixedInterpreter, InputBeyondItsRangeIsFlagged) {
  const Program& p = fixture_program();
  FixedInterpreter fx(p);
  std::mt19937_64 rng(4);
  std::vector<double> x = random_inputs(p, rng, false, false, false);
  fx.step(to_raw(p, p.inputs, x));
  EXPECT_EQ(fx.status() & (1u << kInputOutOfRange), 0u);
  x[0] = p[p.inputs[0]].range.hi * 1.5;  // still representable: the guard bit
  fx.step(to_raw(p, p.inputs, x));
  EXPECT_EQ(fx.status() & (1u << kInputOutOfRange), 1u << kInputOutOfRange);
}

// A smooth trajectory (a random operating point plus slow sinusoids) of both models from amc_init,
// without re-synchronisation, in each mode: the measured difference of the commands. The requirement
// is the target's resolution (targets/navio2/target.yaml: one PWM microsecond, one current unit). It is
// asserted for the basic loop with the joint PID, whose formats resolve it; the adaptive loop and the
// impedance law do not meet it with the navio2 input ranges, which their analytic ranges are derived
// from (mu_raw has 11 fraction bits and its squared norm -11, the impedance torques -9: the
// worst-case prediction error and the drift compensation of a 32 m offset at 10 rad/s), so for them
// the difference is only reported.
TEST(FixedInterpreter, FreeRunOfTheBasicLoopAndJointPidWithinTheTargetsResolution) {
  const Program& p = fixture_program();
  const double res_u = test::fixture_target().resolution_u_b, res_tau = test::fixture_target().resolution_tau;
  FixedInterpreter fx(p);
  Interpreter<double> db(p);
  std::mt19937_64 rng(99);
  for (int mode = 0; mode < 8; ++mode) {
    const bool adaptive = mode & 1, impedance = mode & 2, arm_earth = mode & 4;
    fx.init();
    db.init();
    const std::vector<double> x0 = random_inputs(p, rng, adaptive, impedance, arm_earth);
    std::vector<double> amp, w;
    for (int s : p.inputs) {
      amp.push_back(test::is_mode_flag(p, s) ? 0.0 : 0.2 * (p[s].range.hi - p[s].range.lo) / 2);
      w.push_back(std::uniform_real_distribution<double>(0.5, 3.0)(rng));
    }
    double worst_u = 0.0, worst_tau = 0.0;
    for (int k = 0; k < 400; ++k) {
      std::vector<double> x = x0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        x[i] += amp[i] * std::sin(w[i] * k / 400.0 * 2 * M_PI);
        x[i] = std::min(std::max(x[i], p[p.inputs[i]].range.lo), p[p.inputs[i]].range.hi);
      }
      fx.step(to_raw(p, p.inputs, x));
      db.step(x);
      const std::vector<double> yf = to_double(p, p.outputs, fx.outputs()), yd = db.outputs();
      for (std::size_t i = 0; i < yf.size(); ++i)
        (p[p.outputs[i]].name.rfind("u_b", 0) == 0 ? worst_u : worst_tau) =
            std::max(p[p.outputs[i]].name.rfind("u_b", 0) == 0 ? worst_u : worst_tau, std::fabs(yf[i] - yd[i]));
    }
    std::printf("free run, %s loop, %s%s: max |fixed - double| of u_b %.3g, of tau %.3g\n",
                adaptive ? "adaptive" : "basic", impedance ? "impedance" : "joint PID",
                arm_earth ? ", earth target" : "", worst_u, worst_tau);
    if (!adaptive) {
      EXPECT_LE(worst_u, res_u) << "mode " << mode;
    }
    if (!impedance) {
      EXPECT_LE(worst_tau, res_tau) << "mode " << mode;
    }
  }
}

}  // namespace
}  // namespace amcgen::codegen
