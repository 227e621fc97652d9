#include "codegen/formats.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace amcgen::codegen {

int frac_for(double max_abs) {
  if (!(max_abs > 0.0)) return kFracMax;
  int e = 0;
  const double m = std::frexp(max_abs, &e);  // max_abs = m 2^e, m in [0.5, 1)
  const int ceil_log2 = m == 0.5 ? e - 1 : e;
  const int f = 30 - ceil_log2;
  return f < kFracMin ? kFracMin : f > kFracMax ? kFracMax : f;
}

int constant_frac(double c) {
  if (c == 0.0) return 30;
  int e = 0;
  const double m = std::frexp(std::fabs(c), &e);
  if (m == 0.5) return 1 - e;  // |c| = 2^(e-1): raw +-1
  int f = 31 - e;              // |c| 2^f in [2^30, 2^31)
  if (std::fabs(static_cast<double>(round_half_up(std::ldexp(c, f)))) > 2147483647.0) --f;
  return f;
}

std::int64_t round_half_up(double x) {
  const double fl = std::floor(x);
  return static_cast<std::int64_t>(fl) + (x - fl >= 0.5 ? 1 : 0);  // x - fl is exact
}

void assign_formats(Program& p) {
  std::vector<bool> is_constant(p.signals.size(), false);
  for (const Op& op : p.ops)
    if (op.kind == OpKind::sum && op.terms.empty()) is_constant[static_cast<std::size_t>(op.y)] = true;
  std::vector<double> bias(p.signals.size(), 0.0);
  for (const Op& op : p.ops) bias[static_cast<std::size_t>(op.y)] = op.bias;
  for (std::size_t i = 0; i < p.signals.size(); ++i) {
    Signal& s = p.signals[i];
    if (s.type == SignalType::flag) s.frac = 0;
    else if (is_constant[i]) s.frac = constant_frac(bias[i]);
    else s.frac = frac_for(s.range.max_abs());
  }
  for (int s : p.states) p[p[s].next].frac = p[s].frac;
}

namespace {

bool is_constant(const Program& p, int s) {
  for (const Op& op : p.ops)
    if (op.y == s) return op.kind == OpKind::sum && op.terms.empty();
  return false;
}

bool feeds_clamp(const Program& p, int s) {
  for (const Op& op : p.ops)
    if ((op.kind == OpKind::min || op.kind == OpKind::max) && (op.a == s || op.b == s)) return true;
  return false;
}

[[noreturn]] void unsupported(const Program& p, const Op& op, const std::string& why) {
  throw std::logic_error("fixed_plan: '" + p[op.y].name + "': " + why);
}

FixedOp plan_sum(const Program& p, const Op& op) {
  FixedOp f;
  const int fy = p[op.y].frac;
  if (op.terms.empty()) {
    f.constant = true;
    if (p[op.y].type == SignalType::flag) {
      f.value = op.bias != 0.0 ? 1 : 0;
    } else {
      const double v = std::ldexp(op.bias, fy);
      f.value = v >= 2147483647.0    ? 2147483647
                : v <= -2147483647.0 ? -2147483647
                : feeds_clamp(p, op.y) ? static_cast<std::int32_t>(std::trunc(v))  // a limit: inward (fx::min, fx::max)
                                       : static_cast<std::int32_t>(round_half_up(v));
    }
    f.acc_frac = fy;
    return f;
  }
  double sum_b = std::fabs(op.bias);  // sum of the B_k and |bias|, in value units (exact: powers of two times integers)
  for (const Term& t : op.terms) {
    FixedTerm ft;
    const int fa = p[t.a].frac;
    if (t.b >= 0) {
      ft.product = true;
      ft.coef = t.coef < 0.0 ? -1 : 1;
      ft.coef_frac = 0;
      sum_b += std::ldexp(1.0, 62 - fa - p[t.b].frac);
    } else {
      ft.coef_frac = constant_frac(t.coef);
      ft.coef = static_cast<std::int32_t>(round_half_up(std::ldexp(t.coef, ft.coef_frac)));
      ft.coef_error = std::fabs(t.coef - std::ldexp(static_cast<double>(ft.coef), -ft.coef_frac));
      sum_b += std::fabs(std::ldexp(static_cast<double>(ft.coef), 31 - ft.coef_frac - fa));
    }
    f.terms.push_back(ft);
  }
  // The largest F with 2^F sum_b <= 2^61 (sum_b widened by 2^-40 for its own rounding); then every
  // partial sum is below 2^61 + n + 1 < 2^62.
  int e = 0;
  const double m = std::frexp(sum_b * (1.0 + std::ldexp(1.0, -40)), &e);  // = m 2^e, m in [0.5, 1)
  const int F = 61 - e + (m == 0.5 ? 1 : 0);
  f.acc_frac = F;
  f.bias = round_half_up(std::ldexp(op.bias, F));
  f.bias_error = std::fabs(op.bias - std::ldexp(static_cast<double>(f.bias), -F));
  for (std::size_t k = 0; k < op.terms.size(); ++k) {
    const Term& t = op.terms[k];
    FixedTerm& ft = f.terms[k];
    const int frac = ft.coef_frac + p[t.a].frac + (t.b >= 0 ? p[t.b].frac : 0);
    ft.shift = frac - F;
    if (ft.shift < -31) unsupported(p, op, "a term's left shift exceeds 31 bits");  // excluded by the bound on F
  }
  f.round_shift = F - fy;
  return f;
}

}  // namespace

std::vector<FixedOp> fixed_plan(const Program& p) {
  std::vector<FixedOp> plan;
  plan.reserve(p.ops.size());
  for (const Op& op : p.ops) {
    if (op.kind == OpKind::sum) {
      plan.push_back(plan_sum(p, op));
      continue;
    }
    FixedOp f;
    f.fy = p[op.y].frac;
    f.fa = op.a >= 0 ? p[op.a].frac : 0;
    f.fb = op.b >= 0 ? p[op.b].frac : 0;
    switch (op.kind) {
      case OpKind::div: {
        // a 2^shift must fit int64: |a| < 2^31, or a constant numerator's own raw value.
        f.shift = f.fy + f.fb - f.fa;
        const double a_max = is_constant(p, op.a) ? std::fabs(std::ldexp(p[op.a].range.hi, f.fa)) : 2147483648.0;
        if (f.shift > 62 || !(std::ldexp(a_max, f.shift) < std::ldexp(1.0, 63)))
          unsupported(p, op, "division shift " + std::to_string(f.shift) + " overflows the numerator");
        break;
      }
      case OpKind::sqrt:
        f.shift = 2 * f.fy - f.fa;
        if (f.shift > 33) unsupported(p, op, "square-root shift " + std::to_string(f.shift) + " > 33");
        break;
      case OpKind::sin:
      case OpKind::cos:
        if (f.fa < -31 || f.fa > 60 || f.fy > 50) unsupported(p, op, "angle or result format out of the sine's domain");
        break;
      case OpKind::wrap:
        if (f.fa < -31 || f.fa > 59) unsupported(p, op, "angle format out of wrap's domain");
        break;
      default:
        break;
    }
    plan.push_back(f);
  }
  return plan;
}

}  // namespace amcgen::codegen
