#include "amcgen/numerics/state_space.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include "amcgen/numerics/require.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;


void require_same_time(const StateSpace& a, const StateSpace& b, const char* who) {
  require(a.Ts == b.Ts, fmt::format("{}: sample times differ ({} s vs {} s)", who, a.Ts, b.Ts));
}

// Orthonormal basis of the range of M (columns), rank decided by singular values > tol.
MatrixXd orth(const MatrixXd& M, double tol) {
  if (M.cols() == 0 || M.rows() == 0) return MatrixXd(M.rows(), 0);
  Eigen::JacobiSVD<MatrixXd> svd(M, Eigen::ComputeFullU);
  Index r = 0;
  for (Index i = 0; i < svd.singularValues().size(); ++i)
    if (svd.singularValues()(i) > tol) ++r;
  return svd.matrixU().leftCols(r);
}

// Orthonormal basis of the reachable subspace of (A, B): Krylov directions
// orthogonalised against the basis so far (twice, for numerical orthogonality).
MatrixXd reachable_basis(const MatrixXd& A, const MatrixXd& B, double tol) {
  const Index n = A.rows();
  MatrixXd basis = orth(B, tol);
  MatrixXd fresh = basis;
  while (basis.cols() < n && fresh.cols() > 0) {
    MatrixXd W = A * fresh;
    for (int pass = 0; pass < 2; ++pass) W -= basis * (basis.transpose() * W);
    fresh = orth(W, tol);
    if (fresh.cols() == 0) break;
    MatrixXd grown(n, basis.cols() + fresh.cols());
    grown << basis, fresh;
    basis = grown;
  }
  return basis;
}

}  // namespace

void check_state_space(const StateSpace& s, const char* who) {
  const Index n = s.A.rows();
  require(s.A.cols() == n, fmt::format("{}: A is {}x{}, not square", who, s.A.rows(), s.A.cols()));
  require(s.B.rows() == n, fmt::format("{}: B has {} rows, A has {}", who, s.B.rows(), n));
  require(s.C.cols() == n, fmt::format("{}: C has {} columns, A has {} rows", who, s.C.cols(), n));
  require(s.D.rows() == s.C.rows(),
          fmt::format("{}: D has {} rows, C has {}", who, s.D.rows(), s.C.rows()));
  require(s.D.cols() == s.B.cols(),
          fmt::format("{}: D has {} columns, B has {}", who, s.D.cols(), s.B.cols()));
  require(std::isfinite(s.Ts) && s.Ts >= 0.0, fmt::format("{}: sample time {} is not >= 0", who, s.Ts));
  auto finite = [&](const MatrixXd& M, const char* name) {
    for (Index i = 0; i < M.rows(); ++i)
      for (Index j = 0; j < M.cols(); ++j)
        require(std::isfinite(M(i, j)),
                fmt::format("{}: {}({}, {}) = {} is not finite", who, name, i, j, M(i, j)));
  };
  finite(s.A, "A");
  finite(s.B, "B");
  finite(s.C, "C");
  finite(s.D, "D");
}

StateSpace make_state_space(MatrixXd A, MatrixXd B, MatrixXd C, MatrixXd D, double Ts) {
  StateSpace s{std::move(A), std::move(B), std::move(C), std::move(D), Ts};
  check_state_space(s, "state_space");
  return s;
}

StateSpace static_gain(const MatrixXd& D, double Ts) {
  return make_state_space(MatrixXd(0, 0), MatrixXd(0, D.cols()), MatrixXd(D.rows(), 0), D, Ts);
}

Eigen::VectorXcd poles(const StateSpace& sys) {
  if (sys.states() == 0) return Eigen::VectorXcd(0);
  return Eigen::EigenSolver<MatrixXd>(sys.A, false).eigenvalues();
}

double spectral_abscissa(const MatrixXd& A) {
  if (A.rows() == 0) return -std::numeric_limits<double>::infinity();
  return Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues().real().maxCoeff();
}

