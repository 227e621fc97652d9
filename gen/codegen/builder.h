#pragma once
// Building a Program (program.h) the way the equations read: signals are handles, and every helper
// appends the operations that compute its result. Constants are folded into coefficients: a term with
// coefficient 0 is dropped, a sum of no terms is its bias, and matrix products skip the structural
// zeros of constant matrices.
#include <array>
#include <string>
#include <vector>

#include "codegen/program.h"

namespace amcgen::codegen {

/// A signal handle, or a constant when `sig < 0` (its value in `value`).
struct Val {
  int sig = -1;
  double value = 0.0;
  bool is_const() const { return sig < 0; }
};
/// s * a * b, s = +1 or -1.
struct Prod {
  Val a, b;
  double s = 1.0;
};
using V3 = std::array<Val, 3>;
using M3 = std::array<V3, 3>;  ///< rows

class Builder {
 public:
  Val input(const std::string& name, Range range);
  /// A state with its value after amc_init() and a declared range; its next value is set with next().
  Val state(const std::string& name, double init, Range range);
  void next(Val state, Val value);
  /// Names `v` as an output of the program (copies it into an output signal).
  void output(const std::string& name, Val v);
  void status_bit(int bit, const std::string& name, Val flag);
  /// Replaces the declared range of an input or state (for a bound computed once the signals it
  /// depends on exist: state_bounds.h).
  void set_range(Val input_or_state, Range range);
  /// Declares a bound proved from the equations on a computed signal (Signal::declared): the interval
  /// propagation (ranges.h) intersects its result with it. A constant is left alone.
  void bound(Val v, Range range);
  template <std::size_t N>
  void bound(const std::array<Val, N>& v, Range range) {
    for (const Val& x : v) bound(x, range);
  }
  /// The analytic range of `v` over the program built so far (ranges.h; a constant: the point).
  Range range(Val v) const;
  /// The comment heading the next operations in the generated code (cite the equation).
  void section(const std::string& text) { pending_section_ = text; }

  static Val constant(double c) { return Val{-1, c}; }

  /// y = bias + sum c_k x_k; constants among the x_k fold into the bias. `name` may be empty.
  Val lin(const std::vector<std::pair<double, Val>>& terms, double bias = 0.0, const std::string& name = "");
  Val add(Val a, Val b, const std::string& name = "") { return lin({{1.0, a}, {1.0, b}}, 0.0, name); }
  Val sub(Val a, Val b, const std::string& name = "") { return lin({{1.0, a}, {-1.0, b}}, 0.0, name); }
  Val scale(double c, Val a, const std::string& name = "") { return lin({{c, a}}, 0.0, name); }
  Val mul(Val a, Val b, const std::string& name = "");
  /// y = sum_k s_k a_k b_k + sum_k c_k x_k: products and linear terms in one accumulation.
  Val dot(const std::vector<Prod>& products, const std::vector<std::pair<double, Val>>& linear = {},
          const std::string& name = "");
  Val div(Val a, Val b, const std::string& name = "");
  Val sqrt(Val a, const std::string& name = "");
  Val sin(Val a, const std::string& name = "");
  Val cos(Val a, const std::string& name = "");
  Val wrap(Val a, const std::string& name = "");
  Val min(Val a, Val b, const std::string& name = "");
  Val max(Val a, Val b, const std::string& name = "");
  Val clamp(Val a, double lo, double hi, const std::string& name = "") { return min(max(a, constant(lo)), constant(hi), name); }
  /// max(a, -a), declared >= 0 (the interval of a max does not know it).
  Val abs(Val a, const std::string& name = "");
  Val select(Val c, Val a, Val b, const std::string& name = "");
  Val less(Val a, Val b, const std::string& name = "");
  Val finite(Val a, const std::string& name = "");
  Val all(const std::vector<Val>& flags, const std::string& name = "");
  Val any(const std::vector<Val>& flags, const std::string& name = "");
  Val negate(Val flag, const std::string& name = "");  ///< !flag, as a select

  // 3-vectors and 3x3 matrices.
  V3 input3(const std::string& name, Range range);
  V3 add3(const V3& a, const V3& b, const std::string& name = "");
  V3 sub3(const V3& a, const V3& b, const std::string& name = "");
  V3 scale3(double c, const V3& a, const std::string& name = "");
  V3 cross(const V3& a, const V3& b, const std::string& name = "");
  Val dot3(const V3& a, const V3& b, const std::string& name = "");
  V3 matvec(const M3& A, const V3& x, const std::string& name = "");    ///< A x
  V3 matTvec(const M3& A, const V3& x, const std::string& name = "");   ///< A^T x
  M3 matmul(const M3& A, const M3& B, const std::string& name = "");    ///< A B
  /// A x for a constant matrix (rows x cols, row-major) and signals x: zero entries are skipped.
  std::vector<Val> const_matvec(const std::vector<std::vector<double>>& A, const std::vector<Val>& x,
                                const std::string& name);

  Program take();
  const Program& program() const { return p_; }

 private:
  Val emit(Op op, const std::string& name, SignalType type);
  int signal_of(Val v);  // a constant becomes a signal through a sum with only a bias
  std::string fresh(const std::string& name);

  Program p_;
  std::vector<std::pair<double, int>> constants_;  // the signal already holding each constant
  std::string pending_section_;
  long counter_ = 0;
};

}  // namespace amcgen::codegen
