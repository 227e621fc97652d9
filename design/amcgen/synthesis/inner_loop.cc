#include "amcgen/synthesis/inner_loop.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "amcgen/numerics/riccati.h"
#include "amcgen/synthesis/hinf_synthesis.h"

namespace amcgen {

std::string to_string(InnerLoopMethod method) {
  switch (method) {
    case InnerLoopMethod::import: return "import";
    case InnerLoopMethod::lqr: return "lqr";
    case InnerLoopMethod::hinf: return "hinf";
  }
  return "unknown";
}

Eigen::MatrixXd inner_loop_gain(const Spec& spec) {
  const HoverModel& h = spec.hover_model;
  switch (spec.inner_loop.method) {
    case InnerLoopMethod::import: return spec.inner_loop.K;
    case InnerLoopMethod::lqr: return lqr(h.A, h.B, spec.inner_loop.Q, spec.inner_loop.R).K;
    case InnerLoopMethod::hinf: {
      const HinfSynthesis r = hinf_synthesis(spec);  // memoised: repeated calls are free
      if (!r.feasible) throw std::domain_error(fmt::format("{}: inner_loop.method hinf: {}", spec.file, r.why));
      return r.K;
    }
  }
  throw std::logic_error("inner_loop_gain: unknown method");
}

InnerClosedLoop inner_closed_loop(const Spec& spec, const Eigen::MatrixXd& K) {
  const HoverModel& h = spec.hover_model;
  const auto n = h.A.rows();
  InnerClosedLoop out;
  out.K = K;
  out.plant = make_state_space(h.A, h.B, Eigen::MatrixXd::Identity(n, n), Eigen::MatrixXd::Zero(n, h.B.cols()));
  const Eigen::MatrixXd C_b = output_matrix(h);
  out.closed = make_state_space(h.A - h.B * K, h.B, C_b, Eigen::MatrixXd::Zero(C_b.rows(), h.B.cols()));
  return out;
}

InnerClosedLoop inner_closed_loop(const Spec& spec) { return inner_closed_loop(spec, inner_loop_gain(spec)); }

DesiredGain desired_gain(const StateSpace& closed, const std::vector<std::string>& names) {
  DesiredGain out;
  const auto p = closed.outputs();
  if (p != closed.inputs()) {
    out.why = fmt::format("H_b(s) is {}x{}, not square: K_des needs as many outputs as inputs", p, closed.inputs());
    return out;
  }
  Eigen::FullPivLU<Eigen::MatrixXd> lu(closed.A);
  if (!lu.isInvertible()) {
    out.why = "A_bc is singular: the inner closed loop has a pole at s = 0";
    return out;
  }
  const Eigen::MatrixXd H0 = -closed.C * lu.solve(closed.B) + closed.D;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(H0, Eigen::ComputeFullU);
  const auto& sv = svd.singularValues();
  out.rcond = sv(0) > 0.0 ? sv(p - 1) / sv(0) : 0.0;
  if (out.rcond <= 100.0 * static_cast<double>(p) * std::numeric_limits<double>::epsilon()) {
    // The left singular vector of the smallest singular value names the outputs that cannot be set.
    const Eigen::VectorXd u = svd.matrixU().col(p - 1);
    std::string which;
    for (Eigen::Index i = 0; i < p; ++i)
      if (std::abs(u(i)) > 0.1) {
        const std::string name = static_cast<std::size_t>(i) < names.size() ? names[static_cast<std::size_t>(i)]
                                                                            : fmt::format("#{}", i);
        which += (which.empty() ? "" : ", ") + fmt::format("{} ({:+.3f})", name, u(i));
      }
    out.why = fmt::format("H_b(0) = C_b A_bc^-1 B_bc is singular (sigma_min/sigma_max = {:.2e}); no DC input "
                          "moves the output combination [{}]: a constant u_ad cannot hold it at a nonzero value "
                          "(e.g. a rate whose integral is a state the inner loop regulates)",
                          out.rcond, which);
    return out;
  }
  out.K_des = H0.inverse();  // K_des = -(C_b A_bc^-1 B_bc)^-1 = H_b(0)^-1
  return out;
}

}  // namespace amcgen
