#include "amcgen/synthesis/hinf_synthesis.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <mutex>
#include <nlopt.hpp>
#include <random>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "amcgen/numerics/riccati.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cd = std::complex<double>;

// Without requirements.spectral_abscissa_max the loop must still be strictly stable; 1e-6 /s keeps
// the closed-loop poles well clear of hinf_norm's imaginary-axis test (100 eps ||A||).
constexpr double kDefaultAbscissa = -1e-6;

enum class Channel { S, T, u, e };

std::string allowed_names() {
  std::string s;
  for (const auto& n : hinf_weight_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

Channel channel_of(const std::string& name) {
  if (name == "W_S") return Channel::S;
  if (name == "W_T") return Channel::T;
  if (name == "W_u") return Channel::u;
  if (name == "W_e") return Channel::e;
  throw std::invalid_argument(fmt::format("hinf_synthesis: unknown weight '{}'; allowed: {}", name, allowed_names()));
}

cd polyval(const std::vector<double>& c, cd s) {
  cd v = 0.0;
  for (double a : c) v = v * s + a;
  return v;
}

// |w(jw)|; at w = inf the ratio of the leading coefficients when w is biproper, else 0.
double weight_gain(const TransferFunctionSpec& w, double omega) {
  if (std::isinf(omega)) {
    std::size_t lead = 0;
    while (lead < w.num.size() && w.num[lead] == 0.0) ++lead;
    if (lead == w.num.size()) return 0.0;
    return w.num.size() - lead == w.den.size() ? std::abs(w.num[lead] / w.den[0]) : 0.0;
  }
  return std::abs(polyval(w.num, cd(0.0, omega)) / polyval(w.den, cd(0.0, omega)));
}

bool all_finite(const MatrixXd& M) { return M.allFinite(); }

void check_problem(const HinfProblem& p) {
  const Index n = p.A.rows(), m = p.B.cols();
  if (n == 0 || p.A.cols() != n || p.B.rows() != n || m == 0)
    throw std::invalid_argument(
        fmt::format("hinf_synthesis: A is {}x{}, B is {}x{}; need A n x n, B n x m, n, m >= 1", p.A.rows(),
                    p.A.cols(), p.B.rows(), p.B.cols()));
  if (!all_finite(p.A) || !all_finite(p.B) || !all_finite(p.C_b))
    throw std::invalid_argument("hinf_synthesis: A, B and C_b must be finite");
  if (p.weights.empty())
    throw std::invalid_argument(fmt::format("hinf_synthesis: needs at least one weight ({})", allowed_names()));
  for (const auto& [name, w] : p.weights) {
    const Channel c = channel_of(name);
    if (c == Channel::e && (p.C_b.cols() != n || p.C_b.rows() == 0))
      throw std::invalid_argument(
          fmt::format("hinf_synthesis: W_e needs C_b p x {}, got {}x{}", n, p.C_b.rows(), p.C_b.cols()));
    // transfer_function rejects zero or improper denominators; the weight must be stable so
    // that the weighted channel has an H-infinity norm.
    const StateSpace ws = transfer_function(w.num, w.den);
    if (!is_stable(ws))
      throw std::invalid_argument(fmt::format("hinf_synthesis: weight {} has a pole with Re >= 0 (max Re = {})",
                                              name, spectral_abscissa(ws.A)));
  }
  hinf_alpha_min(p.margins);
  if (p.spectral_abscissa_max && !(*p.spectral_abscissa_max < 0.0))
    throw std::invalid_argument(
        fmt::format("hinf_synthesis: spectral_abscissa_max must be negative, got {}", *p.spectral_abscissa_max));
}

// sigma_max of small complex blocks through the largest eigenvalue of the smaller Gram matrix
// (relative error ~ eps in sigma_max^2), with its work arrays kept between calls. Only the lower
// triangle of the Gram matrix is formed: it is all that SelfAdjointEigenSolver reads.
class SigmaMax {
 public:
  explicit SigmaMax(Index k) : k_(k), gram_(k, k), eig_(k) {}
  template <class Block>
  double operator()(const Block& G) {
    const bool rows = G.rows() <= G.cols();
    const Index k = rows ? G.rows() : G.cols(), l = rows ? G.cols() : G.rows();
    for (Index j = 0; j < k; ++j)
      for (Index i = j; i < k; ++i) {
        cd s = 0.0;
        if (rows)
          for (Index c = 0; c < l; ++c) s += G(i, c) * std::conj(G(j, c));
        else
          for (Index c = 0; c < l; ++c) s += std::conj(G(c, i)) * G(c, j);
        gram_(i, j) = s;
      }
    eig_.compute(gram_, Eigen::EigenvaluesOnly);
    return std::sqrt(std::max(eig_.eigenvalues()(k_ - 1), 0.0));
  }

 private:
  Index k_;
  MatrixXcd gram_;
  Eigen::SelfAdjointEigenSolver<MatrixXcd> eig_;
};

struct Term {
  std::string name;
  Channel channel;
  TransferFunctionSpec weight;
};

std::vector<Term> terms_of(const HinfProblem& p) {
  std::vector<Term> t;
  for (const auto& [name, w] : p.weights) t.push_back({name, channel_of(name), w});
  return t;
}

// Every channel at once: G_all(s) = [K; C_b] (sI - A_bc)^-1 [B, I] holds T_i (top left m x m),
// K (sI - A_bc)^-1 (top right) and C_b (sI - A_bc)^-1 (bottom right); S_i = I - T_i.
class GridEvaluator {
 public:
  GridEvaluator(const HinfProblem& p, std::vector<Term> terms)
      : p_(p), terms_(std::move(terms)), m_(p.B.cols()), n_(p.A.rows()),
        q_(p.C_b.cols() == p.A.rows() ? p.C_b.rows() : 0), sigma_m_(m_), sigma_q_(std::max<Index>(q_, 1)),
        S_(m_, m_), M_(m_, m_) {
    sys_.A = p.A;
    sys_.B.resize(n_, m_ + n_);
    sys_.B << p.B, MatrixXd::Identity(n_, n_);
    sys_.C = MatrixXd::Zero(m_ + q_, n_);
    if (q_ > 0) sys_.C.bottomRows(q_) = p.C_b;
    sys_.D = MatrixXd::Zero(m_ + q_, m_ + n_);
    eig_ = Eigen::EigenSolver<MatrixXd>(n_);
  }

  void set_grid(std::vector<double> omega) {
    omega_ = std::move(omega);
    const std::size_t N = omega_.size();
    gain_.assign(terms_.size() * N, 0.0);
    for (std::size_t t = 0; t < terms_.size(); ++t)
      for (std::size_t k = 0; k < N; ++k) gain_[t * N + k] = weight_gain(terms_[t].weight, omega_[k]);
    weighted.assign(terms_.size() * N, 0.0);
    scaled_mu.assign(N, 0.0);
    log_d.assign(N, Eigen::VectorXd::Zero(m_));
  }

  const std::vector<double>& omega() const { return omega_; }
  std::size_t terms() const { return terms_.size(); }

  /// Evaluates the grid at K. With refresh_scalings the D-scalings are first re-optimised at K
  /// (warm-started). Returns false, leaving the values stale, when a grid frequency is a pole.
  bool evaluate(const MatrixXd& K, bool refresh_scalings = false) {
    sys_.A = p_.A;
    sys_.A.noalias() -= p_.B * K;
    sys_.C.topRows(m_) = K;
    eig_.compute(sys_.A, false);
    abscissa = eig_.eigenvalues().real().maxCoeff();
    const std::size_t N = omega_.size();
    try {
      FrequencyEvaluator fe(sys_);
      for (std::size_t k = 0; k < N; ++k) {
        const MatrixXcd& G = fe.response(omega_[k]);
        const auto T = G.topLeftCorner(m_, m_);
        for (std::size_t t = 0; t < terms_.size(); ++t) {
          double s = 0.0;
          switch (terms_[t].channel) {
            case Channel::S:
              S_ = -T;
              S_.diagonal().array() += 1.0;
              s = sigma_m_(S_);
              break;
            case Channel::T: s = sigma_m_(T); break;
            case Channel::u: s = sigma_m_(G.topRightCorner(m_, n_)); break;
            case Channel::e: s = sigma_q_(G.bottomRightCorner(q_, n_)); break;
          }
          weighted[t * N + k] = gain_[t * N + k] * s;
        }
        // The balanced disk's M = S_i - I/2 = I/2 - T_i (sign is immaterial to mu), D-scaled.
        M_ = -T;
        M_.diagonal().array() += 0.5;
        if (refresh_scalings) mu_diagonal_upper_bound(M_, &log_d[k]);
        const Eigen::ArrayXd d = log_d[k].array().exp();
        for (Index j = 0; j < m_; ++j)
          for (Index i = 0; i < m_; ++i) M_(i, j) *= d(i) / d(j);
        scaled_mu[k] = sigma_m_(M_);
      }
    } catch (const std::domain_error&) {
      return false;
    }
    return true;
  }

  double grid_objective() const {
    double f = 0.0;
    for (double v : weighted) f = std::max(f, v);
    return f;
  }
  double max_scaled_mu() const {
    double f = 0.0;
    for (double v : scaled_mu) f = std::max(f, v);
    return f;
  }

  std::vector<double> weighted;   ///< weighted[t * N + k]: |w_t(jw_k)| sigma_max(G_t(jw_k))
  std::vector<double> scaled_mu;  ///< sigma_max(D_k (I/2 - T_i(jw_k)) D_k^-1) >= mu
  std::vector<Eigen::VectorXd> log_d;
  double abscissa = 0.0;

 private:
  const HinfProblem& p_;
  std::vector<Term> terms_;
  Index m_, n_, q_;
  std::vector<double> omega_, gain_;
  StateSpace sys_;
  Eigen::EigenSolver<MatrixXd> eig_;
  SigmaMax sigma_m_, sigma_q_;
  MatrixXcd S_, M_;
};

// One COBYLA run on x = [vec K (column-major); t].
struct Search {
  GridEvaluator* ev = nullptr;
  Index m = 0, n = 0;
  double t_scale = 1.0;
  double alpha_target = 0.0;
  double abscissa_max = 0.0;
  double abscissa_scale = 1.0;
  int evaluations = 0;
  // The best point seen that meets the margin and abscissa constraints on the grid (by the grid
  // objective itself, not by t), else the least violating one.
  double best_f = kInf, best_violation = kInf;
  bool have_feasible = false;
  MatrixXd best_K;
};

void constraints(unsigned mc, double* result, unsigned nx, const double* x, double* grad, void* data) {
  (void)grad;  // COBYLA is derivative-free
  auto& s = *static_cast<Search*>(data);
  ++s.evaluations;
  const Eigen::Map<const MatrixXd> K(x, s.m, s.n);
  const double t = x[nx - 1];
  GridEvaluator& ev = *s.ev;
  const std::size_t N = ev.omega().size();
  if (!ev.evaluate(K)) {
    std::fill(result, result + mc, 1e3);  // a pole on the grid: far outside the feasible set
    return;
  }
  std::size_t c = 0;
  for (double v : ev.weighted) result[c++] = (v - t) / s.t_scale;
  double violation = -kInf;
  for (std::size_t k = 0; k < N; ++k) {
    result[c] = s.alpha_target * ev.scaled_mu[k] - 1.0;
    violation = std::max(violation, result[c++]);
  }
  result[c] = (ev.abscissa - s.abscissa_max) / s.abscissa_scale;
  violation = std::max(violation, result[c]);
  const double f = ev.grid_objective();
  if (violation <= 0.0) {
    if (!s.have_feasible || f < s.best_f) {
      s.have_feasible = true;
      s.best_f = f;
      s.best_K = K;
    }
  } else if (!s.have_feasible && violation < s.best_violation) {
    s.best_violation = violation;
    s.best_K = K;
  }
}

double objective_t(unsigned nx, const double* x, double* grad, void*) {
  if (grad)
    for (unsigned i = 0; i < nx; ++i) grad[i] = 0.0;
  return x[nx - 1];
}

// The COBYLA run from K0 on ev's grid (whose D-scalings are already set for K0).
MatrixXd cobyla(GridEvaluator& ev, const MatrixXd& K0, double alpha_target, double abscissa_max,
                int max_evaluations, int* evaluations) {
  const Index m = K0.rows(), n = K0.cols();
  Search s;
  s.ev = &ev;
  s.m = m;
  s.n = n;
  s.alpha_target = alpha_target;
  s.abscissa_max = abscissa_max;
  s.abscissa_scale = std::max(1.0, std::abs(abscissa_max));
  double t0 = 1.0;
  if (ev.evaluate(K0)) t0 = ev.grid_objective();
  ++s.evaluations;
  if (!(t0 > 0.0) || !std::isfinite(t0)) t0 = 1.0;
  s.t_scale = t0;
  const unsigned nx = static_cast<unsigned>(m * n + 1);
  std::vector<double> x(nx), step(nx);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < m; ++i) {
      // Steps relative to the entry, floored by a tenth of the row's largest gain: entries that
      // are zero in the start can still move on the row's scale.
      const double row = K0.row(i).cwiseAbs().maxCoeff();
      x[static_cast<std::size_t>(j * m + i)] = K0(i, j);
      step[static_cast<std::size_t>(j * m + i)] = 0.1 * std::max({std::abs(K0(i, j)), 0.1 * row, 1e-3});
    }
  x[nx - 1] = t0;
  step[nx - 1] = 0.1 * t0;
  nlopt::opt opt(nlopt::LN_COBYLA, nx);
  opt.set_min_objective(objective_t, nullptr);
  const std::size_t mc = ev.terms() * ev.omega().size() + ev.omega().size() + 1;
  opt.add_inequality_mconstraint(constraints, &s, std::vector<double>(mc, 0.0));
  opt.set_initial_step(step);
  opt.set_maxeval(max_evaluations);
  opt.set_xtol_rel(1e-5);
  double f = 0.0;
  try {
    opt.optimize(x, f);
  } catch (const std::runtime_error&) {
    // roundoff_limited or a failure: the tracked best point below is still valid.
  }
  *evaluations += s.evaluations;
  return s.best_K.size() ? s.best_K : K0;
}

// The certified values of one gain.
struct Certified {
  MatrixXd K;
  bool stable = false, feasible = false;
  double lower = kInf, upper = kInf;
  std::string worst;
  std::map<std::string, HinfNorm> norms;
  DiskMargin multiloop{0.0, 0.0, 0.0, 0.0, std::numeric_limits<double>::quiet_NaN()};
  double abscissa = 0.0;
  int start = -1;
};

Certified certify(const HinfProblem& p, const MatrixXd& K, double abscissa_max, double rel_tol) {
  Certified c;
  c.K = K;
  c.abscissa = spectral_abscissa(p.A - p.B * K);
  c.stable = c.abscissa < 0.0;
  if (!c.stable) return c;
  c.lower = c.upper = 0.0;
  try {
    for (const auto& [name, w] : p.weights) {
      (void)w;
      const HinfNorm h = hinf_norm(hinf_weighted_channel(p, K, name), rel_tol);
      c.norms[name] = h;
      if (h.lower > c.lower) {
        c.lower = h.lower;
        c.worst = name;
      }
      c.upper = std::max(c.upper, h.upper);
    }
  } catch (const std::domain_error&) {
    // A pole too near the axis for hinf_norm: not a usable gain.
    c.stable = false;
    c.lower = c.upper = kInf;
    return c;
  }
  const Index n = p.A.rows();
  const StateSpace P{p.A, p.B, MatrixXd::Identity(n, n), MatrixXd::Zero(n, p.B.cols()), 0.0};
  c.multiloop = disk_margins(P, K).multiloop;
  c.feasible = c.abscissa <= abscissa_max && c.multiloop.gain_db >= p.margins.gain_db &&
               c.multiloop.phase_deg >= p.margins.phase_deg;
  return c;
}

// Adds w to the sorted grid unless a point lies within 1% of it.
bool add_frequency(std::vector<double>& grid, double w) {
  if (!(w > 0.0) || !std::isfinite(w)) return false;
  for (double g : grid)
    if (std::abs(g - w) <= 0.01 * w) return false;
  grid.insert(std::upper_bound(grid.begin(), grid.end(), w), w);
  return true;
}

std::string key_of(const HinfProblem& p) {
  std::string k;
  auto add_matrix = [&k](const MatrixXd& M) {
    k += fmt::format("[{}x{}", M.rows(), M.cols());
    for (Index i = 0; i < M.size(); ++i) k += fmt::format(" {:a}", M.data()[i]);
    k += "]";
  };
  add_matrix(p.A);
  add_matrix(p.B);
  add_matrix(p.C_b);
  for (const auto& [name, w] : p.weights) {
    k += name + "{";
    for (double v : w.num) k += fmt::format(" {:a}", v);
    k += "/";
    for (double v : w.den) k += fmt::format(" {:a}", v);
    k += "}";
  }
  k += fmt::format("m {:a} {:a}", p.margins.gain_db, p.margins.phase_deg);
  if (p.spectral_abscissa_max) k += fmt::format(" sa {:a}", *p.spectral_abscissa_max);
  return k;
}

}  // namespace

