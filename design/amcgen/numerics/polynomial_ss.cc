#include "amcgen/numerics/polynomial_ss.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "amcgen/numerics/structure.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

void accumulate(PolynomialSS& G, std::size_t k, const MatrixXd& term) {
  if (G.poly.size() <= k) {
    G.poly.resize(k + 1, MatrixXd::Zero(G.rows(), G.cols()));
    G.scale.resize(k + 1, 0.0);
  }
  G.poly[k] += term;
  G.scale[k] += term.norm();
}

StateSpace strictly_proper(MatrixXd A, MatrixXd B, MatrixXd C) {
  const Index p = C.rows(), m = B.cols();
  return StateSpace{std::move(A), std::move(B), std::move(C), MatrixXd::Zero(p, m), 0.0};
}

}  // namespace

PolynomialSS to_polynomial(const StateSpace& G) {
  check_state_space(G, "to_polynomial");
  if (G.discrete()) throw std::invalid_argument("to_polynomial: continuous-time systems only");
  PolynomialSS out;
  out.sp = strictly_proper(G.A, G.B, G.C);
  out.poly = {G.D};
  out.scale = {G.D.norm()};
  return out;
}

PolynomialSS multiply(const PolynomialSS& L, const PolynomialSS& R) {
  if (L.cols() != R.rows())
    throw std::invalid_argument(fmt::format("multiply: left is {}x{}, right is {}x{}", L.rows(), L.cols(), R.rows(), R.cols()));
  const Index nL = L.sp.states(), nR = R.sp.states();
  const MatrixXd &AL = L.sp.A, &BL = L.sp.B, &CL = L.sp.C, &AR = R.sp.A, &BR = R.sp.B, &CR = R.sp.C;
  // State order [x_R; x_L]: x_R' = A_R x_R + B_R u; x_L' = A_L x_L + B_L C_R x_R + (sum_k A_L^k B_L R_k) u;
  // y = (sum_k L_k C_R A_R^k) x_R + C_L x_L. This is L_sp R_sp + L_sp R_poly + L_poly R_sp exactly.
  MatrixXd B2 = MatrixXd::Zero(nL, R.cols());
  {
    MatrixXd AkB = BL;  // A_L^k B_L
    for (std::size_t k = 0; k < R.poly.size(); ++k) {
      B2 += AkB * R.poly[k];
      AkB = AL * AkB;
    }
  }
  MatrixXd C3 = MatrixXd::Zero(L.rows(), nR);
  {
    MatrixXd CAk = CR;  // C_R A_R^k
    for (std::size_t k = 0; k < L.poly.size(); ++k) {
      C3 += L.poly[k] * CAk;
      CAk = CAk * AR;
    }
  }
  PolynomialSS out;
  MatrixXd A = MatrixXd::Zero(nR + nL, nR + nL);
  A.topLeftCorner(nR, nR) = AR;
  A.bottomLeftCorner(nL, nR) = BL * CR;
  A.bottomRightCorner(nL, nL) = AL;
  MatrixXd B(nR + nL, R.cols());
  B << BR, B2;
  MatrixXd C(L.rows(), nR + nL);
  C << C3, CL;
  out.sp = strictly_proper(A, B, C);
  out.poly = {MatrixXd::Zero(L.rows(), R.cols())};
  out.scale = {0.0};
  // Polynomial parts: L_j R_k s^(j+k); C_L A_L^l B_L R_k s^(k-1-l); L_j C_R A_R^l B_R s^(j-1-l).
  for (std::size_t j = 0; j < L.poly.size(); ++j)
    for (std::size_t k = 0; k < R.poly.size(); ++k) accumulate(out, j + k, L.poly[j] * R.poly[k]);
  for (std::size_t k = 1; k < R.poly.size(); ++k) {
    MatrixXd CAl = CL;
    for (std::size_t l = 0; l < k; ++l) {
      accumulate(out, k - 1 - l, CAl * BL * R.poly[k]);
      CAl = CAl * AL;
    }
  }
  for (std::size_t j = 1; j < L.poly.size(); ++j) {
    MatrixXd AlB = BR;
    for (std::size_t l = 0; l < j; ++l) {
      accumulate(out, j - 1 - l, L.poly[j] * CR * AlB);
      AlB = AR * AlB;
    }
  }
  return out;
}

PolynomialSS add(const PolynomialSS& L, const PolynomialSS& R, double sign) {
  if (L.rows() != R.rows() || L.cols() != R.cols())
    throw std::invalid_argument(fmt::format("add: {}x{} and {}x{}", L.rows(), L.cols(), R.rows(), R.cols()));
  PolynomialSS out;
  StateSpace Rs = R.sp;
  Rs.C *= sign;
  out.sp = parallel(L.sp, Rs);
  out.poly = {MatrixXd::Zero(L.rows(), L.cols())};
  out.scale = {0.0};
  for (std::size_t k = 0; k < L.poly.size(); ++k) accumulate(out, k, L.poly[k]);
  for (std::size_t k = 0; k < R.poly.size(); ++k) accumulate(out, k, sign * R.poly[k]);
  return out;
}