double spectral_radius(const MatrixXd& A) {
  if (A.rows() == 0) return 0.0;
  return Eigen::EigenSolver<MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

bool is_stable(const StateSpace& sys) {
  if (sys.states() == 0) return true;
  return sys.discrete() ? spectral_radius(sys.A) < 1.0 : spectral_abscissa(sys.A) < 0.0;
}

MatrixXcd evaluate(const StateSpace& sys, std::complex<double> s) {
  const Index n = sys.states();
  MatrixXcd G = sys.D.cast<std::complex<double>>();
  if (n == 0) return G;
  MatrixXcd M = -sys.A.cast<std::complex<double>>();
  M.diagonal().array() += s;
  Eigen::PartialPivLU<MatrixXcd> lu(M);
  // A pivot of exactly zero (or a non-finite solve) means s is a pole of G.
  MatrixXcd X = lu.solve(sys.B.cast<std::complex<double>>());
  if (!X.allFinite())
    throw std::domain_error(fmt::format("evaluate: s = {}{:+}j is a pole", s.real(), s.imag()));
  G += sys.C.cast<std::complex<double>>() * X;
  return G;
}

MatrixXcd freqresp(const StateSpace& sys, double omega) {
  const std::complex<double> jw(0.0, omega);
  return evaluate(sys, sys.discrete() ? std::exp(jw * sys.Ts) : jw);
}

StateSpace series(const StateSpace& G1, const StateSpace& G2) {
  require_same_time(G1, G2, "series");
  require(G1.outputs() == G2.inputs(), fmt::format("series: G1 has {} outputs, G2 has {} inputs",
                                                   G1.outputs(), G2.inputs()));
  const Index n1 = G1.states(), n2 = G2.states();
  StateSpace s;
  s.Ts = G1.Ts;
  s.A = MatrixXd::Zero(n1 + n2, n1 + n2);
  s.A.topLeftCorner(n1, n1) = G1.A;
  s.A.bottomLeftCorner(n2, n1) = G2.B * G1.C;
  s.A.bottomRightCorner(n2, n2) = G2.A;
  s.B.resize(n1 + n2, G1.inputs());
  s.B << G1.B, G2.B * G1.D;
  s.C.resize(G2.outputs(), n1 + n2);
  s.C << G2.D * G1.C, G2.C;
  s.D = G2.D * G1.D;
  return s;
}

StateSpace parallel(const StateSpace& G1, const StateSpace& G2) {
  require_same_time(G1, G2, "parallel");
  require(G1.inputs() == G2.inputs() && G1.outputs() == G2.outputs(),
          fmt::format("parallel: G1 is {}x{}, G2 is {}x{}", G1.outputs(), G1.inputs(),
                      G2.outputs(), G2.inputs()));
  StateSpace s = stack_outputs(G1, G2);
  s.C.resize(G1.outputs(), G1.states() + G2.states());
  s.C << G1.C, G2.C;
  s.D = G1.D + G2.D;
  return s;
}

StateSpace append(const StateSpace& G1, const StateSpace& G2) {
  require_same_time(G1, G2, "append");
  const Index n1 = G1.states(), n2 = G2.states();
  StateSpace s;
  s.Ts = G1.Ts;
  s.A = MatrixXd::Zero(n1 + n2, n1 + n2);
  s.A.topLeftCorner(n1, n1) = G1.A;
  s.A.bottomRightCorner(n2, n2) = G2.A;
  s.B = MatrixXd::Zero(n1 + n2, G1.inputs() + G2.inputs());
  s.B.topLeftCorner(n1, G1.inputs()) = G1.B;
  s.B.bottomRightCorner(n2, G2.inputs()) = G2.B;
  s.C = MatrixXd::Zero(G1.outputs() + G2.outputs(), n1 + n2);
  s.C.topLeftCorner(G1.outputs(), n1) = G1.C;
  s.C.bottomRightCorner(G2.outputs(), n2) = G2.C;
  s.D = MatrixXd::Zero(G1.outputs() + G2.outputs(), G1.inputs() + G2.inputs());
  s.D.topLeftCorner(G1.outputs(), G1.inputs()) = G1.D;
  s.D.bottomRightCorner(G2.outputs(), G2.inputs()) = G2.D;
  return s;
}

StateSpace stack_outputs(const StateSpace& G1, const StateSpace& G2) {
  require(G1.inputs() == G2.inputs(),
          fmt::format("stack_outputs: G1 has {} inputs, G2 has {}", G1.inputs(), G2.inputs()));
  StateSpace s = append(G1, G2);
  s.B.resize(G1.states() + G2.states(), G1.inputs());
  s.B << G1.B, G2.B;
  s.D.resize(G1.outputs() + G2.outputs(), G1.inputs());
  s.D << G1.D, G2.D;
  return s;
}

StateSpace stack_inputs(const StateSpace& G1, const StateSpace& G2) {
  require(G1.outputs() == G2.outputs(),
          fmt::format("stack_inputs: G1 has {} outputs, G2 has {}", G1.outputs(), G2.outputs()));
  StateSpace s = append(G1, G2);
  s.C.resize(G1.outputs(), G1.states() + G2.states());
  s.C << G1.C, G2.C;
  s.D.resize(G1.outputs(), G1.inputs() + G2.inputs());
  s.D << G1.D, G2.D;
  return s;
}

StateSpace feedback(const StateSpace& G, const StateSpace& H, int sign) {
  require_same_time(G, H, "feedback");
  require(sign == 1 || sign == -1, fmt::format("feedback: sign {} is not +1 or -1", sign));
  require(H.inputs() == G.outputs() && H.outputs() == G.inputs(),
          fmt::format("feedback: G is {}x{}, H is {}x{} (needs {}x{})", G.outputs(), G.inputs(),
                      H.outputs(), H.inputs(), G.inputs(), G.outputs()));
  // e = r + s H_out, H_out = Ch xh + Dh y, y = Cg xg + Dg e
  // => (I - s Dg Dh) y = Cg xg + s Dg Ch xh + Dg r
  const double s = sign;
  const Index p = G.outputs();
  MatrixXd E = MatrixXd::Identity(p, p) - s * G.D * H.D;
  Eigen::FullPivLU<MatrixXd> lu(E);
  if (!lu.isInvertible()) throw std::domain_error("feedback: I - sign*Dg*Dh is singular (ill-posed loop)");
  const MatrixXd Ei = lu.inverse();
  const Index ng = G.states(), nh = H.states();
  // y = Ei (Cg xg + s Dg Ch xh + Dg r)
  MatrixXd Cy(p, ng + nh);
  Cy << Ei * G.C, s * Ei * G.D * H.C;
  const MatrixXd Dy = Ei * G.D;
  // e = r + s (Ch xh + Dh y)
  MatrixXd Ce(G.inputs(), ng + nh);
  Ce << MatrixXd::Zero(G.inputs(), ng), s * H.C;
  Ce += s * H.D * Cy;
  const MatrixXd De = MatrixXd::Identity(G.inputs(), G.inputs()) + s * H.D * Dy;
  StateSpace out;
  out.Ts = G.Ts;
  out.A = MatrixXd::Zero(ng + nh, ng + nh);
  out.A.topLeftCorner(ng, ng) = G.A;
  out.A.bottomRightCorner(nh, nh) = H.A;
  out.A.topRows(ng) += G.B * Ce;
  out.A.bottomRows(nh) += H.B * Cy;
  out.B.resize(ng + nh, G.inputs());
  out.B << G.B * De, H.B * Dy;
  out.C = Cy;
  out.D = Dy;
  return out;
}

StateSpace subsystem(const StateSpace& G, const std::vector<int>& outputs,
                     const std::vector<int>& inputs) {
  for (int i : outputs)
    require(i >= 0 && i < G.outputs(), fmt::format("subsystem: output {} out of 0..{}", i, G.outputs() - 1));
  for (int j : inputs)
    require(j >= 0 && j < G.inputs(), fmt::format("subsystem: input {} out of 0..{}", j, G.inputs() - 1));
  StateSpace s;
  s.Ts = G.Ts;
  s.A = G.A;
  s.B.resize(G.states(), static_cast<Index>(inputs.size()));
  s.C.resize(static_cast<Index>(outputs.size()), G.states());
  s.D.resize(static_cast<Index>(outputs.size()), static_cast<Index>(inputs.size()));
  for (std::size_t j = 0; j < inputs.size(); ++j) s.B.col(j) = G.B.col(inputs[j]);
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    s.C.row(i) = G.C.row(outputs[i]);
    for (std::size_t j = 0; j < inputs.size(); ++j) s.D(i, j) = G.D(outputs[i], inputs[j]);
  }
  return s;
}