double hinf_alpha_min(const DiskMarginSpec& margins) {
  if (!(margins.gain_db > 0.0) || !std::isfinite(margins.gain_db) || !(margins.phase_deg > 0.0) ||
      !(margins.phase_deg < 90.0))
    throw std::invalid_argument(fmt::format(
        "hinf_alpha_min: need gain_db > 0 and 0 < phase_deg < 90, got {} dB, {} deg", margins.gain_db,
        margins.phase_deg));
  const double g = std::pow(10.0, margins.gain_db / 20.0);
  const double phase = margins.phase_deg * 3.14159265358979323846 / 180.0;
  return std::max(2.0 * (g - 1.0) / (g + 1.0), 2.0 * std::tan(phase / 2.0));
}

StateSpace hinf_weighted_channel(const HinfProblem& p, const MatrixXd& K, const std::string& name) {
  const Channel c = channel_of(name);
  const auto it = p.weights.find(name);
  if (it == p.weights.end())
    throw std::invalid_argument(fmt::format("hinf_weighted_channel: the problem has no weight {}", name));
  const Index n = p.A.rows(), m = p.B.cols();
  if (p.A.cols() != n || p.B.rows() != n || K.rows() != m || K.cols() != n)
    throw std::invalid_argument(fmt::format("hinf_weighted_channel: A {}x{}, B {}x{}, K {}x{}: need K {}x{}",
                                            p.A.rows(), p.A.cols(), p.B.rows(), p.B.cols(), K.rows(), K.cols(),
                                            m, n));
  const MatrixXd Abc = p.A - p.B * K;
  StateSpace G;
  switch (c) {
    case Channel::S: G = make_state_space(Abc, p.B, -K, MatrixXd::Identity(m, m)); break;
    case Channel::T: G = make_state_space(Abc, p.B, K, MatrixXd::Zero(m, m)); break;
    case Channel::u: G = make_state_space(Abc, MatrixXd::Identity(n, n), K, MatrixXd::Zero(m, n)); break;
    case Channel::e:
      if (p.C_b.cols() != n)
        throw std::invalid_argument(fmt::format("hinf_weighted_channel: C_b has {} columns, A has {}", p.C_b.cols(), n));
      G = make_state_space(Abc, MatrixXd::Identity(n, n), p.C_b, MatrixXd::Zero(p.C_b.rows(), n));
      break;
  }
  const StateSpace w = transfer_function(it->second.num, it->second.den);
  return series(G, diagonal(std::vector<StateSpace>(static_cast<std::size_t>(G.outputs()), w)));
}

