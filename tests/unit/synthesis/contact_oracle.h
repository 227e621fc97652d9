#pragma once
// Independent oracles of the contact model (synthesis/contact_model.h): the contact ODE and the
// sampled PD loop integrated by classical RK4 instead of the closed forms and matrix exponentials,
// shared by the contact-model and impedance-design tests.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace amcgen::test {

// One classical RK4 step of x' = v, v' = acc(x, v).
template <class Acc>
void rk4_step(const Acc& acc, double h, double& x, double& v) {
  const double k1x = v, k1v = acc(x, v);
  const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
  const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
  const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
  x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
  v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
}

struct Rk4Peak {
  double F_max = -1e300;   // largest sampled F during the first contact
  double Fdd_max = 0.0;    // largest |F''| seen (bounds the sampling error)
  double x_end = 0.0, v_end = 0.0;
};

// m x'' + c x' + k x = k_p delta, F = k_w x + c_w x', from x = 0, x' = v0, until x < 0 (the arm
// leaves the wall) or t_end; n_steps of RK4.
inline Rk4Peak rk4_peak(double m, double k_p, double k_d, double k_w, double c_w, double v0, double delta,
                        double t_end, int n_steps) {
  const double c = k_d + c_w, k = k_p + k_w, h = t_end / n_steps;
  auto acc = [&](double x, double v) { return (k_p * delta - c * v - k * x) / m; };
  Rk4Peak out;
  double x = 0.0, v = v0;
  auto record = [&] {
    const double a = acc(x, v), jerk = -(c * a + k * v) / m;
    out.F_max = std::max(out.F_max, k_w * x + c_w * v);
    out.Fdd_max = std::max(out.Fdd_max, std::abs(k_w * a + c_w * jerk));
  };
  record();
  for (int i = 0; i < n_steps; ++i) {
    rk4_step(acc, h, x, v);
    if (x < 0.0) break;
    record();
  }
  out.x_end = x;
  out.v_end = v;
  return out;
}

// The sampled loop matrix Phi of m x'' = -k_env x - c_env x' + u with u = -k_p x[k] - k_d x'[k] held
// over T: each column one unit initial state integrated in n RK4 steps.
inline Eigen::Matrix2d rk4_sampled_loop(double m, double k_env, double c_env, double k_p, double k_d,
                                        double T, int n) {
  Eigen::Matrix2d Phi;
  for (int col = 0; col < 2; ++col) {
    double x = col == 0 ? 1.0 : 0.0, v = col == 1 ? 1.0 : 0.0;
    const double u = -k_p * x - k_d * v, h = T / n;
    auto acc = [&](double xx, double vv) { return (u - k_env * xx - c_env * vv) / m; };
    for (int i = 0; i < n; ++i) {
      rk4_step(acc, h, x, v);
    }
    Phi(0, col) = x;
    Phi(1, col) = v;
  }
  return Phi;
}

// The spectral radius of a 2 x 2 matrix in closed form, from its trace and determinant:
// lambda = tr/2 +- sqrt(tr^2/4 - det), a complex pair of modulus sqrt(det) when the root is imaginary.
// (Also spares each test file Eigen's fixed-size EigenSolver<Matrix2d>, some 10 s of compile time.)
inline double spectral_radius_2x2(const Eigen::Matrix2d& Phi) {
  const double h = 0.5 * Phi.trace(), det = Phi.determinant(), disc = h * h - det;
  if (disc < 0.0) return std::sqrt(det);
  const double r = std::sqrt(disc);
  return std::max(std::abs(h + r), std::abs(h - r));
}

}  // namespace amcgen::test
