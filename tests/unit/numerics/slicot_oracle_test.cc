// Independent oracle for the numerics core: SLICOT (Debian libslicot-dev, Fortran, linked into
// numerics_tests only) solves the same seeded random problems as
//   solve_continuous_lyapunov (lyapunov.h)  against SB03MD (Bartels-Stewart, Schur form, LAPACK DGEES),
//   solve_care (riccati.h)                  against SB02OD (Van Dooren's deflating subspaces, QZ),
//                                           conditioned by SB02QD (sep of the closed loop),
//   hinf_norm (hinf_norm.h)                 against AB13DD (Bruinsma-Steinbuch with structured
//                                           Hamiltonian eigenvalues, MB03XD).
// The algorithms differ from ours (sign function + Newton for the CARE, our own Schur solver and
// Hessenberg frequency evaluator), so agreement to the stated tolerances is evidence for both.
//
// Systems: n cycles through kSizes (2..60). "Modal" systems are n/2 second-order modes with
// natural frequencies log-uniform in [0.1, 10] rad/s and damping ratios log-uniform in [1e-3, 1]
// (the first mode of every system at exactly 1e-3), plus a real pole for odd n, rotated by a
// random orthogonal matrix (Haar); "dense" systems are Gaussian matrices shifted to a spectral
// abscissa of -margin (+margin for the Riccati equation), margin log-uniform in [1e-2, 1]
// (non-normal, no structure). Each TEST prints its worst error / tolerance and the range of
// conditioning it covered.
//
// SLICOT calling convention (gfortran): trailing underscore, every argument by reference,
// column-major arrays (Eigen's default), INTEGER = int, LOGICAL = int, and one hidden
// string length (size_t) per CHARACTER argument, appended after the last argument.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "amcgen/numerics/hinf_norm.h"
#include "amcgen/numerics/lyapunov.h"
#include "amcgen/numerics/riccati.h"
#include "amcgen/numerics/state_space.h"
#include "amcgen/numerics/constants.h"

extern "C" {
// SB03MD: op(A)^T X + X op(A) = scale C (DICO = 'C'), with sep(op(A), -op(A)^T) and a forward error bound.
void sb03md_(const char* dico, const char* job, const char* fact, const char* trana, const int* n, double* a,
             const int* lda, double* u, const int* ldu, double* c, const int* ldc, double* scale, double* sep,
             double* ferr, double* wr, double* wi, int* iwork, double* dwork, const int* ldwork, int* info, std::size_t,
             std::size_t, std::size_t, std::size_t);
// SB02OD: Q + A^T X + X A - (L + X B) R^-1 (L + X B)^T = 0 (DICO = 'C'), the stabilising X (SORT = 'S').
void sb02od_(const char* dico, const char* jobb, const char* fact, const char* uplo, const char* jobl, const char* sort,
             const int* n, const int* m, const int* p, double* a, const int* lda, double* b, const int* ldb, double* q,
             const int* ldq, double* r, const int* ldr, double* l, const int* ldl, double* rcond, double* x,
             const int* ldx, double* alfar, double* alfai, double* beta, double* s, const int* lds, double* t,
             const int* ldt, double* u, const int* ldu, const double* tol, int* iwork, double* dwork, const int* ldwork,
             int* bwork, int* info, std::size_t, std::size_t, std::size_t, std::size_t, std::size_t, std::size_t);
// SB02QD: condition of op(A)^T X + X op(A) + Q - X G X = 0 at a given X: sep(Ac^T, -Ac) with
// Ac = A - G X, the reciprocal condition number and a forward error bound.
void sb02qd_(const char* job, const char* fact, const char* trana, const char* uplo, const char* lyapun, const int* n,
             double* a, const int* lda, double* t, const int* ldt, double* u, const int* ldu, double* g, const int* ldg,
             double* q, const int* ldq, double* x, const int* ldx, double* sep, double* rcond, double* ferr, int* iwork,
             double* dwork, const int* ldwork, int* info, std::size_t, std::size_t, std::size_t, std::size_t,
             std::size_t);
// AB13DD: L-infinity norm of C (lambda E - A)^-1 B + D, the peak gain GPEAK and its frequency FPEAK.
void ab13dd_(const char* dico, const char* jobe, const char* equil, const char* jobd, const int* n, const int* m,
             const int* p, double* fpeak, double* a, const int* lda, double* e, const int* lde, double* b,
             const int* ldb, double* c, const int* ldc, double* d, const int* ldd, double* gpeak, const double* tol,
             int* iwork, double* dwork, const int* ldwork, std::complex<double>* cwork, const int* lcwork, int* info,
             std::size_t, std::size_t, std::size_t, std::size_t);

// LAPACK's error handler, replaced as LAPACK intends (the reference one prints and STOPs the
// process): an illegal argument is remembered and the routine returns with INFO < 0.
int amcgen_xerbla_calls = 0;
void xerbla_(const char* name, const int* info, std::size_t len) {
  ++amcgen_xerbla_calls;
  std::fprintf(stderr, "xerbla: %.*s: argument %d is illegal\n", static_cast<int>(len), name, *info);
}
}