std::vector<double> hinf_default_grid() {
  std::vector<double> w = {0.0};
  for (int k = -12; k <= 15; ++k) w.push_back(std::pow(10.0, k / 6.0));
  return w;
}

double hinf_grid_objective(const HinfProblem& p, const MatrixXd& K, const std::vector<double>& omega) {
  for (const auto& [name, w] : p.weights) {
    (void)w;
    channel_of(name);
  }
  if (K.rows() != p.B.cols() || K.cols() != p.A.rows() || p.B.rows() != p.A.rows())
    throw std::invalid_argument(fmt::format("hinf_grid_objective: K is {}x{}, need {}x{}", K.rows(), K.cols(),
                                            p.B.cols(), p.A.rows()));
  for (double w : omega)
    if (!(w >= 0.0)) throw std::invalid_argument(fmt::format("hinf_grid_objective: frequency {} (need w >= 0)", w));
  GridEvaluator ev(p, terms_of(p));
  ev.set_grid(omega);
  if (!ev.evaluate(K)) throw std::domain_error("hinf_grid_objective: a grid frequency is a closed-loop pole");
  return ev.grid_objective();
}

HinfSynthesis hinf_synthesis(const HinfProblem& p, const HinfOptions& options) {
  check_problem(p);
  const Index n = p.A.rows(), m = p.B.cols();
  for (const auto& K : options.extra_starts)
    if (K.rows() != m || K.cols() != n || !K.allFinite())
      throw std::invalid_argument(
          fmt::format("hinf_synthesis: extra start is {}x{} (need finite {}x{})", K.rows(), K.cols(), m, n));
  const double alpha_min = hinf_alpha_min(p.margins);
  const double abscissa_max = p.spectral_abscissa_max.value_or(kDefaultAbscissa);

  // Starts (see the header): LQR with unit weights, faster, slower, perturbed.
  std::vector<std::pair<std::string, MatrixXd>> starts;
  const MatrixXd I_n = MatrixXd::Identity(n, n), I_m = MatrixXd::Identity(m, m);
  const MatrixXd K_lqr = lqr(p.A, p.B, I_n, I_m).K;
  starts.emplace_back("lqr", K_lqr);
  starts.emplace_back("lqr R=0.1", lqr(p.A, p.B, I_n, 0.1 * I_m).K);
  starts.emplace_back("lqr R=10", lqr(p.A, p.B, I_n, 10.0 * I_m).K);
  std::mt19937 rng(5489u);
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd K_pert = K_lqr;
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < m; ++i) K_pert(i, j) *= 1.0 + 0.2 * normal(rng);
  starts.emplace_back("lqr perturbed", K_pert);
  for (std::size_t i = 0; i < options.extra_starts.size(); ++i)
    starts.emplace_back(fmt::format("extra {}", i), options.extra_starts[i]);

  HinfSynthesis out;
  out.alpha_min = alpha_min;
  std::vector<Certified> candidates;
  GridEvaluator ev(p, terms_of(p));
  for (std::size_t si = 0; si < starts.size(); ++si) {
    HinfStart st;
    st.name = starts[si].first;
    Certified c0 = certify(p, starts[si].second, abscissa_max, options.norm_rel_tol);
    c0.start = static_cast<int>(si);
    st.initial_norm = c0.lower;
    st.initial_feasible = c0.feasible;
    candidates.push_back(c0);
    std::vector<double> grid = hinf_default_grid();
    MatrixXd K = starts[si].second;
    Certified last = c0;
    for (int r = 0; r < options.rounds; ++r) {
      ev.set_grid(grid);
      ev.evaluate(K, /*refresh_scalings=*/true);
      K = cobyla(ev, K, alpha_min * (1.0 + options.alpha_safety), abscissa_max, options.max_evaluations,
                 &st.evaluations);
      last = certify(p, K, abscissa_max, options.norm_rel_tol);
      last.start = static_cast<int>(si);
      candidates.push_back(last);
      // The certified peaks join the grid; stop once the grid sees them and the gain is feasible.
      const double grid_f = ev.evaluate(K) ? ev.grid_objective() : kInf;
      bool added = add_frequency(grid, last.multiloop.omega);
      for (const auto& [name, h] : last.norms) added = add_frequency(grid, h.omega) || added;
      if (last.feasible && (!added || last.lower <= grid_f * (1.0 + 1e-3))) break;
    }
    st.final_norm = last.lower;
    st.feasible = last.feasible;
    st.multiloop = last.multiloop;
    st.spectral_abscissa = last.abscissa;
    out.evaluations += st.evaluations;
    out.starts.push_back(st);
  }

  const Certified* best = nullptr;
  for (const auto& c : candidates)
    if (c.feasible && (!best || c.lower < best->lower)) best = &c;
  out.feasible = best != nullptr;
  if (!best) {
    // The least violating: among the stable candidates, those within the abscissa bound first,
    // then the largest certified margin.
    auto rank = [abscissa_max](const Certified& c) {
      return std::make_tuple(c.stable, c.abscissa <= abscissa_max, c.multiloop.alpha);
    };
    for (const auto& c : candidates)
      if (!best || rank(c) > rank(*best)) best = &c;
    double best_abscissa = kInf;
    for (const auto& c : candidates) best_abscissa = std::min(best_abscissa, c.abscissa);
    std::string unmet;
    if (best->multiloop.gain_db < p.margins.gain_db || best->multiloop.phase_deg < p.margins.phase_deg)
      unmet = fmt::format("multiloop disk margin >= {} dB / {} deg (best reached +-{:.2f} dB / {:.1f} deg, "
                          "alpha {:.4f} < {:.4f})",
                          p.margins.gain_db, p.margins.phase_deg, best->multiloop.gain_db, best->multiloop.phase_deg,
                          best->multiloop.alpha, alpha_min);
    if (best->abscissa > abscissa_max)
      unmet += fmt::format("{}spectral abscissa <= {} (the best-margin gain has {:.4g}, the most stable start or "
                           "round {:.4g})",
                           unmet.empty() ? "" : "; ", abscissa_max, best->abscissa, best_abscissa);
    out.why = fmt::format("hinf_synthesis: no start met the constraints: {}; {} starts, {} evaluations", unmet,
                          starts.size(), out.evaluations);
  }
  out.K = best->K;
  out.norm_lower = best->lower;
  out.norm_upper = best->upper;
  out.worst_weight = best->worst;
  out.weighted_norms = best->norms;
  out.multiloop = best->multiloop;
  out.spectral_abscissa = best->abscissa;
  out.start = best->start;
  out.start_name = starts[static_cast<std::size_t>(best->start)].first;
  return out;
}

