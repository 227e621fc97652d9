#include "amcgen/ident/hover_fit.h"

#include <fmt/format.h>

#include <cmath>
#include <nlopt.hpp>
#include <stdexcept>

#include "amcgen/model/error.h"

namespace amcgen {
namespace {

using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using cd = std::complex<double>;

constexpr double kPhaseWeight = 0.01745;  // Tischler's W_p: 1 dB of magnitude ~ 7.57 deg of phase

// A row x_i' = x_k: one entry 1 in A's row, the rest of it and B's row zero.
bool kinematic_row(const HoverModel& h, Eigen::Index i) {
  return h.B.row(i).isZero(0.0) && (h.A.row(i).array() != 0.0).count() == 1 && h.A.row(i).sum() == 1.0;
}

FitParameter parameter(const std::string& name, bool in_B, Eigen::Index row, Eigen::Index col, double start) {
  FitParameter p;
  p.name = name;
  p.in_B = in_B;
  p.row = static_cast<int>(row);
  p.col = static_cast<int>(col);
  p.start = p.value = start;
  return p;
}

double coherence_weight(double g2) {
  const double w = 1.58 * (1.0 - std::exp(-g2));
  return w * w;
}

// The fit's state: the free entries, the pairs, and the residuals of a candidate.
struct Problem {
  const HoverModel& start;
  const FrequencyResponse& fr;
  std::vector<FitParameter> params;
  std::vector<ChannelFit> channels;
  int evaluations = 0;

