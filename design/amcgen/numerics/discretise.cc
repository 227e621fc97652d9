#include "amcgen/numerics/discretise.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;


// Higham (2005), Table 2.3: largest ||A||_1 for which r_m has backward error <= u = 2^-53.
constexpr double kTheta3 = 1.495585217958292e-2;
constexpr double kTheta5 = 2.539398330063230e-1;
constexpr double kTheta7 = 9.504178996162932e-1;
constexpr double kTheta9 = 2.097847961257068e0;
constexpr double kTheta13 = 5.371920351148152e0;

// Coefficients b_k of the [m/m] Pade numerator p_m(x) = sum b_k x^k (q_m(x) = p_m(-x)).
constexpr double kB3[] = {120., 60., 12., 1.};
constexpr double kB5[] = {30240., 15120., 3360., 420., 30., 1.};
constexpr double kB7[] = {17297280., 8648640., 1995840., 277200., 25200., 1512., 56., 1.};
constexpr double kB9[] = {17643225600., 8821612800., 2075673600., 302702400., 30270240.,
                          2162160.,     110880.,     3960.,       90.,        1.};
constexpr double kB13[] = {64764752532480000., 32382376266240000., 7771770303897600.,
                           1187353796428800.,  129060195264000.,   10559470521600.,
                           670442572800.,      33522128640.,       1323241920.,
                           40840800.,          960960.,            16380.,
                           182.,               1.};

double norm1(const MatrixXd& M) {
  return M.cols() == 0 ? 0.0 : M.cwiseAbs().colwise().sum().maxCoeff();
}

// r_m(A) = q_m(A)^{-1} p_m(A) from the split p_m = V + U (V even, U odd in A),
// q_m = V - U, so only one linear solve is needed.
MatrixXd pade_solve(const MatrixXd& U, const MatrixXd& V) {
  return (V - U).partialPivLu().solve(V + U);
}

// Even powers of A, formed once and shared by the degree selection and the Pade
// evaluation. A8 is formed only when degree 9 or 13 is considered.
struct EvenPowers {
  MatrixXd A2, A4, A6, A8;
};

// Degrees 3..9: U = A sum_k b_{2k+1} A^{2k}, V = sum_k b_{2k} A^{2k} (Higham 2005, eq. (2.4)).
MatrixXd pade_low(int m, const MatrixXd& A, const EvenPowers& p) {
  const double* b = m == 3 ? kB3 : m == 5 ? kB5 : m == 7 ? kB7 : kB9;
  const MatrixXd* even[] = {&p.A2, &p.A4, &p.A6, &p.A8};
  const Index n = A.rows();
  MatrixXd odd = b[1] * MatrixXd::Identity(n, n);
  MatrixXd V = b[0] * MatrixXd::Identity(n, n);
  for (int k = 1; 2 * k < m; ++k) {
    odd.noalias() += b[2 * k + 1] * *even[k - 1];
    V.noalias() += b[2 * k] * *even[k - 1];
  }
  const MatrixXd U = A * odd;
  return pade_solve(U, V);
}

// Degree 13 with three extra products (Higham 2005, eq. (2.5)), from the powers of
// the scaled matrix A.
MatrixXd pade13(const MatrixXd& A, const MatrixXd& A2, const MatrixXd& A4, const MatrixXd& A6) {
  const Index n = A.rows();
  const auto I = MatrixXd::Identity(n, n);
  const double* b = kB13;
  MatrixXd inner = b[13] * A6 + b[11] * A4 + b[9] * A2;
  MatrixXd odd = A6 * inner;
  odd += b[7] * A6 + b[5] * A4 + b[3] * A2 + b[1] * I;
  const MatrixXd U = A * odd;
  inner = b[12] * A6 + b[10] * A4 + b[8] * A2;
  MatrixXd V = A6 * inner;
  V += b[6] * A6 + b[4] * A4 + b[2] * A2 + b[0] * I;
  return pade_solve(U, V);
}

