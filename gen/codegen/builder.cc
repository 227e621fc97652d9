#include "codegen/builder.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>

#include "codegen/ranges.h"

namespace amcgen::codegen {

std::string Builder::fresh(const std::string& name) {
  std::string base = name.empty() ? "t" : name;
  for (const Signal& s : p_.signals)
    if (s.name == base) return base + "_" + std::to_string(++counter_);
  return name.empty() ? base + std::to_string(++counter_) : base;
}

Val Builder::emit(Op op, const std::string& name, SignalType type) {
  Signal s;
  s.name = fresh(name);
  s.type = type;
  p_.signals.push_back(s);
  op.y = static_cast<int>(p_.signals.size()) - 1;
  op.section = pending_section_;
  pending_section_.clear();
  p_.ops.push_back(op);
  return Val{op.y, 0.0};
}

int Builder::signal_of(Val v) {
  if (!v.is_const()) return v.sig;
  for (const auto& [c, s] : constants_)
    if (c == v.value && !std::signbit(c) == !std::signbit(v.value)) return s;
  Op op;
  op.kind = OpKind::sum;
  op.bias = v.value;
  const std::string saved = pending_section_;  // a constant does not take the next section's heading
  pending_section_.clear();
  const int s = emit(op, "", SignalType::real).sig;
  pending_section_ = saved;
  constants_.emplace_back(v.value, s);
  return s;
}

Val Builder::input(const std::string& name, Range range) {
  Signal s;
  s.name = fresh(name);
  s.kind = SignalKind::input;
  s.range = range;
  p_.signals.push_back(s);
  p_.inputs.push_back(static_cast<int>(p_.signals.size()) - 1);
  return Val{p_.inputs.back(), 0.0};
}

Val Builder::state(const std::string& name, double init, Range range) {
  Signal s;
  s.name = fresh(name);
  s.kind = SignalKind::state;
  s.range = range;
  s.init = init;
  p_.signals.push_back(s);
  p_.states.push_back(static_cast<int>(p_.signals.size()) - 1);
  return Val{p_.states.back(), 0.0};
}

void Builder::next(Val state, Val value) {
  if (state.is_const() || p_[state.sig].kind != SignalKind::state)
    throw std::logic_error("Builder::next: not a state");
  // The committed value gets a signal of its own, so that a state's next value is never an input.
  p_[state.sig].next = lin({{1.0, value}}, 0.0, p_[state.sig].name + "_next").sig;
}

void Builder::set_range(Val v, Range range) {
  if (v.is_const() || (p_[v.sig].kind != SignalKind::input && p_[v.sig].kind != SignalKind::state))
    throw std::logic_error("Builder::set_range: not an input or a state");
  p_[v.sig].range = range;
}

void Builder::bound(Val v, Range range) {
  if (v.is_const()) return;
  Signal& s = p_[v.sig];
  if (s.kind == SignalKind::input || s.kind == SignalKind::state)
    throw std::logic_error("Builder::bound: '" + s.name + "' has a declared range of its own");
  if (s.declared)
    range = Range{std::max(range.lo, s.range.lo), std::min(range.hi, s.range.hi), std::max(range.min_abs, s.range.min_abs)};
  s.declared = true;
  s.range = range;
}

Range Builder::range(Val v) const {
  if (v.is_const()) return Range{v.value, v.value, std::fabs(v.value)};
  Program p = p_;
  compute_ranges(p);
  return p[v.sig].range;
}

void Builder::output(const std::string& name, Val v) {
  Val o = lin({{1.0, v}}, 0.0, name);
  if (o.is_const()) o = Val{signal_of(o), 0.0};
  p_[o.sig].kind = SignalKind::output;
  p_.outputs.push_back(o.sig);
}

void Builder::status_bit(int bit, const std::string& name, Val flag) {
  p_.status.push_back({bit, signal_of(flag), name});
}

Val Builder::lin(const std::vector<std::pair<double, Val>>& terms, double bias, const std::string& name) {
  Op op;
  op.kind = OpKind::sum;
  op.bias = bias;
  for (const auto& [c, x] : terms) {
    if (c == 0.0) continue;
    if (x.is_const()) {
      op.bias += c * x.value;
    } else {
      op.terms.push_back(Term{c, x.sig, -1});
    }
  }
  if (op.terms.empty()) return constant(op.bias);
  // A copy y = x of a signal with no name of its own is the signal itself.
  if (name.empty() && op.bias == 0.0 && op.terms.size() == 1 && op.terms[0].coef == 1.0)
    return Val{op.terms[0].a, 0.0};
  return emit(op, name, SignalType::real);
}

Val Builder::dot(const std::vector<Prod>& products, const std::vector<std::pair<double, Val>>& linear,
                 const std::string& name) {
  Op op;
  op.kind = OpKind::sum;
  for (const auto& [a, b, s] : products) {
    if (s != 1.0 && s != -1.0) throw std::logic_error("Builder::dot: a product's sign must be +1 or -1");
    if (a.is_const() && b.is_const()) {
      op.bias += s * a.value * b.value;
    } else if (a.is_const() || b.is_const()) {
      const double c = s * (a.is_const() ? a.value : b.value);
      if (c != 0.0) op.terms.push_back(Term{c, a.is_const() ? b.sig : a.sig, -1});
    } else {
      op.terms.push_back(Term{s, a.sig, b.sig});
    }
  }
  for (const auto& [c, x] : linear) {
    if (c == 0.0) continue;
    if (x.is_const())
      op.bias += c * x.value;
    else
      op.terms.push_back(Term{c, x.sig, -1});
  }
  if (op.terms.empty()) return constant(op.bias);
  if (name.empty() && op.bias == 0.0 && op.terms.size() == 1 && op.terms[0].coef == 1.0 && op.terms[0].b < 0)
    return Val{op.terms[0].a, 0.0};
  return emit(op, name, SignalType::real);
}

Val Builder::mul(Val a, Val b, const std::string& name) { return dot({{a, b}}, {}, name); }

Val Builder::div(Val a, Val b, const std::string& name) {
  if (b.is_const()) {
    if (b.value == 0.0) throw std::logic_error("Builder::div: division by the constant 0");
    return scale(1.0 / b.value, a, name);
  }
  if (a.is_const() && a.value == 0.0) return constant(0.0);
  Op op;
  op.kind = OpKind::div;
  op.a = signal_of(a);
  op.b = b.sig;
  return emit(op, name, SignalType::real);
}

namespace {
Op unary(OpKind k, int a) {
  Op op;
  op.kind = k;
  op.a = a;
  return op;
}
}  // namespace

Val Builder::sqrt(Val a, const std::string& name) {
  if (a.is_const()) return constant(std::sqrt(std::max(a.value, 0.0)));
  return emit(unary(OpKind::sqrt, a.sig), name, SignalType::real);
}
Val Builder::sin(Val a, const std::string& name) {
  if (a.is_const()) return constant(std::sin(a.value));
  return emit(unary(OpKind::sin, a.sig), name, SignalType::real);
}
Val Builder::cos(Val a, const std::string& name) {
  if (a.is_const()) return constant(std::cos(a.value));
  return emit(unary(OpKind::cos, a.sig), name, SignalType::real);
}
Val Builder::wrap(Val a, const std::string& name) {
  if (a.is_const()) throw std::logic_error("Builder::wrap: of a constant");
  return emit(unary(OpKind::wrap, a.sig), name, SignalType::real);
}

Val Builder::min(Val a, Val b, const std::string& name) {
  if (a.is_const() && b.is_const()) return constant(std::min(a.value, b.value));
  Op op;
  op.kind = OpKind::min;
  op.a = signal_of(a);
  op.b = signal_of(b);
  return emit(op, name, SignalType::real);
}
Val Builder::max(Val a, Val b, const std::string& name) {
  if (a.is_const() && b.is_const()) return constant(std::max(a.value, b.value));
  Op op;
  op.kind = OpKind::max;
  op.a = signal_of(a);
  op.b = signal_of(b);
  return emit(op, name, SignalType::real);
}

Val Builder::abs(Val a, const std::string& name) {
  const Val r = max(a, scale(-1.0, a), name);
  bound(r, Range{0.0, std::numeric_limits<double>::infinity(), 0.0});
  return r;
}

Val Builder::select(Val c, Val a, Val b, const std::string& name) {
  if (c.is_const()) return c.value != 0.0 ? a : b;
  Op op;
  op.kind = OpKind::select;
  op.c = c.sig;
  op.a = signal_of(a);
  op.b = signal_of(b);
  return emit(op, name, p_[op.a].type);
}

Val Builder::less(Val a, Val b, const std::string& name) {
  if (a.is_const() && b.is_const()) return constant(a.value < b.value ? 1.0 : 0.0);
  Op op;
  op.kind = OpKind::less;
  op.a = signal_of(a);
  op.b = signal_of(b);
  return emit(op, name, SignalType::flag);
}

Val Builder::finite(Val a, const std::string& name) {
  if (a.is_const()) return constant(std::isfinite(a.value) ? 1.0 : 0.0);
  return emit(unary(OpKind::finite, a.sig), name, SignalType::flag);
}

namespace {

// all/any of the non-constant flags; a constant that decides the result returns it.
Val flag_chain(Builder& b, OpKind k, const std::vector<Val>& flags, const std::string& name,
               const std::function<Val(Op, const std::string&)>& emit) {
  const double absorbing = k == OpKind::all ? 0.0 : 1.0;
  Op op;
  op.kind = k;
  for (const Val& f : flags) {
    if (f.is_const()) {
      if ((f.value != 0.0) == (absorbing != 0.0)) return Builder::constant(absorbing);
      continue;
    }
    op.args.push_back(f.sig);
  }
  (void)b;
  if (op.args.empty()) return Builder::constant(1.0 - absorbing);
  if (op.args.size() == 1 && name.empty()) return Val{op.args[0], 0.0};
  return emit(op, name);
}

}  // namespace

Val Builder::all(const std::vector<Val>& flags, const std::string& name) {
  return flag_chain(*this, OpKind::all, flags, name,
                    [this](Op op, const std::string& n) { return emit(op, n, SignalType::flag); });
}

Val Builder::any(const std::vector<Val>& flags, const std::string& name) {
  return flag_chain(*this, OpKind::any, flags, name,
                    [this](Op op, const std::string& n) { return emit(op, n, SignalType::flag); });
}

Val Builder::negate(Val flag, const std::string& name) {
  if (flag.is_const()) return constant(flag.value != 0.0 ? 0.0 : 1.0);
  Op one_op, zero_op;
  one_op.bias = 1.0;
  const int one = emit(one_op, "", SignalType::flag).sig;
  const int zero = emit(zero_op, "", SignalType::flag).sig;
  Op op;
  op.kind = OpKind::select;
  op.c = flag.sig;
  op.a = zero;
  op.b = one;
  return emit(op, name, SignalType::flag);
}

namespace {
std::string idx(const std::string& name, int i) { return name.empty() ? "" : name + "_" + std::to_string(i); }
}  // namespace

V3 Builder::input3(const std::string& name, Range range) {
  return {input(idx(name, 0), range), input(idx(name, 1), range), input(idx(name, 2), range)};
}
V3 Builder::add3(const V3& a, const V3& b, const std::string& name) {
  V3 r;
  for (int i = 0; i < 3; ++i) r[i] = add(a[i], b[i], idx(name, i));
  return r;
}
V3 Builder::sub3(const V3& a, const V3& b, const std::string& name) {
  V3 r;
  for (int i = 0; i < 3; ++i) r[i] = sub(a[i], b[i], idx(name, i));
  return r;
}
V3 Builder::scale3(double c, const V3& a, const std::string& name) {
  V3 r;
  for (int i = 0; i < 3; ++i) r[i] = scale(c, a[i], idx(name, i));
  return r;
}
V3 Builder::cross(const V3& a, const V3& b, const std::string& name) {
  V3 r;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    r[i] = dot({{a[j], b[k]}, {a[k], b[j], -1.0}}, {}, idx(name, i));
  }
  return r;
}
Val Builder::dot3(const V3& a, const V3& b, const std::string& name) {
  return dot({{a[0], b[0]}, {a[1], b[1]}, {a[2], b[2]}}, {}, name);
}
V3 Builder::matvec(const M3& A, const V3& x, const std::string& name) {
  V3 r;
  for (int i = 0; i < 3; ++i) r[i] = dot({{A[i][0], x[0]}, {A[i][1], x[1]}, {A[i][2], x[2]}}, {}, idx(name, i));
  return r;
}
V3 Builder::matTvec(const M3& A, const V3& x, const std::string& name) {
  V3 r;
  for (int i = 0; i < 3; ++i) r[i] = dot({{A[0][i], x[0]}, {A[1][i], x[1]}, {A[2][i], x[2]}}, {}, idx(name, i));
  return r;
}
M3 Builder::matmul(const M3& A, const M3& B, const std::string& name) {
  M3 C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      C[i][j] = dot({{A[i][0], B[0][j]}, {A[i][1], B[1][j]}, {A[i][2], B[2][j]}}, {},
                    name.empty() ? "" : name + "_" + std::to_string(i) + std::to_string(j));
  return C;
}

std::vector<Val> Builder::const_matvec(const std::vector<std::vector<double>>& A, const std::vector<Val>& x,
                                       const std::string& name) {
  std::vector<Val> y;
  for (std::size_t i = 0; i < A.size(); ++i) {
    if (A[i].size() != x.size()) throw std::logic_error("Builder::const_matvec: " + name + ": dimension mismatch");
    std::vector<std::pair<double, Val>> t;
    for (std::size_t j = 0; j < x.size(); ++j) t.emplace_back(A[i][j], x[j]);
    y.push_back(lin(t, 0.0, idx(name, static_cast<int>(i))));
  }
  return y;
}

Program Builder::take() {
  check_program(p_);
  return std::move(p_);
}

}  // namespace amcgen::codegen
