#include "amcgen/control/projection.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace amcgen {

void check_projection_parameters(double M, double eps, const char* who) {
  if (!(std::isfinite(M) && M > 0.0) || !(std::isfinite(eps) && eps > 0.0))
    throw std::invalid_argument(std::string(who) + ": the projection needs finite M > 0 and epsilon_mu > 0, got " +
                                std::to_string(M) + " and " + std::to_string(eps));
}

double projection_f(const MuVector& mu, double M, double eps) {
  return ((eps + 1.0) * mu.squaredNorm() - M * M) / (eps * M * M);
}

MuVector projection(const MuVector& mu, const MuVector& y, double M, double eps, bool* active) {
  if (active) *active = false;
  const double f = projection_f(mu, M, eps);
  if (f < 0.0) return y;
  const MuVector grad = (2.0 * (eps + 1.0) / (eps * M * M)) * mu;
  const double gy = grad.dot(y);
  if (gy <= 0.0) return y;
  if (active) *active = true;
  return y - grad * (gy * f / grad.squaredNorm());
}

MuVector adaptive_step(const MuVector& mu, const MuVector& y, double dt, double Gamma, double M, double eps,
                       bool* on_boundary) {
  bool active = false;
  MuVector next = mu + (dt * Gamma) * projection(mu, y, M, eps, &active);
  const double norm = next.norm();
  if (norm > M) {
    next *= M / norm;
    active = true;
  }
  if (on_boundary) *on_boundary = active;
  return next;
}

}  // namespace amcgen
