#include "amcgen/numerics/riccati.h"

#include <fmt/format.h>

#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>
#include "amcgen/numerics/constants.h"
#include "amcgen/numerics/require.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;

constexpr int kMaxSignIterations = 100;
constexpr int kMaxNewtonSteps = 10;


void require_finite(const MatrixXd& M, const char* name) {
  for (Index j = 0; j < M.cols(); ++j)
    for (Index i = 0; i < M.rows(); ++i)
      require(std::isfinite(M(i, j)),
              fmt::format("solve_care: {}({}, {}) = {} is not finite", name, i, j, M(i, j)));
}

// Asymmetry far above rounding is a modelling error; rounding-level asymmetry (e.g.
// from forming M^T M) is removed by symmetrising.
void require_symmetric(const MatrixXd& M, const char* name) {
  const double asym = (M - M.transpose()).norm();
  require(asym <= std::sqrt(kEps) * M.norm(),
          fmt::format("solve_care: {} is not symmetric (||{} - {}^T||_F = {:.3g}, ||{}||_F = {:.3g})",
                      name, name, name, asym, name, M.norm()));
}

MatrixXd symmetric_part(const MatrixXd& M) { return 0.5 * (M + M.transpose()); }

// The N-free form of the equation (see riccati.h): A~, G = B R^-1 B^T = Lb^T Lb
// (Lb = L^-1 B^T, R = L L^T), Q~.
struct CareData {
  MatrixXd At, G, Qt, Lb;
};

// Normalised residual of A~^T X + X A~ - X G X + Q~ = 0 (CareResult::residual).
double care_residual(const CareData& d, const MatrixXd& X, MatrixXd& res) {
  // X G X = W^T W with W = Lb X: its rounding error is bounded by |W|^T |W|, i.e. relative
  // to ||X G X|| itself, whereas X * G * X errs relative to ||X||^2 ||G||, which can be
  // far larger and would put a floor under the residual that Newton cannot remove.
  const MatrixXd W = d.Lb * X;
  const MatrixXd XGX = W.transpose() * W;
  res.noalias() = d.At.transpose() * X;
  res += res.transpose().eval();
  res += d.Qt - XGX;
  const double den = d.Qt.norm() + 2.0 * d.At.norm() * X.norm() + XGX.norm();
  const double num = res.norm();
  return den > 0.0 ? num / den : num;
}

// Solves Ac^T D + D Ac = -F (F symmetric) given the complex Schur form Ac = U T U^*
// (Bartels-Stewart). With Y = U^* D U the equation is T^* Y + Y T = -U^* F U, and
// column j of Y solves the lower-triangular system
//   (T^* + t_jj I) y_j = c_j - Y(:, 0:j-1) T(0:j-1, j),
// nonsingular because conj(lambda_i) + lambda_j != 0 for Hurwitz Ac.
MatrixXd lyapunov_from_schur(const Eigen::ComplexSchur<MatrixXd>& schur, const MatrixXd& F) {
  const MatrixXcd& U = schur.matrixU();
  const MatrixXcd& T = schur.matrixT();
  const Index n = T.rows();
  MatrixXcd Y = -(U.adjoint() * F * U);
  MatrixXcd L = T.adjoint();
  const Eigen::VectorXcd diag_conj = L.diagonal();
  for (Index j = 0; j < n; ++j) {
    if (j > 0) Y.col(j).noalias() -= Y.leftCols(j) * T.col(j).head(j);
    L.diagonal() = diag_conj.array() + T(j, j);
    L.triangularView<Eigen::Lower>().solveInPlace(Y.col(j));
  }
  return symmetric_part((U * Y * U.adjoint()).real());
}

double spectral_abscissa_of_schur(const Eigen::ComplexSchur<MatrixXd>& schur) {
  return schur.matrixT().diagonal().real().maxCoeff();
}

// Why no stabilising solution exists: an uncontrollable eigenvalue with Re >= 0 by
// the PBH test (rank [A - lambda I, B] < n), otherwise imaginary-axis eigenvalues of H.
[[noreturn]] void throw_no_stabilising_solution(const MatrixXd& A, const MatrixXd& B,
                                                const std::string& symptom) {
  const Index n = A.rows(), m = B.cols();
  const double scale = std::max(1.0, std::sqrt(A.squaredNorm() + B.squaredNorm()));
  const double tol = std::sqrt(kEps) * scale;
  const Eigen::VectorXcd lambda = A.eigenvalues();
  MatrixXcd pbh(n, n + m);
  for (Index i = 0; i < n; ++i) {
    if (lambda(i).real() < -tol) continue;
    pbh.leftCols(n) = A.cast<std::complex<double>>();
    pbh.leftCols(n).diagonal().array() -= lambda(i);
    pbh.rightCols(m) = B.cast<std::complex<double>>();
    const Eigen::JacobiSVD<MatrixXcd> svd(pbh);
    const double smin = svd.singularValues()(n - 1);
    if (smin <= tol)
      throw std::domain_error(fmt::format(
          "solve_care: (A, B) is not stabilisable: eigenvalue {}{:+}j of A is uncontrollable "
          "(sigma_min([A - lambda I, B]) = {:.3g}) ({})",
          lambda(i).real(), lambda(i).imag(), smin, symptom));
  }
  throw std::domain_error(fmt::format(
      "solve_care: no stabilising solution: the Hamiltonian has eigenvalues on or near the "
      "imaginary axis, e.g. (A, Q) has an unobservable mode there ({})",
      symptom));
}