  void set(const VectorXd& theta, MatrixXd& A, MatrixXd& B) const {
    A = start.A;
    B = start.B;
    for (std::size_t p = 0; p < params.size(); ++p)
      (params[p].in_B ? B : A)(params[p].row, params[p].col) = theta(static_cast<Eigen::Index>(p));
  }
  long residual_count() const {
    long n = 0;
    for (const ChannelFit& c : channels) n += 2 * static_cast<long>(c.points.size());
    return n;
  }
  // r: per pair and point, sqrt(20 / n_w W_gamma) times the magnitude error (dB) and sqrt(W_p) times
  // the phase error (deg); r'r is the sum of the pairs' costs. J (when given): dr/dtheta, from
  // d ln(H/T) = -dT / T with dT/dA_ab = R e_a e_b' T and dT/dB_ab = R e_a e_b' Z, R = (jw I - A)^-1.
  VectorXd residuals(const VectorXd& theta, std::vector<double>* costs = nullptr, MatrixXd* J = nullptr) const {
    MatrixXd A, B;
    set(theta, A, B);
    std::vector<MatrixXcd> R(fr.omega.size()), T(fr.omega.size());
    VectorXd r(residual_count());
    if (J) J->setZero(r.size(), theta.size());
    const double dB = 20.0 / std::log(10.0), deg = 180.0 / M_PI;
    Eigen::Index at = 0;
    for (const ChannelFit& c : channels) {
      double cost = 0.0;
      for (int k : c.points) {
        const auto kk = static_cast<std::size_t>(k);
        if (T[kk].size() == 0) {
          const cd jw(0.0, fr.omega[kk]);
          R[kk] = (jw * MatrixXcd::Identity(A.rows(), A.cols()) - A.cast<cd>()).partialPivLu().inverse();
          MatrixXcd rhs = B.cast<cd>() * zero_order_hold(fr.omega[kk], fr.dt);
          if (fr.has_mu) rhs += fr.H_mu[kk];
          T[kk] = R[kk] * rhs;
        }
        const cd Tij = T[kk](c.state, c.input), ratio = fr.H[kk](c.state, c.input) / Tij;
        const double s = std::sqrt(20.0 / static_cast<double>(c.points.size()) *
                                   coherence_weight(fr.coherence[kk](c.state, c.input)));
        r(at) = s * dB * std::log(std::abs(ratio));
        r(at + 1) = s * std::sqrt(kPhaseWeight) * deg * std::arg(ratio);
        if (J)
          for (std::size_t q = 0; q < params.size(); ++q) {
            const FitParameter& p = params[q];
            const cd dT =
                p.in_B ? (p.col == c.input ? R[kk](c.state, p.row) * zero_order_hold(fr.omega[kk], fr.dt) : cd(0.0))
                       : R[kk](c.state, p.row) * T[kk](p.col, c.input);
            const cd d = -dT / Tij;
            (*J)(at, static_cast<Eigen::Index>(q)) = s * dB * d.real();
            (*J)(at + 1, static_cast<Eigen::Index>(q)) = s * std::sqrt(kPhaseWeight) * deg * d.imag();
          }
        cost += r(at) * r(at) + r(at + 1) * r(at + 1);
        at += 2;
      }
      if (costs) costs->push_back(cost);
    }
    return r;
  }
};

// The pairs to fit: those with enough coherent frequencies.
std::vector<ChannelFit> coherent_pairs(const FrequencyResponse& fr, Eigen::Index n, Eigen::Index m,
                                       const FitOptions& o) {
  std::vector<ChannelFit> out;
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      ChannelFit c;
      c.state = static_cast<int>(i);
      c.input = static_cast<int>(j);
      double sum = 0.0;
      for (std::size_t k = 0; k < fr.omega.size(); ++k) {
        const double g2 = fr.coherence[k](i, j);
        if (g2 >= o.coherence_min && std::abs(fr.H[k](i, j)) > 0.0) {
          c.points.push_back(static_cast<int>(k));
          sum += g2;
        }
      }
      if (static_cast<int>(c.points.size()) < o.min_points) continue;
      c.omega_lo = fr.omega[static_cast<std::size_t>(c.points.front())];
      c.omega_hi = fr.omega[static_cast<std::size_t>(c.points.back())];
      c.mean_coherence = sum / static_cast<double>(c.points.size());
      out.push_back(c);
    }
  return out;
}

// The residuals' Jacobian in theta (analytic: Problem::residuals).
MatrixXd jacobian(const Problem& p, const VectorXd& theta) {
  MatrixXd J;
  p.residuals(theta, nullptr, &J);
  return J;
}

// Cramer-Rao bounds, insensitivities and correlations at theta (Tischler Sec. 11.3).
void accuracy(Problem& p, const VectorXd& theta) {
  const auto np = static_cast<Eigen::Index>(p.params.size());
  const VectorXd r0 = p.residuals(theta);
  const MatrixXd J = jacobian(p, theta);
  const double dof = std::max<double>(1.0, static_cast<double>(r0.size() - np));
  const double s2 = r0.squaredNorm() / dof;
  const MatrixXd F = J.transpose() * J;
  // C = s^2 F^+ (the pseudo-inverse, so that an unidentifiable direction shows as a huge bound, not a failure).
  const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(F);
  const VectorXd lam = eig.eigenvalues();
  VectorXd inv = VectorXd::Zero(np);
  for (Eigen::Index i = 0; i < np; ++i)
    inv(i) =
        lam(i) > 1e-14 * lam.cwiseAbs().maxCoeff() ? 1.0 / lam(i) : 1.0 / (1e-14 * lam.cwiseAbs().maxCoeff() + 1e-300);
  const MatrixXd C = s2 * eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
  for (Eigen::Index i = 0; i < np; ++i) {
    FitParameter& q = p.params[static_cast<std::size_t>(i)];
    const double v = std::max(std::abs(q.value), 1e-300);
    q.cr_bound = std::sqrt(std::max(C(i, i), 0.0));
    q.cr_percent = 100.0 * q.cr_bound / v;
    q.insensitivity_percent = F(i, i) > 0.0 ? 100.0 * std::sqrt(s2 / F(i, i)) / v : INFINITY;
    for (Eigen::Index k = 0; k < np; ++k) {
      if (k == i || !(C(i, i) > 0.0 && C(k, k) > 0.0)) continue;
      const double rho = std::abs(C(i, k)) / std::sqrt(C(i, i) * C(k, k));
      if (rho > q.max_correlation) {
        q.max_correlation = rho;
        q.most_correlated = p.params[static_cast<std::size_t>(k)].name;
      }
    }
    q.insensitive = q.insensitivity_percent > 10.0;
    q.correlated = !q.insensitive && q.cr_percent > 20.0;
  }
}

}  // namespace

