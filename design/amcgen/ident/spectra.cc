#include "amcgen/ident/spectra.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "amcgen/ident/fft.h"
#include "amcgen/model/error.h"

namespace amcgen {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cd = std::complex<double>;

// The signals of a log side by side: inputs, states, then mu_m (when present), decimated.
MatrixXd signals(const IdentLog& l, bool mu, int D) {
  const Eigen::Index m = l.u.cols(), n = l.x.cols();
  MatrixXd z(l.rows(), m + n + (mu ? n : 0));
  z << l.u, l.x, (mu ? l.mu : MatrixXd(l.rows(), 0));
  if (D == 1) return z;
  // Two passes of a causal D-sample moving average, then every D-th sample.
  for (int pass = 0; pass < 2; ++pass) {
    MatrixXd f(z.rows() - (D - 1), z.cols());
    Eigen::RowVectorXd acc = z.topRows(D).colwise().sum();
    for (Eigen::Index i = 0; i < f.rows(); ++i) {
      f.row(i) = acc / D;
      if (i + D < z.rows()) acc += z.row(i + D) - z.row(i);
    }
    z = f;
  }
  MatrixXd out((z.rows() + D - 1) / D, z.cols());
  for (Eigen::Index i = 0; i < out.rows(); ++i) out.row(i) = z.row(i * D);
  return out;
}

// Welch sums of one window length: per FFT bin 1..bins, G_zu (channels x inputs) and G_zz's diagonal.
struct WelchSums {
  std::vector<MatrixXcd> G_zu;
  std::vector<Eigen::VectorXd> G_zz;
  double d_omega = 0.0;
  long windows = 0;
};

// Windows of L samples, zero-padded to the FFT's N = next_power_of_two(L).
WelchSums welch(const std::vector<MatrixXd>& zs, Eigen::Index m, long L, double dt, double omega_top) {
  WelchSums s;
  const long N = next_power_of_two(L);
  s.d_omega = 2.0 * M_PI / (static_cast<double>(N) * dt);
  const long bins = std::min(N / 2, static_cast<long>(std::ceil(omega_top / s.d_omega)) + 2);
  const Eigen::Index c = zs.front().cols();
  s.G_zu.assign(static_cast<std::size_t>(bins), MatrixXcd::Zero(c, m));
  s.G_zz.assign(static_cast<std::size_t>(bins), Eigen::VectorXd::Zero(c));
  Eigen::VectorXd hann(L);
  for (long i = 0; i < L; ++i)
    hann(i) = 0.5 - 0.5 * std::cos(2.0 * M_PI * static_cast<double>(i) / static_cast<double>(L));
  std::vector<cd> buf(static_cast<std::size_t>(N));
  MatrixXcd Z(c, bins);
  for (const MatrixXd& z : zs)
    for (long from = 0; from + L <= z.rows(); from += L / 2) {
      for (Eigen::Index ch = 0; ch < c; ++ch) {
        const auto seg = z.col(ch).segment(from, L);
        const double mean = seg.mean();
        std::fill(buf.begin(), buf.end(), cd(0.0));
        for (long i = 0; i < L; ++i) buf[static_cast<std::size_t>(i)] = (seg(i) - mean) * hann(i);
        fft_in_place(buf);
        for (long k = 0; k < bins; ++k) Z(ch, k) = buf[static_cast<std::size_t>(k + 1)];
      }
      for (long k = 0; k < bins; ++k) {
        const auto zk = Z.col(k);
        s.G_zu[static_cast<std::size_t>(k)] += zk * zk.head(m).adjoint();
        s.G_zz[static_cast<std::size_t>(k)] += zk.cwiseAbs2();
      }
      ++s.windows;
    }
  return s;
}

// One window length's spectra at frequency w: the bins' average inside [w / rho, w rho], or the
// interpolation between the two nearest bins. Returns the number of bins averaged (0: none usable).
int spectra_at(const WelchSums& s, double w, double rho, double omega_lo, MatrixXcd& G_zu, Eigen::VectorXd& G_zz) {
  const auto bins = static_cast<long>(s.G_zu.size());
  G_zu.setZero(s.G_zu.front().rows(), s.G_zu.front().cols());
  G_zz.setZero(s.G_zz.front().size());
  int count = 0;
  for (long k = 0; k < bins; ++k) {
    const double wk = static_cast<double>(k + 1) * s.d_omega;
    if (wk >= w / rho && wk <= w * rho && wk >= omega_lo) {
      G_zu += s.G_zu[static_cast<std::size_t>(k)];
      G_zz += s.G_zz[static_cast<std::size_t>(k)];
      ++count;
    }
  }
  if (count >= 2) return count;
  const double kf = w / s.d_omega - 1.0;  // fractional bin index
  const auto k0 = static_cast<long>(std::floor(kf));
  if (k0 < 0 || k0 + 1 >= bins || static_cast<double>(k0 + 1) * s.d_omega < omega_lo) return 0;
  const double a = kf - static_cast<double>(k0);
  G_zu = (1.0 - a) * s.G_zu[static_cast<std::size_t>(k0)] + a * s.G_zu[static_cast<std::size_t>(k0 + 1)];
  G_zz = (1.0 - a) * s.G_zz[static_cast<std::size_t>(k0)] + a * s.G_zz[static_cast<std::size_t>(k0 + 1)];
  return 1;
}

// Partial coherence of each output channel (rows m.. of G_zu) with each input given the others.
MatrixXd partial_coherence(const MatrixXcd& G_zu, const Eigen::VectorXd& G_zz, Eigen::Index m, Eigen::Index n) {
  const MatrixXcd G_uu = G_zu.topRows(m), G_xu = G_zu.middleRows(m, n);
  MatrixXd g(n, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    std::vector<Eigen::Index> r;
    for (Eigen::Index k = 0; k < m; ++k)
      if (k != j) r.push_back(k);
    const auto R = static_cast<Eigen::Index>(r.size());
    MatrixXcd Grr(R, R), Grj(R, 1), Gxr(n, R);
    for (Eigen::Index a = 0; a < R; ++a) {
      Grj(a, 0) = G_uu(r[static_cast<std::size_t>(a)], j);
      Gxr.col(a) = G_xu.col(r[static_cast<std::size_t>(a)]);
      for (Eigen::Index b = 0; b < R; ++b)
        Grr(a, b) = G_uu(r[static_cast<std::size_t>(a)], r[static_cast<std::size_t>(b)]);
    }
    const MatrixXcd P = R > 0 ? MatrixXcd(Grr.inverse()) : MatrixXcd(0, 0);
    const double Gjj = R > 0 ? (G_uu(j, j) - (Grj.adjoint() * P * Grj)(0, 0)).real() : G_uu(j, j).real();
    for (Eigen::Index i = 0; i < n; ++i) {
      cd Gxj = G_xu(i, j);
      double Gxx = G_zz(m + i);
      if (R > 0) {
        Gxj -= (Gxr.row(i) * P * Grj)(0, 0);
        Gxx -= (Gxr.row(i) * P * Gxr.row(i).adjoint())(0, 0).real();
      }
      const double den = Gjj * Gxx;
      g(i, j) = den > 0.0 ? std::min(1.0, std::norm(Gxj) / den) : 0.0;
    }
  }
  return g;
}

}  // namespace