HinfProblem hinf_problem(const Spec& spec) {
  if (spec.inner_loop.method != InnerLoopMethod::hinf)
    throw std::invalid_argument(fmt::format("hinf_problem: {}: inner_loop.method is not hinf", spec.file));
  HinfProblem p;
  p.A = spec.hover_model.A;
  p.B = spec.hover_model.B;
  p.C_b = output_matrix(spec.hover_model);
  p.weights = spec.inner_loop.weights;
  p.margins.gain_db = std::max(spec.inner_loop.margins.gain_db, spec.requirements.disk_margin.gain_db);
  p.margins.phase_deg = std::max(spec.inner_loop.margins.phase_deg, spec.requirements.disk_margin.phase_deg);
  p.spectral_abscissa_max = spec.requirements.spectral_abscissa_max;
  return p;
}

HinfSynthesis hinf_synthesis(const Spec& spec) {
  static std::mutex mutex;
  static std::map<std::string, HinfSynthesis> cache;
  const HinfProblem p = hinf_problem(spec);
  const std::string key = key_of(p);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  // Synthesised outside the lock; two threads asking at once both compute the same result.
  HinfSynthesis r = hinf_synthesis(p);
  const std::lock_guard<std::mutex> lock(mutex);
  return cache.emplace(key, std::move(r)).first->second;
}

}  // namespace amcgen