MatrixXcd model_response(const MatrixXd& A, const MatrixXd& B, const FrequencyResponse& fr, std::size_t k) {
  const double w = fr.omega[k];
  const MatrixXcd M = cd(0.0, w) * MatrixXcd::Identity(A.rows(), A.cols()) - A.cast<cd>();
  const Eigen::PartialPivLU<MatrixXcd> lu(M);
  if (!(std::abs(lu.determinant()) > 0.0)) throw std::domain_error(fmt::format("jw I - A is singular at w = {:g}", w));
  MatrixXcd rhs = B.cast<cd>() * zero_order_hold(w, fr.dt);
  if (fr.has_mu) rhs += fr.H_mu[k];
  return lu.solve(rhs);
}

namespace {

// L-BFGS on x = theta / |theta_0| (every free entry starts at +-1 and may move by ten times its start),
// with the gradient 2 J_r' r of the cost r'r. Returns the minimiser; *stop says why it stopped.
VectorXd minimise(Problem& p, const VectorXd& theta0, const FitOptions& opt, std::string* stop) {
  const auto np = theta0.size();
  const VectorXd scale = theta0.cwiseAbs();
  struct Ctx {
    Problem* p;
    const VectorXd* scale;
  } ctx{&p, &scale};
  nlopt::opt o(nlopt::LD_LBFGS, static_cast<unsigned>(np));
  std::vector<double> x(static_cast<std::size_t>(np)), lo(x.size()), hi(x.size());
  for (Eigen::Index i = 0; i < np; ++i) {
    const auto k = static_cast<std::size_t>(i);
    x[k] = theta0(i) / scale(i);
    lo[k] = x[k] - 10.0;
    hi[k] = x[k] + 10.0;
  }
  o.set_lower_bounds(lo);
  o.set_upper_bounds(hi);
  o.set_xtol_rel(opt.xtol_rel);
  o.set_ftol_rel(1e-12);
  o.set_maxeval(opt.max_evaluations);
  o.set_min_objective(
      [](unsigned k, const double* xs, double* grad, void* data) -> double {
        auto* c = static_cast<Ctx*>(data);
        ++c->p->evaluations;
        try {
          const VectorXd th = Eigen::Map<const VectorXd>(xs, k).cwiseProduct(*c->scale);
          MatrixXd J;
          const VectorXd r = c->p->residuals(th, nullptr, grad ? &J : nullptr);
          if (grad) Eigen::Map<VectorXd>(grad, k) = (2.0 * J.transpose() * r).cwiseProduct(*c->scale);
          return r.squaredNorm();
        } catch (const std::exception&) {
          return HUGE_VAL;  // a singular jw I - A: not a candidate
        }
      },
      &ctx);
  double f = 0.0;
  try {
    const nlopt::result res = o.optimize(x, f);
    *stop = res == nlopt::MAXEVAL_REACHED ? "the evaluation limit" : res == nlopt::XTOL_REACHED ? "xtol" : "ftol";
  } catch (const nlopt::roundoff_limited&) {
    *stop = "round-off";  // x holds the best point found
  } catch (const std::runtime_error&) {
    *stop = "nlopt failure";  // likewise (a line search that found no descent)
  }
  return Eigen::Map<const VectorXd>(x.data(), np).cwiseProduct(scale);
}

// The free entries: the nonzeros of the rows that are not kinematic.
std::vector<FitParameter> free_parameters(const HoverModel& start) {
  std::vector<FitParameter> out;
  const Eigen::Index n = start.A.rows(), m = start.B.cols();
  for (Eigen::Index i = 0; i < n; ++i) {
    if (kinematic_row(start, i)) continue;
    const std::string& s = start.states[static_cast<std::size_t>(i)];
    for (Eigen::Index k = 0; k < n; ++k)
      if (start.A(i, k) != 0.0)
        out.push_back(parameter(fmt::format("A({},{})", s, start.states[static_cast<std::size_t>(k)]), false, i, k,
                                start.A(i, k)));
    for (Eigen::Index k = 0; k < m; ++k)
      if (start.B(i, k) != 0.0)
        out.push_back(parameter(fmt::format("B({},{})", s, start.inputs[static_cast<std::size_t>(k)]), true, i, k,
                                start.B(i, k)));
  }
  return out;
}

void require_every_input(const HoverModel& start, const std::vector<ChannelFit>& channels, const FrequencyResponse& fr,
                         const FitOptions& opt, const std::string& files) {
  for (std::size_t j = 0; j < start.inputs.size(); ++j) {
    bool any = false;
    for (const ChannelFit& c : channels) any = any || c.input == static_cast<int>(j);
    if (!any)
      throw InputError(
          files, 0, "coherence",
          fmt::format("the coherence of every response to input '{}' is below {:g} at all but at most "
                      "{} of the frequencies {:.4g}-{:.4g} rad/s: the logs do not identify it",
                      start.inputs[j], opt.coherence_min, opt.min_points - 1, fr.omega.front(), fr.omega.back()));
  }
}

}  // namespace