// X from the stable invariant subspace of H via its sign function (see riccati.h).
MatrixXd care_by_sign_function(const CareData& d, const MatrixXd& A, const MatrixXd& B) {
  const Index n = d.At.rows(), N = 2 * n;
  // W = J H = [-Q~ -A~^T; -A~ G] is symmetric; Z <- (Z/c + c Z^-1)/2 becomes
  // W <- (W/c + c J W^-1 J)/2, and J P J = [-P22 P21; P12 -P11] for P = W^-1.
  MatrixXd W(N, N);
  W << -d.Qt, -d.At.transpose(), -d.At, d.G;
  MatrixXd P(N, N), Wn(N, N);
  Eigen::PartialPivLU<MatrixXd> lu(N);
  bool scaling = true;
  bool converged = false;
  double prev_change = std::numeric_limits<double>::infinity();
  for (int it = 0; it < kMaxSignIterations && !converged; ++it) {
    lu.compute(W);
    const double rcond = lu.rcond();
    if (!(rcond > kEps))
      throw_no_stabilising_solution(
          A, B, fmt::format("sign iteration {}: singular iterate, rcond = {:.3g}", it, rcond));
    P = lu.inverse();
    // Byers' determinantal scaling c = |det Z|^{1/N}; det J = 1, so det Z = det W.
    // Summing logs of U's diagonal avoids overflow of det itself.
    double c = 1.0;
    if (scaling) c = std::exp(lu.matrixLU().diagonal().array().abs().log().sum() / N);
    Wn.topLeftCorner(n, n) = -P.bottomRightCorner(n, n);
    Wn.topRightCorner(n, n) = P.bottomLeftCorner(n, n);
    Wn.bottomLeftCorner(n, n) = P.topRightCorner(n, n);
    Wn.bottomRightCorner(n, n) = -P.topLeftCorner(n, n);
    Wn = 0.5 * (W / c + c * Wn);
    Wn = symmetric_part(Wn);
    const double change = (Wn - W).cwiseAbs().colwise().sum().maxCoeff() /
                          Wn.cwiseAbs().colwise().sum().maxCoeff();
    W.swap(Wn);
    // Near convergence scaling would spoil the quadratic rate (Byers 1987).
    if (change < 1e-2) scaling = false;
    // change ~ error of the previous iterate, so the new one is accurate to
    // ~change^2 once in the quadratic regime. When H is ill conditioned rounding
    // stalls the iteration above that level; a change that stops decreasing in the
    // unscaled phase marks that floor, and Newton refinement takes over from there.
    converged = change < 1e-8 || (!scaling && change < 1e-4 && change >= prev_change);
    prev_change = change;
  }
  if (!converged)
    throw_no_stabilising_solution(
        A, B, fmt::format("sign iteration did not converge in {} steps", kMaxSignIterations));

  // S = J^-1 W = -J W: S11 = -W21, S12 = -W22, S21 = W11, S22 = W12.
  // (S + I) [I; X] = 0  <=>  [S12; S22 + I] X = -[S11 + I; S21].
  MatrixXd lhs(N, n), rhs(N, n);
  lhs << -W.bottomRightCorner(n, n), W.topRightCorner(n, n) + MatrixXd::Identity(n, n);
  rhs << W.bottomLeftCorner(n, n) - MatrixXd::Identity(n, n), -W.topLeftCorner(n, n);
  Eigen::ColPivHouseholderQR<MatrixXd> qr(lhs);
  // Exact rank deficiency (stable subspace not a graph over the first n coordinates,
  // e.g. an uncontrollable unstable mode) shows up at the rounding level of the
  // converged sign. The threshold is kept at that level so that valid problems with
  // a large ||X|| (an ill-conditioned but full-rank lhs) are not rejected here; a
  // near-deficient case that slips through yields an X whose closed loop fails the
  // stability check in solve_prepared.
  qr.setThreshold(N * kEps);
  if (qr.rank() < n)
    throw_no_stabilising_solution(
        A, B, fmt::format("stable invariant subspace of H has no graph form (rank {} < {})",
                          qr.rank(), n));
  return symmetric_part(qr.solve(rhs));
}