namespace amcgen {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr int kSizes[] = {2, 3, 4, 5, 6, 7, 8, 10, 12, 15, 20, 25, 30, 40, 50, 60};
constexpr int kNumSizes = static_cast<int>(sizeof(kSizes) / sizeof(kSizes[0]));

// --- Random systems -------------------------------------------------------------------------

MatrixXd gaussian_by_columns(int rows, int cols, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  MatrixXd M(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int i = 0; i < rows; ++i) M(i, j) = normal(rng);
  return M;
}

double log_uniform(double lo, double hi, std::mt19937& rng) {
  return lo * std::pow(hi / lo, std::uniform_real_distribution<double>(0.0, 1.0)(rng));
}

// Haar-distributed orthogonal matrix: Q of a Gaussian matrix with R's diagonal made positive.
MatrixXd haar_orthogonal(int n, std::mt19937& rng) {
  const Eigen::HouseholderQR<MatrixXd> qr(gaussian_by_columns(n, n, rng));
  MatrixXd Q = qr.householderQ() * MatrixXd::Identity(n, n);
  for (int j = 0; j < n; ++j)
    if (qr.matrixQR()(j, j) < 0.0) Q.col(j) = -Q.col(j);
  return Q;
}

// V diag(modes) V^T: mode k is s^2 + 2 zeta w s + w^2 as the block [sigma w_d; -w_d sigma],
// sigma = -zeta w, w_d = w sqrt(1 - zeta^2); mode 0 has zeta = 1e-3. With `unstable_modes`
// each mode is mirrored into the right half plane (sigma -> -sigma) with probability 1/2.
MatrixXd modal_matrix(int n, bool unstable_modes, std::mt19937& rng) {
  MatrixXd M = MatrixXd::Zero(n, n);
  std::bernoulli_distribution coin(0.5);
  for (int k = 0; 2 * k + 1 < n; ++k) {
    const double w = log_uniform(0.1, 10.0, rng);
    const double zeta = k == 0 ? 1e-3 : log_uniform(1e-3, 1.0, rng);
    const double sigma = (unstable_modes && coin(rng) ? 1.0 : -1.0) * zeta * w;
    const double wd = w * std::sqrt(1.0 - zeta * zeta);
    M.block(2 * k, 2 * k, 2, 2) << sigma, wd, -wd, sigma;
  }
  if (n % 2 == 1) M(n - 1, n - 1) = -log_uniform(0.1, 10.0, rng);
  const MatrixXd V = haar_orthogonal(n, rng);
  return V * M * V.transpose();
}

// G / sqrt(n) (spectral radius ~ 1) shifted so that its spectral abscissa is sign * margin:
// stable for sign = -1; for sign = +1 the eigenvalues within margin of the rightmost one are
// unstable (a few, rather than the half of them that G / sqrt(n) itself has).
MatrixXd dense_matrix(int n, double sign, std::mt19937& rng) {
  MatrixXd A = gaussian_by_columns(n, n, rng) / std::sqrt(static_cast<double>(n));
  const double margin = log_uniform(1e-2, 1.0, rng);
  A.diagonal().array() -= A.eigenvalues().real().maxCoeff() - sign * margin;
  return A;
}

// --- SLICOT calls ----------------------------------------------------------------------------

struct Sb03md {
  MatrixXd X;
  double sep = 0.0;
  int info = 0;
};

// A^T X + X A = -Q by SB03MD (JOB = 'B': solution and separation; FACT = 'N': it computes the
// Schur form). SB03MD solves A^T X + X A = scale C, so C = -Q and X = C / scale.
Sb03md sb03md_continuous(const MatrixXd& A, const MatrixXd& Q) {
  const int n = static_cast<int>(A.rows());
  MatrixXd a = A, u(n, n), c = -Q;
  std::vector<double> wr(n), wi(n);
  std::vector<int> iwork(n * n);
  const int ldwork = std::max(2 * n * n, 3 * n) + 64 * n;  // documented minimum + DGEES's blocks
  std::vector<double> dwork(ldwork);
  double scale = 0.0, ferr = 0.0;
  Sb03md out;
  sb03md_("C", "B", "N", "N", &n, a.data(), &n, u.data(), &n, c.data(), &n, &scale, &out.sep, &ferr, wr.data(),
          wi.data(), iwork.data(), dwork.data(), &ldwork, &out.info, 1, 1, 1, 1);
  out.X = c / scale;
  return out;
}

struct Sb02od {
  MatrixXd X;
  int info = 0;
};

// The stabilising CARE solution by SB02OD (JOBB = 'B': B and R given; FACT = 'N': Q and R not
// factored; JOBL = 'N' with L = N, or 'Z'; SORT = 'S'; TOL = 0: its default, eps).
Sb02od sb02od_continuous(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R,
                         const MatrixXd& N) {
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(B.cols()), p = 0;
  const int nnm = 2 * n + m, nn = 2 * n;
  // SB02OD scales Q, R, L in place and restores them: pass copies.
  MatrixXd a = A, b = B, q = Q, r = R, l = N.size() > 0 ? N : MatrixXd::Zero(n, m);
  MatrixXd s(nnm, nnm), t(nnm, nn), u(nn, nn);
  std::vector<double> alfar(nn), alfai(nn), beta(nn);
  std::vector<int> iwork(std::max({1, m, nn})), bwork(nn);
  const int ldwork = std::max({14 * n + 23, 16 * n, nnm, 3 * m}) + 64 * nnm;
  std::vector<double> dwork(ldwork);
  const double tol = 0.0;
  double rcond = 0.0;
  Sb02od out;
  out.X.resize(n, n);
  sb02od_("C", "B", "N", "U", N.size() > 0 ? "N" : "Z", "S", &n, &m, &p, a.data(), &n, b.data(), &n, q.data(), &n,
          r.data(), &m, l.data(), &n, &rcond, out.X.data(), &n, alfar.data(), alfai.data(), beta.data(), s.data(), &nnm,
          t.data(), &nnm, u.data(), &nn, &tol, iwork.data(), dwork.data(), &ldwork, bwork.data(), &out.info, 1, 1, 1, 1,
          1, 1);
  return out;
}

struct Sb02qd {
  double sep = 0.0, rcond = 0.0;
  int info = 0;
};

// Conditioning of At^T X + X At + Qt - X G X = 0 at X by SB02QD (JOB = 'B', FACT = 'N', LYAPUN = 'O').
Sb02qd sb02qd_continuous(const MatrixXd& At, const MatrixXd& G, const MatrixXd& Qt, const MatrixXd& X) {
  const int n = static_cast<int>(At.rows());
  MatrixXd a = At, g = G, q = Qt, x = X, t(n, n), u(n, n);
  std::vector<int> iwork(n * n);
  const int ldwork = std::max(n * n + 5 * n, 4 * n * n) + 64 * n;
  std::vector<double> dwork(ldwork);
  double ferr = 0.0;
  Sb02qd out;
  sb02qd_("B", "N", "N", "U", "O", &n, a.data(), &n, t.data(), &n, u.data(), &n, g.data(), &n, q.data(), &n, x.data(),
          &n, &out.sep, &out.rcond, &ferr, iwork.data(), dwork.data(), &ldwork, &out.info, 1, 1, 1, 1, 1);
  return out;
}

struct Ab13dd {
  double gpeak = 0.0, omega = 0.0;  ///< omega = +infinity when the peak is at infinite frequency
  bool finite = false;              ///< GPEAK(2) != 0
  int info = 0;
};

// ||G||_inf of a continuous system by AB13DD (JOBE = 'I', EQUIL = 'N', JOBD = 'D' or 'Z'), with
// no initial peak estimate (FPEAK = (0, 1)).
Ab13dd ab13dd_continuous(const StateSpace& G, double tol) {
  const int n = static_cast<int>(G.states()), m = static_cast<int>(G.inputs()), p = static_cast<int>(G.outputs());
  MatrixXd a = G.A, b = G.B, c = G.C, d = G.D, e(1, 1);
  const bool with_d = d.size() > 0 && d.cwiseAbs().maxCoeff() > 0.0;
  // The documented upper bound of the minimal workspace, plus room for blocked LAPACK calls.
  const int ldwork = 15 * n * n + p * p + m * m + (6 * n + 3) * (p + m) + 4 * p * m + n * m + 22 * n +
                     7 * std::min(p, m) + 64 * (n + m + p);
  const int lcwork = (n + m) * (n + p) + 2 * std::min(p, m) + std::max(p, m) + 64 * (n + m + p);
  std::vector<int> iwork(n);
  std::vector<double> dwork(ldwork);
  std::vector<std::complex<double>> cwork(lcwork);
  double fpeak[2] = {0.0, 1.0}, gpeak[2] = {0.0, 0.0};
  const int lde = 1, ldd = std::max(1, p);
  Ab13dd out;
  ab13dd_("C", "I", "N", with_d ? "D" : "Z", &n, &m, &p, fpeak, a.data(), &n, e.data(), &lde, b.data(), &n, c.data(),
          &p, d.data(), &ldd, gpeak, &tol, iwork.data(), dwork.data(), &ldwork, cwork.data(), &lcwork, &out.info, 1, 1,
          1, 1);
  out.finite = gpeak[1] != 0.0;
  out.gpeak = gpeak[0];
  out.omega = fpeak[1] != 0.0 ? fpeak[0] : std::numeric_limits<double>::infinity();
  return out;
}

// --- Bookkeeping -------------------------------------------------------------------------------

// The worst ratio error / tolerance over the systems of one test, with the system that gave it.
struct Worst {
  double ratio = 0.0;
  int seed = -1, n = 0;
  void update(double r, int s, int size) {
    if (r > ratio) {
      ratio = r;
      seed = s;
      n = size;
    }
  }
};

void report(const char* what, int systems, const Worst& worst) {
  std::printf("[  oracle  ] %s: %d systems, worst error / tolerance %.3g (seed %d, n = %d)\n", what, systems,
              worst.ratio, worst.seed, worst.n);
}

// The range of a condition measure over the systems of one test (printed, to show what was covered).
struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

void report(const char* what, const Range& range) {
  std::printf("[  oracle  ] %s in [%.3g, %.3g]\n", what, range.lo, range.hi);
}

// --- Continuous Lyapunov equation: solve_continuous_lyapunov vs SB03MD ---------------------------
//
// The residual R(X) = A^T X + X A + Q is affine in X, so for our X_o and SLICOT's X_s exactly
//   L(X_o - X_s) = R(X_o) - R(X_s),   L(X) = A^T X + X A,
// hence ||X_o - X_s||_F <= ||L^-1||_2 (||R_o||_F + ||R_s||_F). SB03MD's SEP is 1 / est with est
// Hager's estimate of ||L^-1||_1 for the n^2 x n^2 Kronecker matrix, a lower bound within a
// factor 3 in practice (Higham 1988), and ||M||_2 <= n ||M||_1 for n^2 x n^2 matrices, so
// ||L^-1||_2 <= 3 n / SEP. Evaluating a residual in floating point errs by up to
// (n + 2) eps (2 ||A||_F ||X||_F + ||Q||_F). Tolerance:
//   ||X_o - X_s||_F <= 3 n / SEP * (||R_o||_F + ||R_s||_F + 2 (n + 2) eps (2 ||A||_F ||X_s||_F + ||Q||_F)).
// Both relative residuals ||R||_F / (2 ||A||_F ||X||_F + ||Q||_F) are checked against the
// backward-stable level kResidualC n eps of lyapunov_test.cc (c = 4: two orthogonal
// transformations and the residual evaluation, each ~ n eps). With that, the tolerance is a
// priori at most ~ 30 n^2 eps (||A||_F / SEP) ||X||_F: k eps cond ||X||, cond = ||A||_F / SEP
// (SB03MD's own error estimate is eps ||A|| / SEP).
constexpr double kLyapunovResidualC = 4.0;

struct LyapunovWorst {
  Worst difference, residual_ours, residual_slicot;
  Range condition;  // ||A||_F / SEP
};

MatrixXd lyapunov_residual(const MatrixXd& A, const MatrixXd& Q, const MatrixXd& X) {
  MatrixXd R = Q;
  R.noalias() += A.transpose() * X;
  R.noalias() += X * A;
  return R;
}

void check_lyapunov(const MatrixXd& A, const MatrixXd& Q, int seed, LyapunovWorst& worst) {
  const int n = static_cast<int>(A.rows());
  SCOPED_TRACE("seed " + std::to_string(seed) + ", n = " + std::to_string(n));
  const LyapunovResult ours = solve_continuous_lyapunov(A, Q);
  const Sb03md slicot = sb03md_continuous(A, Q);
  ASSERT_EQ(slicot.info, 0);
  ASSERT_GT(slicot.sep, 0.0);
  const double nA = A.norm(), nQ = Q.norm(), dn = static_cast<double>(n);
  const double scale_o = 2.0 * nA * ours.X.norm() + nQ, scale_s = 2.0 * nA * slicot.X.norm() + nQ;
  const double r_o = lyapunov_residual(A, Q, ours.X).norm(), r_s = lyapunov_residual(A, Q, slicot.X).norm();
  const double residual_tol = kLyapunovResidualC * dn * kEps;
  EXPECT_LE(r_o / scale_o, residual_tol) << "our residual";
  EXPECT_LE(r_s / scale_s, residual_tol) << "SB03MD's residual";
  const double tol = 3.0 * dn / slicot.sep * (r_o + r_s + 2.0 * (dn + 2.0) * kEps * scale_s);
  const double difference = (ours.X - slicot.X).norm();
  EXPECT_LE(difference, tol) << "||X_ours - X_SB03MD||_F, ||X||_F = " << slicot.X.norm() << ", SEP = " << slicot.sep;
  worst.difference.update(difference / tol, seed, n);
  worst.residual_ours.update(r_o / scale_o / residual_tol, seed, n);
  worst.residual_slicot.update(r_s / scale_s / residual_tol, seed, n);
  worst.condition.add(nA / slicot.sep);
}

void report(const char* what, int systems, const LyapunovWorst& worst) {
  report((std::string(what) + ", ||X_o - X_s||").c_str(), systems, worst.difference);
  report((std::string(what) + ", our residual").c_str(), systems, worst.residual_ours);
  report((std::string(what) + ", SB03MD residual").c_str(), systems, worst.residual_slicot);
  report((std::string(what) + ", ||A||_F / SEP").c_str(), worst.condition);
}

// Q = W W^T with W n x r Gaussian, r cycling through 1..n: positive semidefinite of every rank.
MatrixXd lyapunov_weight(int n, int seed, std::mt19937& rng) {
  const MatrixXd W = gaussian_by_columns(n, 1 + seed % n, rng);
  return W * W.transpose();
}

TEST(SlicotOracle, ContinuousLyapunovMatchesSb03mdOnLightlyDampedModalSystems) {
  constexpr int kSystems = 6 * kNumSizes;
  LyapunovWorst worst;
  for (int seed = 0; seed < kSystems; ++seed) {
    std::mt19937 rng(1000 + seed);
    const int n = kSizes[seed % kNumSizes];
    const MatrixXd A = modal_matrix(n, false, rng);
    check_lyapunov(A, lyapunov_weight(n, seed, rng), seed, worst);
  }
  EXPECT_EQ(amcgen_xerbla_calls, 0);
  report("SB03MD modal", kSystems, worst);
}

TEST(SlicotOracle, ContinuousLyapunovMatchesSb03mdOnDenseStableSystems) {
  constexpr int kSystems = 4 * kNumSizes;
  LyapunovWorst worst;
  for (int seed = 0; seed < kSystems; ++seed) {
    std::mt19937 rng(2000 + seed);
    const int n = kSizes[seed % kNumSizes];
    const MatrixXd A = dense_matrix(n, -1.0, rng);
    check_lyapunov(A, lyapunov_weight(n, seed, rng), seed, worst);
  }
  EXPECT_EQ(amcgen_xerbla_calls, 0);
  report("SB03MD dense", kSystems, worst);
}

// --- Continuous algebraic Riccati equation: solve_care vs SB02OD --------------------------------
//
// In the N-free form of riccati.h, Res(X) = At^T X + X At - X G X + Qt with At = A - B R^-1 N^T,
// Qt = Q - N R^-1 N^T, G = B R^-1 B^T. For our X_o and SLICOT's X_s, D = X_o - X_s, exactly
//   Res(X_o) - Res(X_s) = Ac^T D + D Ac - D G D,   Ac = At - G X_s (SLICOT's closed loop),
// so ||D||_F <= ||Omega^-1||_2 (||Res_o||_F + ||Res_s||_F + ||G||_2 ||D||_F^2) with
// Omega(W) = Ac^T W + W Ac. SB02QD estimates sep(Ac^T, -Ac) = 1 / ||Omega^-1||_1 with the same
// estimator as SB03MD, so again ||Omega^-1||_2 <= 3 n / SEP. 1 / SEP is the dominant factor of the
// CARE's condition number (SB02QD: cond = (||Theta|| ||A|| + ||Omega^-1|| ||Q|| + ||Pi|| ||G||) / ||X||,
// each operator an Omega^-1 composed with a bounded map). The floor is the rounding in evaluating
// the residuals and in forming At, Qt and G here: 2 (n + m + 2) eps times
// den(X) = ||Qt||_F + 2 ||At||_F ||X||_F + ||X G X||_F (CareResult::residual's denominator) plus
// 2 ||B R^-1 N^T||_F ||X||_F + ||N R^-1 N^T||_F. Tolerance:
//   ||D||_F <= 3 n / SEP * (||Res_o||_F + ||Res_s||_F + ||G||_F ||D||_F^2 + floor).
// Both residuals are checked, ||Res(X)||_F <= kCareResidualC n eps den(X), with den(X) the level
// at which each method's rounding shows in the residual; it differs between the methods because
// their backward errors live in different data:
//  - ours (Newton-Kleinman, ending in a Bartels-Stewart solve): X itself is the computed
//    quantity, and merely rounding X to working precision (dX = eps X) changes Res by
//    Ac^T dX + dX Ac, so den_ours(X) = ||Qt||_F + 2 ||At||_F ||X||_F + 2 ||G X||_F ||X||_F;
//  - SB02OD (QZ on the extended pencil [A 0 B; Q A^T N; N^T B^T R] - s [I 0 0; 0 -I 0; 0 0 0]
//    after scaling Q, R, N by 1 / sc, sc = ||Q|| + ||R|| + ||N||): a backward error of eps
//    times the pencil's norm nu = max(||A||_F, ||B||_F, 1) in every block. Perturbing A, B, Q, R,
//    N changes Res by dA^T X + X dA + dQ - (dN + X dB) K - K^T (dN + X dB)^T + K^T dR K with
//    K = R^-1 (B^T X + N^T), so den_SB02OD(X) = nu (sc (1 + ||K||_F)^2 + 2 ||X||_F (1 + ||K||_F)).
// c = 10 covers the products, the LU solve of SB02OD's U11^T X = U21^T and the symmetrisations.
// SB02OD does not check that its X is stabilising (it returns INFO = 0 with a non-stabilising X
// on problems with RCOND ~ 1e-12), so that is checked here too.
constexpr double kCareResidualC = 10.0;

struct CareData {
  MatrixXd At, Qt, G, Lb, BRinvNt, NRinvNt;  // G = Lb^T Lb, Lb = L^-1 B^T, R = L L^T
};

CareData care_data(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N) {
  const Eigen::LLT<MatrixXd> llt(R);
  CareData d;
  d.Lb = llt.matrixL().solve(B.transpose());
  d.G = d.Lb.transpose() * d.Lb;
  const int n = static_cast<int>(A.rows());
  d.BRinvNt = N.size() > 0 ? MatrixXd(B * llt.solve(N.transpose())) : MatrixXd::Zero(n, n);
  d.NRinvNt = N.size() > 0 ? MatrixXd(N * llt.solve(N.transpose())) : MatrixXd::Zero(n, n);
  d.At = A - d.BRinvNt;
  d.Qt = Q - d.NRinvNt;
  d.Qt = 0.5 * (d.Qt + d.Qt.transpose()).eval();
  return d;
}

// X G X is formed as W^T W, W = Lb X: its rounding error is then relative to ||X G X|| itself,
// where X * G * X errs relative to ||X||^2 ||G||, orders of magnitude larger when X is large in
// directions that G barely weights (weakly controllable modes).
MatrixXd care_residual(const CareData& d, const MatrixXd& X) {
  const MatrixXd W = d.Lb * X;
  MatrixXd R = d.Qt - W.transpose() * W;
  R.noalias() += d.At.transpose() * X;
  R.noalias() += X * d.At;
  return R;
}

double care_denominator(const CareData& d, const MatrixXd& X) {
  return d.Qt.norm() + 2.0 * d.At.norm() * X.norm() + (d.Lb * X).squaredNorm();
}

struct CareWorst {
  Worst difference, residual_ours, residual_slicot;
  Range rcond;  // SB02QD's reciprocal condition number
};

void check_care(const MatrixXd& A, const MatrixXd& B, const MatrixXd& Q, const MatrixXd& R, const MatrixXd& N, int seed,
                CareWorst& worst) {
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(B.cols());
  SCOPED_TRACE("seed " + std::to_string(seed) + ", n = " + std::to_string(n) + ", m = " + std::to_string(m));
  const Sb02od slicot = sb02od_continuous(A, B, Q, R, N);
  ASSERT_EQ(slicot.info, 0);
  CareResult ours;
  try {
    ours = solve_care(A, B, Q, R, N);
  } catch (const std::exception& e) {
    FAIL() << "solve_care threw where SB02OD succeeded: " << e.what();
  }
  const CareData d = care_data(A, B, Q, R, N);
  const Sb02qd cond = sb02qd_continuous(d.At, d.G, d.Qt, slicot.X);
  ASSERT_EQ(cond.info, 0);
  ASSERT_GT(cond.sep, 0.0);
  const double dn = static_cast<double>(n), dm = static_cast<double>(m);
  EXPECT_LT((d.At - d.G * slicot.X).eigenvalues().real().maxCoeff(), 0.0) << "SB02OD's X is not stabilising";
  const double nXo = ours.X.norm(), nXs = slicot.X.norm();
  const double den_o = d.Qt.norm() + 2.0 * d.At.norm() * nXo + 2.0 * (d.G * ours.X).norm() * nXo;
  MatrixXd BtXN = B.transpose() * slicot.X;
  if (N.size() > 0) BtXN += N.transpose();
  const double nK = R.llt().solve(BtXN).norm(), nN = N.size() > 0 ? N.norm() : 0.0;
  const double nu = std::max({A.norm(), B.norm(), 1.0}), sc = Q.norm() + R.norm() + nN;
  const double den_s = nu * (sc * (1.0 + nK) * (1.0 + nK) + 2.0 * nXs * (1.0 + nK));
  const double r_o = care_residual(d, ours.X).norm(), r_s = care_residual(d, slicot.X).norm();
  const double residual_tol = kCareResidualC * dn * kEps;
  EXPECT_LE(r_o / den_o, residual_tol) << "our residual";
  EXPECT_LE(r_s / den_s, residual_tol) << "SB02OD's residual";
  const double floor =
      2.0 * (dn + dm + 2.0) * kEps * (care_denominator(d, slicot.X) + 2.0 * d.BRinvNt.norm() * nXs + d.NRinvNt.norm());
  const double difference = (ours.X - slicot.X).norm();
  const double tol = 3.0 * dn / cond.sep * (r_o + r_s + d.G.norm() * difference * difference + floor);
  EXPECT_LE(difference, tol) << "||X_ours - X_SB02OD||_F, ||X||_F = " << nXs << ", SEP = " << cond.sep
                             << ", RCOND = " << cond.rcond;
  worst.difference.update(difference / tol, seed, n);
  worst.residual_ours.update(r_o / den_o / residual_tol, seed, n);
  worst.residual_slicot.update(r_s / den_s / residual_tol, seed, n);
  worst.rcond.add(cond.rcond);
}

void report(const char* what, int systems, const CareWorst& worst) {
  report((std::string(what) + ", ||X_o - X_s||").c_str(), systems, worst.difference);
  report((std::string(what) + ", our residual").c_str(), systems, worst.residual_ours);
  report((std::string(what) + ", SB02OD residual").c_str(), systems, worst.residual_slicot);
  report((std::string(what) + ", SB02QD RCOND").c_str(), worst.rcond);
}

// R = W W^T + r0 I scaled by a log-uniform factor in [1e-2, 1e2]: cond(R) <= ~ 1e3.
MatrixXd input_weight(int m, std::mt19937& rng) {
  const MatrixXd W = gaussian_by_columns(m, m, rng);
  MatrixXd R = W * W.transpose() + 0.1 * MatrixXd::Identity(m, m);
  return log_uniform(1e-2, 1e2, rng) * R;
}

// Lightly damped modes, about half of them mirrored unstable, m = 1..3 inputs, Q = C^T C with
// p = 1..n outputs: stabilisable and detectable with probability 1, no cross term.
TEST(SlicotOracle, CareMatchesSb02odOnLightlyDampedModalSystemsWithUnstableModes) {
  constexpr int kSystems = 4 * kNumSizes;
  CareWorst worst;
  for (int seed = 0; seed < kSystems; ++seed) {
    std::mt19937 rng(3000 + seed);
    const int n = kSizes[seed % kNumSizes], m = 1 + seed % std::min(n, 3), p = 1 + seed % n;
    const MatrixXd A = modal_matrix(n, true, rng);
    const MatrixXd B = gaussian_by_columns(n, m, rng), C = gaussian_by_columns(p, n, rng);
    check_care(A, B, C.transpose() * C, input_weight(m, rng), MatrixXd(), seed, worst);
  }
  EXPECT_EQ(amcgen_xerbla_calls, 0);
  report("SB02OD modal", kSystems, worst);
}

// Dense unstable A (spectral abscissa +margin) with the cross term of an output z = C x + D_z u:
// Q = C^T C, N = C^T D_z, R = D_z^T D_z + R_0, so Q - N R^-1 N^T >= 0. (Gaussian A / sqrt(n)
// itself, with n / 2 unstable eigenvalues to be moved by 1..3 inputs, gives RCOND down to 1e-14 at
// n >= 20: no double-precision solver can be checked there, and SB02OD returns non-stabilising X.
// A single input for 60 dense states is as bad, so m grows with n: m = 1..3 + n / 10.)
TEST(SlicotOracle, CareMatchesSb02odOnDenseSystemsWithCrossTerm) {
  constexpr int kSystems = 3 * kNumSizes;
  CareWorst worst;
  for (int seed = 0; seed < kSystems; ++seed) {
    std::mt19937 rng(4000 + seed);
    const int n = kSizes[seed % kNumSizes], m = std::min(n, 1 + seed % 3 + n / 10), p = 1 + (seed / 2) % n;
    const MatrixXd A = dense_matrix(n, 1.0, rng);
    const MatrixXd B = gaussian_by_columns(n, m, rng), C = gaussian_by_columns(p, n, rng), Dz = gaussian_by_columns(p, m, rng);
    const MatrixXd R = Dz.transpose() * Dz + input_weight(m, rng);
    check_care(A, B, C.transpose() * C, R, C.transpose() * Dz, seed, worst);
  }
  EXPECT_EQ(amcgen_xerbla_calls, 0);
  report("SB02OD dense", kSystems, worst);
}

// --- H-infinity norm: hinf_norm vs AB13DD --------------------------------------------------------
//
// Both codes return an attained value sigma_max(G(j w)) at their peak frequency, evaluated in
// floating point with relative error delta(w); ours certifies ||G|| <= upper <= value (1 + kRelTol),
// AB13DD stops when no imaginary Hamiltonian eigenvalue remains at (1 + kAb13ddTol) GPEAK. With
// the true norm g: value <= g (1 + delta_o), GPEAK <= g (1 + delta_s) and g <= (1 + tol) times
// either, so to first order
//   |value - GPEAK| <= (max(kRelTol, kAb13ddTol) + delta_o + delta_s) max(value, GPEAK),
// and SLICOT's attained value must lie below our certified upper bound: GPEAK <= upper (1 + delta_s).
// delta(w) is the first-order bound for evaluating C (j w I - A)^-1 B + D by a backward-stable
// solve (backward error ~ n eps ||j w I - A||) and products (~ n eps), then sigma_max (~ eps):
//   delta(w) = 4 (n + 2) eps ((||A||_F + w) ||C R||_2 ||R B||_2 + ||C||_2 ||R B||_2 + ||D||_2 + sigma) / sigma,
// R = (j w I - A)^-1, sigma = sigma_max(G(j w)); it grows as 1 / (damping ratio) at a resonance.
// Our FrequencyEvaluator at AB13DD's frequency must reproduce GPEAK to 2 delta_s.
constexpr double kRelTol = 1e-10;     // hinf_norm's default
constexpr double kAb13ddTol = 1e-10;  // the same relative accuracy asked of AB13DD

double evaluation_error(const StateSpace& G, double omega, double sigma) {
  const int n = static_cast<int>(G.states());
  const double dn = static_cast<double>(n);
  const double nD = G.D.size() > 0 ? Eigen::JacobiSVD<MatrixXd>(G.D).singularValues()(0) : 0.0;
  if (!std::isfinite(omega)) return 4.0 * (dn + 2.0) * kEps * (nD + sigma) / sigma;
  MatrixXcd M = -G.A.cast<std::complex<double>>();
  M.diagonal().array() += std::complex<double>(0.0, omega);
  const MatrixXcd Rw = Eigen::PartialPivLU<MatrixXcd>(M).inverse();
  const MatrixXcd CR = G.C * Rw, RB = Rw * G.B;
  const double nCR = Eigen::JacobiSVD<MatrixXcd>(CR).singularValues()(0);
  const double nRB = Eigen::JacobiSVD<MatrixXcd>(RB).singularValues()(0);
  const double nC = Eigen::JacobiSVD<MatrixXd>(G.C).singularValues()(0);
  return 4.0 * (dn + 2.0) * kEps * ((G.A.norm() + omega) * nCR * nRB + nC * nRB + nD + sigma) / sigma;
}

struct HinfWorst {
  Worst norm, evaluator;
  Range delta;  // evaluation_error at our peak
};

void check_hinf(const StateSpace& G, int seed, HinfWorst& worst) {
  const int n = static_cast<int>(G.states());
  SCOPED_TRACE("seed " + std::to_string(seed) + ", n = " + std::to_string(n) + ", " + std::to_string(G.outputs()) +
               "x" + std::to_string(G.inputs()));
  const HinfNorm ours = hinf_norm(G, kRelTol);
  const Ab13dd slicot = ab13dd_continuous(G, kAb13ddTol);
  ASSERT_EQ(slicot.info, 0);
  ASSERT_TRUE(slicot.finite);
  const double delta_o = evaluation_error(G, ours.omega, ours.value);
  const double delta_s = evaluation_error(G, slicot.omega, slicot.gpeak);
  const double tol = (std::max(kRelTol, kAb13ddTol) + delta_o + delta_s) * std::max(ours.value, slicot.gpeak);
  const double difference = std::abs(ours.value - slicot.gpeak);
  EXPECT_LE(difference, tol) << "ours " << ours.value << " at w = " << ours.omega << ", AB13DD " << slicot.gpeak
                             << " at w = " << slicot.omega;
  EXPECT_LE(slicot.gpeak, ours.upper * (1.0 + delta_s)) << "AB13DD found a peak above our certified upper bound";
  FrequencyEvaluator evaluator(G);
  const double at_slicot = evaluator.sigma_max(slicot.omega);
  const double evaluator_tol = 2.0 * delta_s * slicot.gpeak;
  EXPECT_NEAR(at_slicot, slicot.gpeak, evaluator_tol) << "our sigma_max at AB13DD's w = " << slicot.omega;
  worst.norm.update(difference / tol, seed, n);
  worst.evaluator.update(std::abs(at_slicot - slicot.gpeak) / evaluator_tol, seed, n);
  worst.delta.add(delta_o);
}

void report(const char* what, int systems, const HinfWorst& worst) {
  report((std::string(what) + ", norm").c_str(), systems, worst.norm);
  report((std::string(what) + ", sigma_max at AB13DD's w").c_str(), systems, worst.evaluator);
  report((std::string(what) + ", evaluation error bound delta at the peak").c_str(), worst.delta);
}

// Lightly damped modes (resonance peaks ~ 1 / (2 zeta) above the background, as narrow), m, p in
// 1..3, D = 0.
TEST(SlicotOracle, HinfNormMatchesAb13ddOnLightlyDampedModalSystems) {
  constexpr int kSystems = 4 * kNumSizes;
  HinfWorst worst;
  for (int seed = 0; seed < kSystems; ++seed) {
    std::mt19937 rng(5000 + seed);
    const int n = kSizes[seed % kNumSizes], m = 1 + seed % 3, p = 1 + (seed / 3) % 3;
    const MatrixXd A = modal_matrix(n, false, rng);
    const MatrixXd B = gaussian_by_columns(n, m, rng), C = gaussian_by_columns(p, n, rng);
    check_hinf(make_state_space(A, B, C, MatrixXd::Zero(p, m)), seed, worst);
  }
  EXPECT_EQ(amcgen_xerbla_calls, 0);
  report("AB13DD modal", kSystems, worst);
}

// Dense stable A with a Gaussian feedthrough D (AB13DD's D != 0 Hamiltonian), m, p in 1..3.
TEST(SlicotOracle, HinfNormMatchesAb13ddOnDenseStableSystemsWithFeedthrough) {
  constexpr int kSystems = 3 * kNumSizes;
  HinfWorst worst;
  for (int seed = 0; seed < kSystems; ++seed) {
    std::mt19937 rng(6000 + seed);
    const int n = kSizes[seed % kNumSizes], m = 1 + seed % 3, p = 1 + (seed / 3) % 3;
    const MatrixXd A = dense_matrix(n, -1.0, rng);
    const MatrixXd B = gaussian_by_columns(n, m, rng), C = gaussian_by_columns(p, n, rng), D = 0.5 * gaussian_by_columns(p, m, rng);
    check_hinf(make_state_space(A, B, C, D), seed, worst);
  }
  EXPECT_EQ(amcgen_xerbla_calls, 0);
  report("AB13DD dense", kSystems, worst);
}

}  // namespace
}  // namespace amcgen