HoverFit fit_hover_model(const HoverModel& start, const FrequencyResponse& fr, const FitOptions& opt,
                         const std::string& files) {
  const Eigen::Index n = start.A.rows(), m = start.B.cols();
  if (fr.omega.empty() || fr.H.front().rows() != n || fr.H.front().cols() != m)
    throw std::invalid_argument("fit_hover_model: the frequency response and the model differ in dimensions");
  Problem p{start, fr, free_parameters(start), coherent_pairs(fr, n, m, opt)};
  require_every_input(start, p.channels, fr, opt, files);
  const auto np = static_cast<Eigen::Index>(p.params.size());
  VectorXd theta0(np);
  for (Eigen::Index i = 0; i < np; ++i) theta0(i) = p.params[static_cast<std::size_t>(i)].start;
  HoverFit fit;
  VectorXd theta;
  std::vector<double> costs;
  // Fit; while some pair costs more than max_channel_cost, drop the worst and fit again from the start.
  for (;;) {
    theta = minimise(p, theta0, opt, &fit.stop);
    costs.clear();
    p.residuals(theta, &costs);
    const auto worst = static_cast<std::size_t>(std::max_element(costs.begin(), costs.end()) - costs.begin());
    if (costs[worst] <= opt.max_channel_cost || p.channels.size() <= 1) break;
    p.channels[worst].cost = costs[worst];
    fit.excluded.push_back(p.channels[worst]);
    p.channels.erase(p.channels.begin() + static_cast<long>(worst));
    require_every_input(start, p.channels, fr, opt, files);
  }
  std::vector<double> start_costs;
  p.residuals(theta0, &start_costs);
  for (Eigen::Index i = 0; i < np; ++i) p.params[static_cast<std::size_t>(i)].value = theta(i);
  p.set(theta, fit.A, fit.B);
  for (std::size_t c = 0; c < p.channels.size(); ++c) {
    p.channels[c].cost_start = start_costs[c];
    p.channels[c].cost = costs[c];
    fit.cost_start += start_costs[c] / static_cast<double>(p.channels.size());
    fit.cost += costs[c] / static_cast<double>(p.channels.size());
  }
  accuracy(p, theta);
  fit.parameters = p.params;
  fit.channels = p.channels;
  fit.evaluations = p.evaluations;
  return fit;
}

}  // namespace amcgen
