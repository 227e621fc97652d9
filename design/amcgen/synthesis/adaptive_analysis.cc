#include "amcgen/synthesis/adaptive_analysis.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "amcgen/numerics/discretise.h"

namespace amcgen {
namespace {

template <int MaxIn>
DiscreteFilter<MaxIn> to_filter(const StateSpace& s, const char* name) {
  if (s.states() > kMaxFilterStates || s.inputs() > MaxIn || s.outputs() > kMaxInputs)
    throw std::invalid_argument(fmt::format("make_adaptive_law: {} has {} states, {} inputs, {} outputs; the flight "
                                            "code's capacity is {}, {}, {} (control/adaptive_controller.h)",
                                            name, s.states(), s.inputs(), s.outputs(), kMaxFilterStates, MaxIn,
                                            kMaxInputs));
  DiscreteFilter<MaxIn> f;
  f.A = s.A;
  f.B = s.B;
  f.C = s.C;
  f.D = s.D;
  return f;
}

template <int MaxIn>
StateSpace to_state_space(const DiscreteFilter<MaxIn>& f, double Ts) {
  StateSpace s;
  s.A = f.A;
  s.B = f.B;
  s.C = f.C;
  s.D = f.D;
  s.Ts = Ts;
  return s;
}

// The law's matrices at run-time size, for the analyses below (copies, so the results equal those of
// the dynamic-size law they were made from).
struct LawMatrices {
  Eigen::MatrixXd K, P, Phi, G_u, G_mu, G_eta;
  StateSpace CF_d;
};

LawMatrices matrices(const AdaptiveLaw& L) {
  return {L.K, L.P, L.Phi, L.G_u, L.G_mu, L.G_eta, to_state_space(L.CF_d, L.Ts)};
}

}  // namespace

StateSpace filter_state_space(const DiscreteFilter<kMaxOutputs>& f, double Ts) { return to_state_space(f, Ts); }
StateSpace filter_state_space(const DiscreteFilter<kMaxEta>& f, double Ts) { return to_state_space(f, Ts); }

AdaptiveLaw make_adaptive_law(const Eigen::MatrixXd& K, const Eigen::MatrixXd& A_bc, const Eigen::MatrixXd& B_bc,
                              const Eigen::MatrixXd& P, double Gamma, double M, double epsilon_mu, double k_sp,
                              const StateSpace& CK, const StateSpace& CF, const std::vector<std::string>& outputs,
                              double Ts, OuterLoopGains outer) {
  const auto n = A_bc.rows(), m = B_bc.cols();
  if (!(Ts > 0.0)) throw std::invalid_argument(fmt::format("make_adaptive_law: Ts = {} is not > 0", Ts));
  if (!(std::isfinite(k_sp) && k_sp >= 0.0))
    throw std::invalid_argument(fmt::format("make_adaptive_law: the predictor gain k_sp = {} is not finite and >= 0", k_sp));
  if (CK.outputs() != m || CF.outputs() != m || CF.inputs() != n)
    throw std::invalid_argument(fmt::format("make_adaptive_law: C K_des is {}x{}, C F is {}x{}, need {}x? and {}x{}",
                                            CK.outputs(), CK.inputs(), CF.outputs(), CF.inputs(), m, m, n));
  if (n > kMaxEta || m > kMaxInputs)
    throw std::invalid_argument(fmt::format("make_adaptive_law: {} states and {} inputs; the flight code's capacity "
                                            "is {} and {} (control/adaptive_controller.h)", n, m, kMaxEta, kMaxInputs));
  AdaptiveLaw law;
  law.Ts = Ts;
  law.K = K;
  law.P = P;
  law.Gamma = Gamma;
  law.M = M;
  law.epsilon_mu = epsilon_mu;
  Eigen::MatrixXd Bin(n, m + n);
  Bin << B_bc, Eigen::MatrixXd::Identity(n, n);
  // The k_sp eta input's ZOH gain is k_sp times mu_hat's (both enter through I): G_eta = k_sp G_mu. At
  // k_sp = 0, A_bc - 0 I is A_bc exactly, so the law is the paper's bit for bit.
  const Eigen::MatrixXd A_k = A_bc - k_sp * Eigen::MatrixXd::Identity(n, n);
  const StateSpace pred = c2d_zoh(make_state_space(A_k, Bin, Eigen::MatrixXd::Identity(n, n),
                                                   Eigen::MatrixXd::Zero(n, m + n)), Ts);
  law.Phi = pred.A;
  law.G_u = pred.B.leftCols(m);
  law.G_mu = pred.B.rightCols(n);
  law.G_eta = k_sp * pred.B.rightCols(n);
  law.CK_d = to_filter<kMaxOutputs>(c2d_zoh(CK, Ts), "C K_des");
  law.CF_d = to_filter<kMaxEta>(c2d_zoh(CF, Ts), "C F");
  law.outputs = output_list(outputs);
  if (law.outputs.size != CK.inputs())
    throw std::invalid_argument(fmt::format("make_adaptive_law: {} outputs, C K_des has {} inputs", outputs.size(),
                                            CK.inputs()));
  law.outer = outer;
  return law;
}

double adaptation_spectral_radius(const AdaptiveLaw& law, double Gamma) {
  const LawMatrices L = matrices(law);
  const auto n = L.Phi.rows();
  const double g = law.Ts * Gamma;
  Eigen::MatrixXd E(2 * n, 2 * n);
  E << L.Phi - g * L.G_mu * L.P, L.G_mu, -g * L.P, Eigen::MatrixXd::Identity(n, n);
  return spectral_radius(E);
}

double adaptation_gamma_max(const AdaptiveLaw& law) {
  double lo = 0.0, hi = 1.0;
  while (adaptation_spectral_radius(law, hi) < 1.0) {
    lo = hi;
    hi *= 2.0;
    if (hi > 1e12) return std::numeric_limits<double>::infinity();
  }
  while (hi - lo > 1e-6 * hi) {
    const double mid = 0.5 * (lo + hi);
    (adaptation_spectral_radius(law, mid) < 1.0 ? lo : hi) = mid;
  }
  return lo;
}

double euler_spectral_radius(const Eigen::MatrixXd& A_bc, const Eigen::MatrixXd& P, double Gamma, double Ts,
                             double k_sp) {
  const auto n = A_bc.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd E(2 * n, 2 * n);
  E << I + Ts * (A_bc - k_sp * I), Ts * I, -Ts * Gamma * P, I;
  return spectral_radius(E);
}

namespace {

// The linearised controller eta -> u_c = -K eta + u_ad as a discrete system with state
// [eta_hat; mu_hat(k-1); x_cf]: mu_hat = m - g P (eta_hat - eta), u_ad = -(C F)_d(mu_hat), and the
// predictor's eta_hat' = Phi eta_hat + G_u u_ad + G_mu mu_hat + G_eta eta.
StateSpace linear_controller(const AdaptiveLaw& law) {
  using Eigen::MatrixXd;
  const LawMatrices L = matrices(law);
  const auto n = L.Phi.rows(), nc = L.CF_d.states();
  const double g = law.Ts * law.Gamma;
  const MatrixXd I = MatrixXd::Identity(n, n);
  // mu_hat = Mx x + Me eta with x = [eta_hat; m; x_cf]
  MatrixXd Mx = MatrixXd::Zero(n, 2 * n + nc);
  Mx.leftCols(n) = -g * L.P;
  Mx.middleCols(n, n) = I;
  const MatrixXd Me = g * L.P;
  // u_ad = Ux x + Ue eta
  MatrixXd Ux = -L.CF_d.D * Mx;
  Ux.rightCols(nc) -= L.CF_d.C;
  const MatrixXd Ue = -L.CF_d.D * Me;
  StateSpace c;
  c.Ts = law.Ts;
  c.A = MatrixXd::Zero(2 * n + nc, 2 * n + nc);
  c.B = MatrixXd::Zero(2 * n + nc, n);
  c.A.topRows(n) = L.G_u * Ux + L.G_mu * Mx;
  c.A.topLeftCorner(n, n) += L.Phi;
  c.B.topRows(n) = L.G_u * Ue + L.G_mu * Me;
  c.B.topRows(n) += L.G_eta;
  c.A.middleRows(n, n) = Mx;
  c.B.middleRows(n, n) = Me;
  c.A.bottomRows(nc) = L.CF_d.B * Mx;
  c.A.bottomRightCorner(nc, nc) += L.CF_d.A;
  c.B.bottomRows(nc) = L.CF_d.B * Me;
  c.C = Ux;
  c.D = Ue - L.K;
  return c;
}

}  // namespace

double time_delay_margin(const AdaptiveLaw& law, const Eigen::MatrixXd& A_b, const Eigen::MatrixXd& B_b) {
  using Eigen::MatrixXcd;
  const auto n = A_b.rows(), m = B_b.cols();
  const StateSpace plant = c2d_zoh(make_state_space(A_b, B_b, Eigen::MatrixXd::Identity(n, n),
                                                    Eigen::MatrixXd::Zero(n, m)), law.Ts);
  // v -> u_c; the loop closes with v = u_c, so the negative-feedback loop transfer is L = -G.
  const StateSpace G = series(plant, linear_controller(law));
  const double w_nyq = M_PI / law.Ts;
  // The sweep's grid, and L there computed once for all channels (the design's searches evaluate this
  // margin for every candidate filter).
  const int N = 4000;
  std::vector<double> grid(N + 1, 1e-3);
  for (int k = 1; k <= N; ++k) grid[static_cast<std::size_t>(k)] = 1e-3 * std::pow(w_nyq * 0.999 / 1e-3, static_cast<double>(k) / N);
  std::vector<MatrixXcd> L_grid(grid.size());
  for (std::size_t k = 0; k < grid.size(); ++k) L_grid[k] = -freqresp(G, grid[k]);
  double tau = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < m; ++i) {
    // l_i: the loop seen at input i with the other loops closed, L_ii - L_io (I + L_oo)^-1 L_oi.
    std::vector<Eigen::Index> o;
    for (Eigen::Index j = 0; j < m; ++j)
      if (j != i) o.push_back(j);
    auto l_of = [&](const MatrixXcd& L) {
      MatrixXcd Loo(m - 1, m - 1), Lio(1, m - 1), Loi(m - 1, 1);
      for (Eigen::Index a = 0; a < m - 1; ++a) {
        Lio(0, a) = L(i, o[a]);
        Loi(a, 0) = L(o[a], i);
        for (Eigen::Index b = 0; b < m - 1; ++b) Loo(a, b) = L(o[a], o[b]);
      }
      const MatrixXcd S = (MatrixXcd::Identity(m - 1, m - 1) + Loo).partialPivLu().solve(Loi);
      return L(i, i) - (Lio * S)(0, 0);
    };
    auto l_i = [&](double w) { return l_of(-freqresp(G, w)); };
    double w_prev = grid[0], mag_prev = std::abs(l_of(L_grid[0])) - 1.0;
    for (int k = 1; k <= N; ++k) {
      const double w = grid[static_cast<std::size_t>(k)];
      const double mag = std::abs(l_of(L_grid[static_cast<std::size_t>(k)])) - 1.0;
      if ((mag_prev > 0.0) != (mag > 0.0)) {
        double a = w_prev, b = w, fa = mag_prev;
        while (b - a > 1e-10 * b) {
          const double c = 0.5 * (a + b), fc = std::abs(l_i(c)) - 1.0;
          if ((fa > 0.0) == (fc > 0.0)) {
            a = c;
            fa = fc;
          } else {
            b = c;
          }
        }
        const double wc = 0.5 * (a + b);
        // A delay tau adds the lag wc tau; the crossover reaches -1 once arg(l) - wc tau = pi (mod 2 pi),
        // so the margin is the phase still to go, in [0, 2 pi) (the loop is stable without delay).
        const double pm = std::fmod(std::arg(l_i(wc)) + 3.0 * M_PI, 2.0 * M_PI);
        tau = std::min(tau, pm / wc);
      }
      w_prev = w;
      mag_prev = mag;
    }
  }
  return tau;
}

}  // namespace amcgen