// ||P^k||_1^{1/k} from an exactly formed power.
double root_norm(const MatrixXd& Pk, int k) { return std::pow(norm1(Pk), 1.0 / k); }

// Al-Mohy & Higham (2009), eq. (5.2): the number of extra squarings needed so that
// the leading Pade error term |c_{2m+1}| || |A|^{2m+1} ||_1 / ||A||_1 is below
// u = 2^-53, with |c_{2m+1}| = (m!)^2 / ((2m)! (2m+1)!). For non-normal A this term
// is far smaller than ||A||^{2m+1} suggests, which is what avoids overscaling.
int ell(const MatrixXd& A, int m) {
  const double nrm = norm1(A);
  if (nrm == 0.0) return 0;
  const double log_c = 2.0 * std::lgamma(m + 1.0) - std::lgamma(2.0 * m + 1.0) -
                       std::lgamma(2.0 * m + 2.0);
  // 1^T |A|^{2m+1} by row-vector products, renormalised each step against overflow;
  // for a non-negative matrix the 1-norm is the largest entry of that row.
  const MatrixXd absA = A.cwiseAbs();
  Eigen::RowVectorXd v = Eigen::RowVectorXd::Ones(A.rows());
  double log_norm = 0.0;
  for (int k = 0; k < 2 * m + 1; ++k) {
    v = v * absA;
    const double vmax = v.maxCoeff();
    if (vmax == 0.0) return 0;  // |A| nilpotent: the Pade error term vanishes
    log_norm += std::log(vmax);
    v /= vmax;
  }
  const double log2_ratio = (log_c + log_norm - std::log(nrm)) / std::log(2.0) + 53.0;
  return std::max(0, static_cast<int>(std::ceil(log2_ratio / (2.0 * m))));
}

void require_continuous(const StateSpace& G, double Ts, const char* who) {
  check_state_space(G, who);
  if (G.discrete())
    throw std::invalid_argument(
        fmt::format("{}: system is already discrete (Ts = {} s)", who, G.Ts));
  if (!(std::isfinite(Ts) && Ts > 0.0))
    throw std::invalid_argument(fmt::format("{}: sample time Ts = {} is not > 0", who, Ts));
}

}  // namespace

MatrixXd expm(const MatrixXd& M) {
  if (M.rows() != M.cols())
    throw std::invalid_argument(fmt::format("expm: matrix is {}x{}, not square", M.rows(), M.cols()));
  if (!M.allFinite()) throw std::invalid_argument("expm: matrix has a non-finite entry");
  const Index n = M.rows();
  if (n == 0) return MatrixXd(0, 0);

  // Degree and scaling by Al-Mohy & Higham (2009), Algorithm 5.1: the bounds use
  // d_k = ||M^k||_1^{1/k} (<= ||M||_1 and much smaller for non-normal M) in place of
  // ||M||_1, plus the ell() safeguard.
  EvenPowers p;
  p.A2 = M * M;
  p.A4 = p.A2 * p.A2;
  p.A6 = p.A4 * p.A2;
  const double d4 = root_norm(p.A4, 4), d6 = root_norm(p.A6, 6);
  const double eta1 = std::max(d4, d6);
  if (eta1 <= kTheta3 && ell(M, 3) == 0) return pade_low(3, M, p);
  if (eta1 <= kTheta5 && ell(M, 5) == 0) return pade_low(5, M, p);
  p.A8 = p.A4 * p.A4;
  const double d8 = root_norm(p.A8, 8);
  const double eta3 = std::max(d6, d8);
  if (eta3 <= kTheta7 && ell(M, 7) == 0) return pade_low(7, M, p);
  if (eta3 <= kTheta9 && ell(M, 9) == 0) return pade_low(9, M, p);
  // ||M^10||_1 bounded by submultiplicativity instead of another product.
  const double d10 =
      std::pow(std::min(norm1(p.A4) * norm1(p.A6), norm1(p.A2) * norm1(p.A8)), 0.1);
  const double eta5 = std::min(eta3, std::max(d8, d10));
  int s = eta5 > kTheta13 ? static_cast<int>(std::ceil(std::log2(eta5 / kTheta13))) : 0;
  s += ell(std::ldexp(1.0, -s) * M, 13);

  const MatrixXd As = std::ldexp(1.0, -s) * M;
  MatrixXd X = pade13(As, std::ldexp(1.0, -2 * s) * p.A2, std::ldexp(1.0, -4 * s) * p.A4,
                      std::ldexp(1.0, -6 * s) * p.A6);
  MatrixXd tmp(n, n);
  for (int k = 0; k < s; ++k) {
    tmp.noalias() = X * X;
    X.swap(tmp);
  }
  return X;
}