StateSpace minimal_realisation(const StateSpace& sys, double tol) {
  check_state_space(sys, "minimal_realisation");
  if (sys.states() == 0) return sys;
  if (tol < 0.0) {
    const double scale = std::max({sys.A.norm(), sys.B.norm(), sys.C.norm(), 1.0});
    tol = static_cast<double>(sys.states()) * std::numeric_limits<double>::epsilon() * scale;
  }
  // Reachable part, then the observable part of that (observability = reachability of the dual).
  const MatrixXd Vr = reachable_basis(sys.A, sys.B, tol);
  const MatrixXd Ar = Vr.transpose() * sys.A * Vr, Br = Vr.transpose() * sys.B, Cr = sys.C * Vr;
  const MatrixXd Vo = reachable_basis(Ar.transpose(), Cr.transpose(), tol);
  StateSpace out;
  out.Ts = sys.Ts;
  out.A = Vo.transpose() * Ar * Vo;
  out.B = Vo.transpose() * Br;
  out.C = Cr * Vo;
  out.D = sys.D;
  return out;
}

StateSpace transfer_function(const std::vector<double>& num_in, const std::vector<double>& den_in,
                             double Ts) {
  std::vector<double> num = num_in, den = den_in;
  auto strip = [](std::vector<double>& v) {
    std::size_t k = 0;
    while (k < v.size() && v[k] == 0.0) ++k;
    v.erase(v.begin(), v.begin() + static_cast<long>(k));
  };
  for (double c : num) require(std::isfinite(c), "transfer_function: numerator has a non-finite coefficient");
  for (double c : den) require(std::isfinite(c), "transfer_function: denominator has a non-finite coefficient");
  strip(num);
  strip(den);
  require(!den.empty(), "transfer_function: denominator is zero");
  if (num.empty()) num = {0.0};
  const int n = static_cast<int>(den.size()) - 1;
  const int deg_num = static_cast<int>(num.size()) - 1;
  require(deg_num <= n, fmt::format("transfer_function: improper (numerator degree {} > denominator degree {})",
                                    deg_num, n));
  const double a0 = den[0];
  std::vector<double> a(den.size()), b(static_cast<std::size_t>(n) + 1, 0.0);
  for (std::size_t k = 0; k < den.size(); ++k) a[k] = den[k] / a0;
  for (int k = 0; k <= deg_num; ++k) b[static_cast<std::size_t>(n - deg_num + k)] = num[static_cast<std::size_t>(k)] / a0;
  // Controllable canonical form: x1' = x2, ..., xn' = -a_n x1 - ... - a_1 xn + u.
  StateSpace s;
  s.Ts = Ts;
  s.A = MatrixXd::Zero(n, n);
  s.B = MatrixXd::Zero(n, 1);
  s.C = MatrixXd::Zero(1, n);
  s.D = MatrixXd::Constant(1, 1, b[0]);
  if (n > 0) {
    s.A.topRightCorner(n - 1, n - 1).setIdentity();
    for (int k = 0; k < n; ++k) s.A(n - 1, k) = -a[static_cast<std::size_t>(n - k)];
    s.B(n - 1, 0) = 1.0;
    for (int k = 0; k < n; ++k)
      s.C(0, k) = b[static_cast<std::size_t>(n - k)] - a[static_cast<std::size_t>(n - k)] * b[0];
  }
  check_state_space(s, "transfer_function");
  return s;
}

StateSpace diagonal(const std::vector<StateSpace>& channels) {
  require(!channels.empty(), "diagonal: no channels");
  StateSpace s = channels.front();
  for (std::size_t k = 1; k < channels.size(); ++k) s = append(s, channels[k]);
  return s;
}

}  // namespace amcgen
