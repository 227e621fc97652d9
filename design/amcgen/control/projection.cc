#include "amcgen/control/projection.h"

#include <fmt/format.h>

#include <stdexcept>

namespace amcgen {
namespace {

void check(const Eigen::VectorXd& mu, const Eigen::VectorXd& y, double M, double eps) {
  if (!(M > 0.0) || !(eps > 0.0))
    throw std::invalid_argument(fmt::format("projection: needs M > 0 and epsilon_mu > 0, got {} and {}", M, eps));
  if (mu.size() != y.size())
    throw std::invalid_argument(fmt::format("projection: mu_hat has {} entries, y has {}", mu.size(), y.size()));
}

}  // namespace

double projection_f(const Eigen::VectorXd& mu, double M, double eps) {
  return ((eps + 1.0) * mu.squaredNorm() - M * M) / (eps * M * M);
}

Eigen::VectorXd projection(const Eigen::VectorXd& mu, const Eigen::VectorXd& y, double M, double eps) {
  check(mu, y, M, eps);
  const double f = projection_f(mu, M, eps);
  if (f < 0.0) return y;
  const Eigen::VectorXd grad = (2.0 * (eps + 1.0) / (eps * M * M)) * mu;
  const double gy = grad.dot(y);
  if (gy <= 0.0) return y;
  return y - grad * (gy * f / grad.squaredNorm());
}

Eigen::VectorXd adaptive_step(const Eigen::VectorXd& mu, const Eigen::VectorXd& y, double dt, double Gamma, double M,
                              double eps) {
  Eigen::VectorXd next = mu + (dt * Gamma) * projection(mu, y, M, eps);
  const double norm = next.norm();
  if (norm > M) next *= M / norm;
  return next;
}

}  // namespace amcgen