std::complex<double> zero_order_hold(double omega, double T) {
  const double x = 0.5 * omega * T;
  const double sinc = std::abs(x) < 1e-8 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
  return std::polar(sinc, -x);
}

FrequencyResponse estimate_frequency_response(const std::vector<IdentLog>& logs, const SpectralOptions& opt) {
  if (!(opt.omega_min > 0.0 && opt.omega_max > opt.omega_min && std::isfinite(opt.omega_max)) ||
      opt.points_per_decade < 2 || opt.window_lengths < 1 || logs.empty())
    throw std::invalid_argument(
        "estimate_frequency_response: needs logs, 0 < omega_min < omega_max, "
        "points_per_decade >= 2, window_lengths >= 1");
  FrequencyResponse fr;
  fr.dt = logs.front().dt;
  fr.has_mu = true;
  for (const IdentLog& l : logs) {
    if (std::abs(l.dt - fr.dt) > kSamplingTolerance * fr.dt)
      throw InputError(l.file, 0, "t",
                       fmt::format("sampled every {:.6g} s, {} every {:.6g} s: the logs of one "
                                   "identification need one sampling interval",
                                   l.dt, logs.front().file, fr.dt));
    fr.has_mu = fr.has_mu && l.mu.cols() == l.x.cols();
  }
  const Eigen::Index m = logs.front().u.cols(), n = logs.front().x.cols();
  fr.decimation = std::max(1, static_cast<int>(std::floor(2.0 * M_PI / (fr.dt * 20.0 * opt.omega_max))));
  const double dt = fr.dt * fr.decimation;
  std::vector<MatrixXd> zs;
  for (const IdentLog& l : logs) zs.push_back(signals(l, fr.has_mu, fr.decimation));
  const auto L_max = static_cast<long>(std::ceil(kLongestWindowPeriods * 2.0 * M_PI / opt.omega_min / dt));
  for (std::size_t i = 0; i < logs.size(); ++i)
    if (zs[i].rows() < L_max)
      throw InputError(logs[i].file, 0, "t",
                       fmt::format("{:.6g} s of log, shorter than the longest window ({:.6g} s, "
                                   "{:g} periods of {:.4g} rad/s)",
                                   static_cast<double>(logs[i].rows()) * logs[i].dt, static_cast<double>(L_max) * dt,
                                   kLongestWindowPeriods, opt.omega_min));
  std::vector<WelchSums> sums;
  for (int k = 0; k < opt.window_lengths && (L_max >> k) >= 16; ++k) {
    sums.push_back(welch(zs, m, L_max >> k, dt, opt.omega_max * 1.2));
    fr.windows_s.push_back(static_cast<double>(L_max >> k) * dt);
  }
  const double decades = std::log10(opt.omega_max / opt.omega_min);
  const int points = static_cast<int>(std::ceil(decades * opt.points_per_decade)) + 1;
  const double rho = std::pow(10.0, 0.5 * decades / (points - 1));
  const Eigen::Index c = zs.front().cols();
  for (int g = 0; g < points; ++g) {
    const double w = opt.omega_min * std::pow(opt.omega_max / opt.omega_min, static_cast<double>(g) / (points - 1));
    MatrixXcd H = MatrixXcd::Zero(n, m), H_mu = MatrixXcd::Zero(n, m);
    MatrixXd gamma = MatrixXd::Zero(n, m), weight = MatrixXd::Zero(n, m), best = MatrixXd::Zero(n, m);
    for (std::size_t k = 0; k < sums.size(); ++k) {
      MatrixXcd G_zu;
      Eigen::VectorXd G_zz;
      const int bins = spectra_at(sums[k], w, rho, kWindowPeriods * 2.0 * M_PI / fr.windows_s[k], G_zu, G_zz);
      if (bins == 0 || sums[k].windows == 0) continue;
      const Eigen::PartialPivLU<MatrixXcd> lu(G_zu.topRows(m));
      if (!(std::abs(lu.determinant()) > 0.0)) continue;
      const MatrixXcd Hk = lu.solve(G_zu.bottomRows(c - m).adjoint()).adjoint();  // G_zu G_uu^-1 (G_uu Hermitian)
      const MatrixXd gk = partial_coherence(G_zu, G_zz, m, n);
      const double n_d = static_cast<double>(sums[k].windows) * bins;
      for (Eigen::Index i = 0; i < n; ++i)
        for (Eigen::Index j = 0; j < m; ++j) {
          const double g2 = std::clamp(gk(i, j), 1e-6, 0.9999);
          const double wk = 2.0 * n_d * g2 / (1.0 - g2);
          weight(i, j) += wk;
          best(i, j) = std::max(best(i, j), wk);
          gamma(i, j) += wk * gk(i, j);
          H(i, j) += wk * Hk(i, j);
          if (fr.has_mu) H_mu(i, j) += wk * Hk(n + i, j);
        }
    }
    if (!(weight.minCoeff() > 0.0)) continue;  // no window serves this frequency
    fr.omega.push_back(w);
    fr.H.push_back(H.cwiseQuotient(weight.cast<cd>()));
    fr.H_mu.push_back(H_mu.cwiseQuotient(weight.cast<cd>()));
    fr.coherence.push_back(gamma.cwiseQuotient(weight));
    fr.random_error.push_back(best.cwiseSqrt().cwiseInverse());
  }
  return fr;
}

}  // namespace amcgen