// Input checks and the reduction to the N-free form. Returns R's Cholesky factor.
Eigen::LLT<MatrixXd> prepare(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q,
                             const MatrixXd& R, const MatrixXd& N, CareData& d) {
  const Index n = A.rows(), m = B.cols();
  require(A.cols() == n, fmt::format("solve_care: A is {}x{}, not square", A.rows(), A.cols()));
  require(B.rows() == n, fmt::format("solve_care: B has {} rows, A has {}", B.rows(), n));
  require(Q.rows() == n && Q.cols() == n,
          fmt::format("solve_care: Q is {}x{}, expected {}x{}", Q.rows(), Q.cols(), n, n));
  require(R.rows() == m && R.cols() == m,
          fmt::format("solve_care: R is {}x{}, expected {}x{}", R.rows(), R.cols(), m, m));
  const bool has_n = N.size() > 0;
  require(!has_n || (N.rows() == n && N.cols() == m),
          fmt::format("solve_care: N is {}x{}, expected {}x{}", N.rows(), N.cols(), n, m));
  require_finite(A, "A");
  require_finite(B, "B");
  require_finite(Q, "Q");
  require_finite(R, "R");
  require_finite(N, "N");
  require_symmetric(Q, "Q");
  require_symmetric(R, "R");

  const MatrixXd Rs = symmetric_part(R);
  Eigen::LLT<MatrixXd> llt(Rs);
  // LLT reports a non-positive pivot; a pivot L_ii^2 at rounding level relative to
  // the largest (cond(R) beyond ~1/eps) is also rejected: R^-1 would be meaningless.
  bool pd = llt.info() == Eigen::Success;
  if (pd && m > 0) {
    const Eigen::VectorXd pivots = llt.matrixLLT().diagonal().array().square();
    pd = pivots.minCoeff() > kEps * pivots.maxCoeff();
  }
  if (!pd) {
    const Eigen::SelfAdjointEigenSolver<MatrixXd> es(Rs, Eigen::EigenvaluesOnly);
    throw std::invalid_argument(fmt::format(
        "solve_care: R is not positive definite (smallest eigenvalue {:.6g})",
        es.eigenvalues()(0)));
  }

  // G = B R^-1 B^T = Lb^T Lb with Lb = L^-1 B^T, formed as a symmetric rank-m update.
  d.Lb = llt.matrixL().solve(B.transpose());
  d.G = MatrixXd::Zero(n, n);
  d.G.selfadjointView<Eigen::Lower>().rankUpdate(d.Lb.transpose());
  d.G = d.G.selfadjointView<Eigen::Lower>();
  if (has_n) {
    const MatrixXd RinvNt = llt.solve(N.transpose());
    d.At = A - B * RinvNt;
    d.Qt = symmetric_part(Q - N * RinvNt);
  } else {
    d.At = A;
    d.Qt = symmetric_part(Q);
  }
  return llt;
}

CareResult solve_prepared(const CareData& d, const MatrixXd& A, const MatrixXd& B) {
  const Index n = d.At.rows();
  CareResult out;
  if (n == 0) {
    out.X = MatrixXd(0, 0);
    return out;
  }
  MatrixXd X = care_by_sign_function(d, A, B);
  MatrixXd res(n, n);
  double r = care_residual(d, X, res);

  // Newton-Kleinman refinement in correction form. Each pass first checks that the
  // current X is stabilising (its closed-loop Schur form is needed anyway), so the
  // returned X is always verified.
  MatrixXd X_prev;
  double r_prev = 0.0;
  bool last = false;
  Eigen::ComplexSchur<MatrixXd> schur(n);
  for (int step = 0;; ++step) {
    schur.compute(d.At - d.G * X);
    // A failed Schur decomposition (non-finite X) counts as not stabilising.
    const bool stable =
        schur.info() == Eigen::Success && spectral_abscissa_of_schur(schur) < 0.0;
    if (!stable) {
      if (step == 0)
        throw_no_stabilising_solution(
            A, B, fmt::format("closed loop A - G X has spectral abscissa {:.3g}",
                              spectral_abscissa_of_schur(schur)));
      X.swap(X_prev);
      r = r_prev;
      break;
    }
    if (last || step == kMaxNewtonSteps) break;
    MatrixXd Xn = X + lyapunov_from_schur(schur, res);
    MatrixXd res_n(n, n);
    const double rn = care_residual(d, Xn, res_n);
    if (!(rn < r)) break;
    // Gains below a factor 2 mean the rounding floor is reached: verify and stop.
    last = rn > 0.5 * r;
    X_prev.swap(X);
    r_prev = r;
    X.swap(Xn);
    res.swap(res_n);
    r = rn;
  }
  out.X = std::move(X);
  out.residual = r;
  return out;
}

}  // namespace

CareResult solve_care(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                      const MatrixXd& N) {
  CareData d;
  prepare(A, B, Q, R, N, d);
  return solve_prepared(d, A, B);
}

LqrResult lqr(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
              const MatrixXd& N) {
  CareData d;
  const Eigen::LLT<MatrixXd> llt = prepare(A, B, Q, R, N, d);
  CareResult care = solve_prepared(d, A, B);
  LqrResult out;
  MatrixXd BtXN = B.transpose() * care.X;
  if (N.size() > 0) BtXN += N.transpose();
  out.K = llt.solve(BtXN);
  out.closed_loop_poles = (A - B * out.K).eigenvalues();
  out.X = std::move(care.X);
  out.residual = care.residual;
  return out;
}

}  // namespace amcgen
