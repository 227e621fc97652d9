#pragma once
// Logs of a known linear model x' = A x + B u, simulated exactly (zero-order hold, numerics/discretise.h)
// from seeded band-limited random inputs: the oracle data of the identification tests.
#include <Eigen/Dense>
#include <random>
#include <string>

#include "amcgen/ident/ident_log.h"
#include "amcgen/numerics/discretise.h"

namespace amcgen::test {

/// The two-input, two-state system of these tests: x1' = -x1 + 2 u1, x2' = x1 + a22 x2 + u2 (stable for
/// a22 < 0). Built without (M << ...).finished(), which GCC 12 at -O1 warns about (maybe-uninitialized).
inline Eigen::MatrixXd two_state_A(double a22) {
  Eigen::MatrixXd A(2, 2);
  A << -1.0, 0.0, 1.0, a22;
  return A;
}
inline Eigen::MatrixXd two_state_B() {
  Eigen::MatrixXd B(2, 2);
  B << 2.0, 0.0, 0.0, 1.0;
  return B;
}

/// rows samples at dt; each input is white Gaussian noise (sd 1, seeded) through a first-order low-pass
/// of corner omega_c, held over each interval.
inline IdentLog synthetic_log(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double dt, long rows,
                              std::uint64_t seed, double omega_c = 20.0) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A;
  M.topRightCorner(n, m) = B;
  const Eigen::MatrixXd Phi = expm(M * dt);
  IdentLog log;
  log.file = "synthetic";
  log.dt = dt;
  log.x.resize(rows, n);
  log.u.resize(rows, m);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  const double a = std::exp(-omega_c * dt);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n), u = Eigen::VectorXd::Zero(m);
  for (long k = 0; k < rows; ++k) {
    for (Eigen::Index j = 0; j < m; ++j) u(j) = a * u(j) + (1.0 - a) * 4.0 * N01(rng);
    log.x.row(k) = x.transpose();
    log.u.row(k) = u.transpose();
    x = Phi.topLeftCorner(n, n) * x + Phi.topRightCorner(n, m) * u;
  }
  return log;
}

}  // namespace amcgen::test
