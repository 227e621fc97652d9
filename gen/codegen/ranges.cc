#include "codegen/ranges.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace amcgen::codegen {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// pi rounded up and down to doubles.
constexpr double kPiUp = 3.1415926535897936;
constexpr double kPiDown = 3.1415926535897931;

// Outward rounding: a double operation whose result is inexact moves it one ulp outward. The residual
// of + is exact by TwoSum, of * by fma, and so on: the sign of the residual says which side the
// rounded result is on.
double add_dn(double a, double b) {
  const double s = a + b, bb = s - a, e = (a - (s - bb)) + (b - bb);
  return e < 0.0 ? std::nextafter(s, -kInf) : s;
}
double add_up(double a, double b) {
  const double s = a + b, bb = s - a, e = (a - (s - bb)) + (b - bb);
  return e > 0.0 ? std::nextafter(s, kInf) : s;
}
double mul_dn(double a, double b) {
  const double p = a * b;
  return std::fma(a, b, -p) < 0.0 ? std::nextafter(p, -kInf) : p;
}
double mul_up(double a, double b) {
  const double p = a * b;
  return std::fma(a, b, -p) > 0.0 ? std::nextafter(p, kInf) : p;
}
double div_dn(double a, double b) {
  const double q = a / b, r = std::fma(-q, b, a);  // a - q b exactly; a / b - q has the sign of r / b
  return (b > 0.0 ? r < 0.0 : r > 0.0) ? std::nextafter(q, -kInf) : q;
}
double div_up(double a, double b) {
  const double q = a / b, r = std::fma(-q, b, a);
  return (b > 0.0 ? r > 0.0 : r < 0.0) ? std::nextafter(q, kInf) : q;
}
double sqrt_dn(double a) {
  const double s = std::sqrt(a);
  return std::fma(-s, s, a) < 0.0 ? std::nextafter(s, 0.0) : s;
}
double sqrt_up(double a) {
  const double s = std::sqrt(a);
  return std::fma(-s, s, a) > 0.0 ? std::nextafter(s, kInf) : s;
}

struct Iv {
  double lo, hi;
};

Iv iv_mul(Iv a, Iv b) {
  const double c[4][2] = {{a.lo, b.lo}, {a.lo, b.hi}, {a.hi, b.lo}, {a.hi, b.hi}};
  Iv r{kInf, -kInf};
  for (const auto& x : c) {
    r.lo = std::min(r.lo, mul_dn(x[0], x[1]));
    r.hi = std::max(r.hi, mul_up(x[0], x[1]));
  }
  return r;
}

Iv iv_square(Iv a) {
  if (a.lo >= 0.0) return {mul_dn(a.lo, a.lo), mul_up(a.hi, a.hi)};
  if (a.hi <= 0.0) return {mul_dn(a.hi, a.hi), mul_up(a.lo, a.lo)};
  return {0.0, std::max(mul_up(a.lo, a.lo), mul_up(a.hi, a.hi))};
}

Iv iv_div(Iv a, Iv b) {
  const double c[4][2] = {{a.lo, b.lo}, {a.lo, b.hi}, {a.hi, b.lo}, {a.hi, b.hi}};
  Iv r{kInf, -kInf};
  for (const auto& x : c) {
    r.lo = std::min(r.lo, div_dn(x[0], x[1]));
    r.hi = std::max(r.hi, div_up(x[0], x[1]));
  }
  return r;
}

Iv hull(Iv a, Iv b) { return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)}; }

double interval_min_abs(const Range& r) { return r.lo > 0.0 ? r.lo : r.hi < 0.0 ? -r.hi : 0.0; }

Range make(Iv v, double min_abs = 0.0) {
  Range r{v.lo, v.hi, 0.0};
  r.min_abs = std::max(min_abs, interval_min_abs(r));
  return r;
}

