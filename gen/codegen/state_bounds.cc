#include "codegen/state_bounds.h"

#include <cmath>
#include <stdexcept>

namespace amcgen::codegen {
namespace {

// Copies X into Z at (r, c), scaled by s.
void put(Mat& Z, const Mat& X, std::size_t r, std::size_t c, double s = 1.0) {
  for (std::size_t i = 0; i < X.size(); ++i)
    for (std::size_t j = 0; j < X[i].size(); ++j) Z[r + i][c + j] += s * X[i][j];
}

Mat product(const Mat& X, const Mat& Y) {
  Mat Z(X.size(), std::vector<double>(Y.empty() ? 0 : Y[0].size(), 0.0));
  for (std::size_t i = 0; i < X.size(); ++i)
    for (std::size_t l = 0; l < Y.size(); ++l)
      for (std::size_t j = 0; j < Z[i].size(); ++j) Z[i][j] += X[i][l] * Y[l][j];
  return Z;
}

}  // namespace

AdaptiveStateBounds adaptive_state_bounds(const DesignData& d, const std::vector<double>& zeta_max,
                                          const std::vector<double>& eta_max) {
  const std::size_t n = d.Phi.size(), nk = d.CK_d.A.size(), nf = d.CF_d.A.size(), nz = zeta_max.size();
  if (eta_max.size() != n || d.CK_d.B.empty() || d.CK_d.B[0].size() != nz || d.CF_d.B.size() != nf ||
      d.G_mu.size() != n || d.G_u.size() != n || d.G_eta.size() != n)
    throw std::invalid_argument("adaptive_state_bounds: dimensions disagree with the design");
  const std::size_t N = nk + nf + n, m = nz + 2 * n;
  Mat A(N, std::vector<double>(N, 0.0)), B(N, std::vector<double>(m, 0.0));
  put(A, d.CK_d.A, 0, 0);
  put(A, d.CF_d.A, nk, nk);
  put(A, product(d.G_u, d.CK_d.C), nk + nf, 0);
  put(A, product(d.G_u, d.CF_d.C), nk + nf, nk, -1.0);
  put(A, d.Phi, nk + nf, nk + nf);
  put(B, d.CK_d.B, 0, 0);
  put(B, d.CF_d.B, nk, nz);
  put(B, product(d.G_u, d.CK_d.D), nk + nf, 0);
  put(B, d.G_mu, nk + nf, nz);
  put(B, product(d.G_u, d.CF_d.D), nk + nf, nz, -1.0);
  put(B, d.G_eta, nk + nf, nz + n);  // last: with G_eta = 0 its columns add exact zeros to every sum
  std::vector<double> u_max = zeta_max, x0(N, 0.0);
  u_max.insert(u_max.end(), n, d.M);
  u_max.insert(u_max.end(), eta_max.begin(), eta_max.end());
  for (std::size_t i = 0; i < n; ++i) x0[nk + nf + i] = eta_max[i];
  AdaptiveStateBounds out;
  out.peak = peak_bound(A, B, u_max, x0);
  const auto& s = out.peak.state;
  out.x_ck.assign(s.begin(), s.begin() + static_cast<long>(nk));
  out.x_cf.assign(s.begin() + static_cast<long>(nk), s.begin() + static_cast<long>(nk + nf));
  out.eta_hat.assign(s.begin() + static_cast<long>(nk + nf), s.end());
  return out;
}

double pid_integral_bound(const DesignData& d, std::size_t joint, double e_max, double edot_max) {
  const double Ki = std::fabs(d.pid_K_i[joint]);
  if (Ki == 0.0) return e_max;
  return (d.links[joint].tau_max + std::fabs(d.pid_K_p[joint]) * e_max + std::fabs(d.pid_K_d[joint]) * edot_max) / Ki;
}

}  // namespace amcgen::codegen
