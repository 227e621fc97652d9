#include "amcgen/ident/time_check.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "amcgen/numerics/discretise.h"

namespace amcgen {

TimeCheck time_domain_check(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const IdentLog& log) {
  const Eigen::Index n = A.rows(), m = B.cols();
  if (log.x.cols() != n || log.u.cols() != m) throw std::invalid_argument("time_domain_check: dimensions differ");
  const bool mu = log.mu.cols() == n;
  // [Ad E; 0 I] = expm([A [B I]; 0 0] T): the commands and mu_m held over each interval.
  const Eigen::Index q = m + (mu ? n : 0);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + q, n + q);
  M.topLeftCorner(n, n) = A;
  M.block(0, n, n, m) = B;
  if (mu) M.block(0, n + m, n, n).setIdentity();
  const Eigen::MatrixXd Phi = expm(M * log.dt);
  const Eigen::MatrixXd Ad = Phi.topLeftCorner(n, n), E = Phi.block(0, n, n, q);
  const double sigma = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().real().maxCoeff();
  TimeCheck c;
  c.file = log.file;
  c.segment_s = std::clamp(sigma > 0.0 ? 1.0 / sigma : 5.0, 1.0, 5.0);
  const auto every = std::max<long>(1, std::lround(c.segment_s / log.dt));
  Eigen::VectorXd err2 = Eigen::VectorXd::Zero(n), y2 = err2, p2 = err2, x(n), v(q);
  for (long k = 0; k < log.rows(); ++k) {
    if (k % every == 0) x = log.x.row(k).transpose();
    const Eigen::VectorXd y = log.x.row(k).transpose();
    err2 += (y - x).cwiseAbs2();
    y2 += y.cwiseAbs2();
    p2 += x.cwiseAbs2();
    v.head(m) = log.u.row(k).transpose();
    if (mu) v.tail(n) = log.mu.row(k).transpose();
    x = Ad * x + E * v;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const double den = std::sqrt(y2(i)) + std::sqrt(p2(i));
    c.theil.push_back(den > 0.0 ? std::sqrt(err2(i)) / den : 0.0);
  }
  for (double t : c.theil) c.theil_mean += t / static_cast<double>(n);
  c.samples = log.rows();
  return c;
}

}  // namespace amcgen