Range sum_range(const Program& p, const Op& op) {
  Iv acc{op.bias, op.bias};
  for (const Term& t : op.terms) {
    const Range& a = p[t.a].range;
    Iv v;
    if (t.b < 0) {
      v = t.coef >= 0.0 ? Iv{mul_dn(t.coef, a.lo), mul_up(t.coef, a.hi)}
                        : Iv{mul_dn(t.coef, a.hi), mul_up(t.coef, a.lo)};
    } else {
      v = t.a == t.b ? iv_square({a.lo, a.hi}) : iv_mul({a.lo, a.hi}, {p[t.b].range.lo, p[t.b].range.hi});
      if (t.coef < 0.0) v = {-v.hi, -v.lo};
    }
    acc = {add_dn(acc.lo, v.lo), add_up(acc.hi, v.hi)};
  }
  // One term and no bias: |y| >= |c| min|x|, or min|a| min|b| (a guarded denominator times a sign).
  double min_abs = 0.0;
  if (op.bias == 0.0 && op.terms.size() == 1) {
    const Term& t = op.terms[0];
    min_abs = t.b < 0 ? mul_dn(std::fabs(t.coef), p[t.a].range.min_abs)
                      : mul_dn(p[t.a].range.min_abs, p[t.b].range.min_abs);
  }
  return make(acc, min_abs);
}

Range div_range(const Program& p, const Op& op) {
  const Range& a = p[op.a].range;
  const Range& b = p[op.b].range;
  const double m = std::max(b.min_abs, interval_min_abs(b));
  if (!(m > 0.0))
    throw std::logic_error("compute_ranges: '" + p[op.y].name + "' divides by '" + p[op.b].name +
                           "', whose range does not exclude 0");
  const Iv A{a.lo, a.hi};
  if (b.lo > 0.0 || b.hi < 0.0) return make(iv_div(A, {b.lo, b.hi}));
  // b in [lo, -m] u [m, hi]: the union of the two quotients.
  Iv r{kInf, -kInf};
  if (b.hi >= m) r = hull(r, iv_div(A, {m, b.hi}));
  if (b.lo <= -m) r = hull(r, iv_div(A, {b.lo, -m}));
  return make(r);
}

Range wrap_range(const Range& a) {
  if (a.lo > -kPiDown && a.hi <= kPiDown) return a;  // already in (-pi, pi]: wrap is the identity
  return Range{-kPiUp, kPiUp, 0.0};
}

}  // namespace

Range op_range(const Program& p, const Op& op) {
  auto r = [&](int s) { return p[s].range; };
  switch (op.kind) {
    case OpKind::sum: return sum_range(p, op);
    case OpKind::div: return div_range(p, op);
    case OpKind::sqrt: {
      const Range a = r(op.a);
      return make({sqrt_dn(std::max(a.lo, 0.0)), sqrt_up(std::max(a.hi, 0.0))});
    }
    case OpKind::sin:
    case OpKind::cos: return Range{-1.0, 1.0, 0.0};
    case OpKind::wrap: return wrap_range(r(op.a));
    case OpKind::min: return make({std::min(r(op.a).lo, r(op.b).lo), std::min(r(op.a).hi, r(op.b).hi)});
    case OpKind::max: return make({std::max(r(op.a).lo, r(op.b).lo), std::max(r(op.a).hi, r(op.b).hi)});
    case OpKind::select: {
      if (p[op.y].type == SignalType::flag) return Range{0.0, 1.0, 0.0};
      const Range a = r(op.a), b = r(op.b);
      return make(hull({a.lo, a.hi}, {b.lo, b.hi}), std::min(a.min_abs, b.min_abs));
    }
    case OpKind::less:
    case OpKind::finite:
    case OpKind::all:
    case OpKind::any: return Range{0.0, 1.0, 0.0};
  }
  return Range{};
}

void compute_ranges(Program& p) {
  for (const std::vector<int>* set : {&p.inputs, &p.states}) {
    for (int s : *set) {
      const Range& r = p[s].range;
      if (!(std::isfinite(r.lo) && std::isfinite(r.hi) && r.lo <= r.hi))
        throw std::logic_error("compute_ranges: '" + p[s].name + "' has no finite declared range");
    }
  }
  for (const Op& op : p.ops) {
    Signal& y = p[op.y];
    Range r = op_range(p, op);
    if (y.declared) {
      const Range d = y.range;
      if (d.lo > r.hi || d.hi < r.lo)
        throw std::logic_error("compute_ranges: the declared range of '" + y.name + "' is disjoint from its interval");
      r = Range{std::max(r.lo, d.lo), std::min(r.hi, d.hi), std::max(r.min_abs, d.min_abs)};
      r.min_abs = std::max(r.min_abs, interval_min_abs(r));
    }
    y.range = r;
  }
}

}  // namespace amcgen::codegen