PolynomialSS inverse(const StateSpace& H) {
  check_state_space(H, "inverse");
  const Index n = H.states(), m = H.inputs();
  if (H.outputs() != m) throw std::domain_error(fmt::format("inverse: H is {}x{}, not square", H.outputs(), m));
  if (H.D.cwiseAbs().maxCoeff() > 0.0)
    throw std::domain_error("inverse: H has a direct feedthrough D != 0 (only strictly proper H is handled)");
  const std::vector<int> r = relative_degrees(H);
  for (Index i = 0; i < m; ++i)
    if (r[static_cast<std::size_t>(i)] < 1)
      throw std::domain_error(fmt::format("inverse: output {} is reached by no input", i));
  const MatrixXd Dec = decoupling_matrix(H);
  Eigen::FullPivLU<MatrixXd> dec_lu(Dec);
  if (!dec_lu.isInvertible())
    throw std::domain_error("inverse: the decoupling matrix is singular (no vector relative degree)");
  int sum_r = 0;
  for (int ri : r) sum_r += ri;
  // xi rows C_i A^k (k < r_i) in output order; the last of each block is reached by B through Dec.
  MatrixXd Phi(sum_r, n), Phi0(sum_r - m, n), Cstar(m, n);
  {
    Index row = 0, row0 = 0;
    for (Index i = 0; i < m; ++i) {
      MatrixXd CAk = H.C.row(i);
      for (int k = 0; k < r[static_cast<std::size_t>(i)]; ++k) {
        Phi.row(row++) = CAk;
        if (k + 1 < r[static_cast<std::size_t>(i)]) Phi0.row(row0++) = CAk;
        CAk = CAk * H.A;
      }
      Cstar.row(i) = CAk;
    }
  }
  // eta = N x with N B = 0 and N orthogonal to Phi0: the part of null(B^T) not spanned by Phi0.
  const Index nz = n - sum_r;
  MatrixXd N(nz, n);
  if (nz > 0) {
    Eigen::JacobiSVD<MatrixXd> svdB(H.B, Eigen::ComputeFullU);
    MatrixXd Z = svdB.matrixU().rightCols(n - m).transpose();  // rows: basis of null(B^T)
    if (Phi0.rows() > 0) {
      const MatrixXd Qphi = Eigen::HouseholderQR<MatrixXd>(Phi0.transpose()).householderQ() *
                            MatrixXd::Identity(n, Phi0.rows());
      Z -= (Z * Qphi) * Qphi.transpose();
    }
    Eigen::JacobiSVD<MatrixXd> svdZ(Z, Eigen::ComputeFullV);
    N = svdZ.matrixV().leftCols(nz).transpose();
  }
  MatrixXd T(n, n);
  T << Phi, N;
  Eigen::FullPivLU<MatrixXd> T_lu(T);
  if (!T_lu.isInvertible()) throw std::domain_error("inverse: the normal-form coordinates are singular");
  const MatrixXd Ti = T_lu.inverse();
  const MatrixXd Ti_xi = Ti.leftCols(sum_r), Ti_eta = Ti.rightCols(nz);
  const MatrixXd Dinv = dec_lu.inverse();
  // Zero dynamics eta' = Q eta + P xi, and u = Dec^-1 (s^r y - C* Ti_xi xi - C* Ti_eta eta).
  const MatrixXd Q = N * H.A * Ti_eta, P = N * H.A * Ti_xi;
  PolynomialSS zero_dyn;
  zero_dyn.sp = strictly_proper(Q, P, -Dinv * Cstar * Ti_eta);
  zero_dyn.poly = {-Dinv * Cstar * Ti_xi};
  zero_dyn.scale = {zero_dyn.poly[0].norm()};
  // xi = Xi(s) y, Xi = sum_k E_k s^k.
  PolynomialSS Xi;
  Xi.sp = strictly_proper(MatrixXd(0, 0), MatrixXd(0, m), MatrixXd(sum_r, 0));
  {
    int rmax = 0;
    for (int ri : r) rmax = std::max(rmax, ri);
    Xi.poly.assign(static_cast<std::size_t>(rmax), MatrixXd::Zero(sum_r, m));
    Xi.scale.assign(static_cast<std::size_t>(rmax), 1.0);
    Index row = 0;
    for (Index i = 0; i < m; ++i)
      for (int k = 0; k < r[static_cast<std::size_t>(i)]; ++k) Xi.poly[static_cast<std::size_t>(k)](row++, i) = 1.0;
  }
  PolynomialSS out = multiply(zero_dyn, Xi);
  for (Index i = 0; i < m; ++i) {
    MatrixXd term = MatrixXd::Zero(m, m);
    term.col(i) = Dinv.col(i);
    accumulate(out, static_cast<std::size_t>(r[static_cast<std::size_t>(i)]), term);
  }
  return out;
}

ProperResult to_proper(const PolynomialSS& G, bool minimal, double tol) {
  if (tol < 0.0) tol = std::sqrt(std::numeric_limits<double>::epsilon());
  ProperResult out;
  out.proper = true;
  for (std::size_t k = G.poly.size(); k-- > 1;) {
    const double mag = G.poly[k].cwiseAbs().maxCoeff();
    if (mag <= tol * std::max(G.scale[k], 1e-300)) {
      out.largest_dropped = std::max(out.largest_dropped, mag / std::max(G.scale[k], 1e-300));
      continue;
    }
    if (out.proper) out.degree = static_cast<int>(k);
    out.proper = false;
  }
  const double mag0 = G.poly[0].cwiseAbs().maxCoeff();
  out.strictly_proper = out.proper && mag0 <= tol * std::max(G.scale[0], 1e-300);
  StateSpace s = G.sp;
  s.D = out.strictly_proper ? Eigen::MatrixXd::Zero(G.rows(), G.cols()) : G.poly[0];
  out.sys = minimal ? minimal_realisation(s) : s;
  return out;
}

Eigen::MatrixXcd evaluate(const PolynomialSS& G, std::complex<double> s) {
  Eigen::MatrixXcd out = amcgen::evaluate(G.sp, s);
  std::complex<double> sk = 1.0;
  for (const auto& P : G.poly) {
    out += sk * P.cast<std::complex<double>>();
    sk *= s;
  }
  return out;
}

}  // namespace amcgen