StateSpace c2d_zoh(const StateSpace& G, double Ts) {
  require_continuous(G, Ts, "c2d_zoh");
  const Index n = G.states(), m = G.inputs();
  // Van Loan's block form: the exponential of [A B; 0 0] Ts carries
  // e^{A Ts} and int_0^Ts e^{A t} dt B in its first block row.
  MatrixXd M = MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = G.A * Ts;
  M.topRightCorner(n, m) = G.B * Ts;
  const MatrixXd E = expm(M);
  StateSpace Gd;
  Gd.A = E.topLeftCorner(n, n);
  Gd.B = E.topRightCorner(n, m);
  Gd.C = G.C;
  Gd.D = G.D;
  Gd.Ts = Ts;
  return Gd;
}

StateSpace c2d_tustin(const StateSpace& G, double Ts, double prewarp_omega) {
  require_continuous(G, Ts, "c2d_tustin");
  if (!(std::isfinite(prewarp_omega) && prewarp_omega >= 0.0))
    throw std::invalid_argument(
        fmt::format("c2d_tustin: pre-warp frequency {} rad/s is not >= 0", prewarp_omega));
  const double half_angle = prewarp_omega * Ts / 2.0;
  if (half_angle >= kPi / 2.0)
    throw std::invalid_argument(fmt::format(
        "c2d_tustin: pre-warp frequency {} rad/s is at or above the Nyquist frequency {} rad/s "
        "for Ts = {} s",
        prewarp_omega, kPi / Ts, Ts));
  // alpha = omega_p / tan(omega_p Ts / 2) maps z = e^{j omega_p Ts} to s = j omega_p.
  const double alpha = prewarp_omega > 0.0 ? prewarp_omega / std::tan(half_angle) : 2.0 / Ts;

  const Index n = G.states();
  StateSpace Gd;
  Gd.Ts = Ts;
  if (n == 0) {
    Gd.A = G.A;
    Gd.B = G.B;
    Gd.C = G.C;
    Gd.D = G.D;
    return Gd;
  }
  MatrixXd shifted = -G.A;
  shifted.diagonal().array() += alpha;
  const Eigen::PartialPivLU<MatrixXd> lu(shifted);
  // rcond at rounding level means alpha is (numerically) an eigenvalue of A.
  const double rcond = lu.rcond();
  if (!(rcond > std::numeric_limits<double>::epsilon()))
    throw std::domain_error(fmt::format(
        "c2d_tustin: alpha I - A is singular (alpha = {}, reciprocal condition {:.3g}); "
        "A has an eigenvalue at alpha",
        alpha, rcond));
  // Ad needs M itself; C M and M B are formed from it (same accuracy as solves for
  // the condition numbers Tustin meets, and one factorisation).
  const MatrixXd M = lu.inverse();
  const MatrixXd MB = M * G.B;
  const MatrixXd CM = G.C * M;
  Gd.A = 2.0 * alpha * M;
  Gd.A.diagonal().array() -= 1.0;
  Gd.B = 2.0 * MB;
  Gd.C = alpha * CM;
  Gd.D = G.D + G.C * MB;
  return Gd;
}

}  // namespace amcgen
