#include "amcgen/synthesis/impedance_tune.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

// Ipopt's headers have unused parameters; they are not ours to fix.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include "IpIpoptApplication.hpp"
#include "IpTNLP.hpp"
#include "amcgen/numerics/constants.h"
#include "amcgen/numerics/require.h"
#pragma GCC diagnostic pop

namespace amcgen {
namespace {



const char* kAxisName[3] = {"x", "y", "z"};

// ---------------------------------------------------------------------------------------------
// The per-axis NLP. Variables x = (ln k_p, ln k_d, ln sigma); every constraint g_i(x) >= 0 and
// scaled to O(1). See tune_impedance's doc comment for the formulation.

struct AxisLimits {
  double F_lim = 0.0;         // min(F_max, F_tau)
  double zeta_min = 0.0;
  double zeta_max = 0.0;      // <= 0: absent
  double sigma_min = 1e-8;    // 4 / settling_time_max, or a positivity floor
  double kp_lo = 1e-3, kp_hi = 1e8;
  double kd_lo = 1e-4, kd_hi = 1e6;
  double rho_max = kDefaultRhoMax;
};

enum Con {
  kDecayA, kDecayB, kForce, kZetaC, kJf1, kJf2, kJf3, kJf4, kJc1, kJc2, kJc3, kZetaF, kNumCon
};

// phase1 = true is the elastic feasibility problem: a fourth variable t, minimise t subject to
// g_i(x) + t >= 0 for every i, t >= -kPhase1Floor. Always feasible, so Ipopt converges normally
// where the plain problem would wander in its restoration phase; t* > 0 proves (locally) that no
// gains meet every limit and gives the minimax least-violating point; t* <= 0 gives a point with
// margin -t* from which the plain problem starts.
constexpr double kPhase1Floor = 0.05;

class AxisNlp : public Ipopt::TNLP {
 public:
  AxisNlp(const ContactAxis& axis, const AxisLimits& lim, const double start[4], bool phase1)
      : ax_(axis), lim_(lim), m_(lim.zeta_max > 0.0 ? kNumCon : kNumCon - 1), n_(phase1 ? 4 : 3) {
    std::copy(start, start + n_, x0_);
    std::copy(start, start + n_, x_);
  }

  /// Diagnosis mode (plain problem only): maximise g_i with g_i itself unconstrained, i.e. the
  /// best value of limit i that the other limits allow.
  void best_of(int i) { best_of_ = i; }

  void constraints(const double* x, double* g) const {
    const double kp = std::exp(x[0]), kd = std::exp(x[1]), s = std::exp(x[2]), m = ax_.m_e;
    const double r = lim_.rho_max;
    g[kDecayA] = 1.0 - 2.0 * m * s / kd;
    g[kDecayB] = 1.0 - s * kd / kp + m * s * s / kp;
    const ContactPeak pk = contact_peak_force(m, kp, kd, ax_.k_wall, ax_.c_wall, ax_.v0, ax_.delta);
    g[kForce] = 1.0 - pk.F_peak / lim_.F_lim;
    g[kZetaC] = std::log(damping_ratio(m, kp + ax_.k_wall, kd + ax_.c_wall) / lim_.zeta_min);
    double tr, det;
    sampled_pd_trace_det(ax_.Ad_free, ax_.Bd_free, kp, kd, tr, det);
    g[kJf1] = 1.0 - det;                   // |z|^2 <= 1 for a complex pair
    g[kJf2] = 1.0 - tr + det;              // P(1) >= 0: no real pole beyond +1
    g[kJf3] = 1.0 + tr / r + det / (r * r);  // P(-r) >= 0 and
    g[kJf4] = 1.0 + tr / (2.0 * r);          // mean pole >= -r: every pole has Re z >= -r
    sampled_pd_trace_det(ax_.Ad_contact, ax_.Bd_contact, kp, kd, tr, det);
    g[kJc1] = 1.0 - det / (r * r);
    g[kJc2] = 1.0 - tr / r + det / (r * r);
    g[kJc3] = 1.0 + tr / r + det / (r * r);
    if (m_ == kNumCon) g[kZetaF] = std::log(lim_.zeta_max / damping_ratio(m, kp, kd));
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g,
                    Ipopt::Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = n_;
    m = m_;
    nnz_jac_g = n_ * m_;
    nnz_h_lag = 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                       Ipopt::Number* g_l, Ipopt::Number* g_u) override {
    x_l[0] = std::log(lim_.kp_lo);
    x_u[0] = std::log(lim_.kp_hi);
    x_l[1] = std::log(lim_.kd_lo);
    x_u[1] = std::log(lim_.kd_hi);
    x_l[2] = std::log(lim_.sigma_min);
    x_u[2] = std::log(1e6);
    if (n_ == 4) {
      x_l[3] = -kPhase1Floor;
      x_u[3] = 1e6;
    }
    for (Ipopt::Index i = 0; i < m; ++i) {
      g_l[i] = i == best_of_ ? -2e19 : 0.0;  // +-2e19: Ipopt's "no bound"
      g_u[i] = 2e19;
    }
    return true;
  }

  bool get_starting_point(Ipopt::Index, bool, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    std::copy(x0_, x0_ + n_, x);
    return true;
  }

  double best_of_value(const double* x) const {
    double g[kNumCon];
    constraints(x, g);
    return g[best_of_];
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    // phase 1: t; diagnosis: -g_i; else minimise ln t_s = ln 4 - ln sigma
    f = n_ == 4 ? x[3] : (best_of_ >= 0 ? -best_of_value(x) : -x[2]);
    return true;
  }

  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    std::fill(grad, grad + n_, 0.0);
    if (best_of_ >= 0) {
      constexpr double h = 6e-6;  // as in eval_jac_g
      double xp[3];
      for (int j = 0; j < 3; ++j) {
        std::copy(x, x + 3, xp);
        xp[j] = x[j] + h;
        const double gp = best_of_value(xp);
        xp[j] = x[j] - h;
        grad[j] = -(gp - best_of_value(xp)) / (2.0 * h);
      }
      return true;
    }
    grad[n_ == 4 ? 3 : 2] = n_ == 4 ? 1.0 : -1.0;
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m,
              Ipopt::Number* g) override {
    constraints(x, g);
    if (n_ == 4)
      for (Ipopt::Index i = 0; i < m; ++i) g[i] += x[3];
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Index,
                  Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override {
    const int n = n_;
    if (values == nullptr) {
      for (Ipopt::Index i = 0; i < m; ++i)
        for (Ipopt::Index j = 0; j < n; ++j) {
          iRow[n * i + j] = i;
          jCol[n * i + j] = j;
        }
      return true;
    }
    // Central differences in the log variables: truncation h^2/6 |g'''| plus rounding eps/h,
    // balanced at h = eps^(1/3) ~ 6e-6, ~1e-11 on these O(1) constraints.
    constexpr double h = 6e-6;
    double xp[3], gp[kNumCon], gm[kNumCon];
    for (int j = 0; j < 3; ++j) {
      std::copy(x, x + 3, xp);
      xp[j] = x[j] + h;
      constraints(xp, gp);
      xp[j] = x[j] - h;
      constraints(xp, gm);
      for (Ipopt::Index i = 0; i < m; ++i) values[n * i + j] = (gp[i] - gm[i]) / (2.0 * h);
    }
    if (n == 4)
      for (Ipopt::Index i = 0; i < m; ++i) values[n * i + 3] = 1.0;
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    std::copy(x, x + n_, x_);
  }

  const double* solution() const { return x_; }

 private:
  const ContactAxis& ax_;
  AxisLimits lim_;
  int m_, n_;
  int best_of_ = -1;
  double x0_[4], x_[4];
};

// Relative tolerance of the feasibility re-check: Ipopt is run with constr_viol_tol = 1e-10 on
// O(1) scaled constraints and finite-difference Jacobians good to ~1e-11, so a converged point
// can exceed a limit by ~1e-10 relative; 1e-8 leaves two orders of margin.
constexpr double kFeasTol = 1e-8;

struct Check {
  std::vector<std::string> violated, active;
  double worst = 0.0;  // largest relative violation
};

struct FullLimits {
  double F_max, zeta_min, v0;
  std::optional<double> zeta_max, ts_max, kp_max, kd_max;
  double rho_max;
};

Check check_figures(const ImpedanceFigures& f, double k_p, double k_d, const FullLimits& L) {
  Check c;
  constexpr double kActive = 1e-6;
  // upper-limit check of value against limit; records violation or tightness
  auto upper = [&](double value, double limit, const std::string& what) {
    const double rel = (value - limit) / std::max(std::abs(limit), 1e-300);
    if (rel > kFeasTol) {
      c.violated.push_back(fmt::format("{} {:.6g} > {:.6g}", what, value, limit));
      c.worst = std::max(c.worst, rel);
    } else if (rel > -kActive) {
      c.active.push_back(fmt::format("{} = {:.6g}", what, limit));
    }
  };
  auto lower = [&](double value, double limit, const std::string& what) {
    const double rel = (limit - value) / std::max(std::abs(limit), 1e-300);
    if (rel > kFeasTol) {
      c.violated.push_back(fmt::format("{} {:.6g} < {:.6g}", what, value, limit));
      c.worst = std::max(c.worst, rel);
    } else if (rel > -kActive) {
      c.active.push_back(fmt::format("{} = {:.6g}", what, limit));
    }
  };
  upper(f.F_peak_N, L.F_max, "F_peak (N)");
  upper(f.tau_ratio, 1.0,
        fmt::format("tau_peak/tau_max (joint {}, tau_peak {:.4g} N m)", f.tau_joint + 1,
                    f.tau_peak_Nm));
  lower(f.zeta_contact, L.zeta_min, "zeta_contact");
  if (L.zeta_max) upper(f.zeta_free, *L.zeta_max, "zeta_free");
  if (L.ts_max) upper(f.settling_time_s, *L.ts_max, "settling_time (s)");
  if (L.kp_max) upper(k_p, *L.kp_max, "k_p (N/m)");
  if (L.kd_max) upper(k_d, *L.kd_max, "k_d (N s/m)");
  // rho_free < 1 strictly; its slow pole e^{-sigma T} is the settling time's business.
  upper(f.rho_free, 1.0 - 1e-12, "rho_free");
  upper(f.nyquist_free, L.rho_max, "-min Re z_free");
  upper(f.rho_contact, L.rho_max, "rho_contact");
  return c;
}

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}


// ---------------------------------------------------------------------------------------------
// The tuning driver (tune_impedance's doc comment), one step per function.

// The limits with the kDefault* values filled in; throws std::invalid_argument on a
// non-positive or non-finite limit or option.
FullLimits full_limits(const ImpedanceTune& limits, const ImpedanceTuneOptions& options) {
  const char* who = "tune_impedance";
  auto positive = [&](const std::optional<double>& v, const char* name) {
    if (v) require(std::isfinite(*v) && *v > 0.0, who, name, *v);
  };
  positive(limits.F_max, "F_max must be positive and finite");
  positive(limits.zeta_min, "zeta_min must be positive and finite");
  positive(limits.zeta_max, "zeta_max must be positive and finite");
  positive(limits.approach_speed, "approach_speed must be positive and finite");
  positive(limits.settling_time_max, "settling_time_max must be positive and finite");
  positive(limits.K_P_max, "K_P_max must be positive and finite");
  positive(limits.K_D_max, "K_D_max must be positive and finite");
  require(std::isfinite(options.rho_max) && options.rho_max > 0.0 && options.rho_max <= 1.0, who,
          "rho_max must be in (0, 1]", options.rho_max);
  require(options.max_iter > 0, who, "max_iter must be positive", options.max_iter);
  return FullLimits{limits.F_max.value_or(kDefaultFMax), limits.zeta_min.value_or(kDefaultZetaMin),
                    limits.approach_speed.value_or(kDefaultApproachSpeed), limits.zeta_max,
                    limits.settling_time_max, limits.K_P_max, limits.K_D_max, options.rho_max};
}

// One Ipopt application for every solve: limited-memory Hessian, tolerances below the re-check's
// kFeasTol, bounds honoured exactly (K_P_max, K_D_max). Throws std::runtime_error if Ipopt fails
// to initialise.
Ipopt::SmartPtr<Ipopt::IpoptApplication> make_ipopt(const ImpedanceTuneOptions& options) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetNumericValue("tol", 1e-10);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-10);
  app->Options()->SetNumericValue("acceptable_tol", 1e-8);
  app->Options()->SetNumericValue("acceptable_constr_viol_tol", 1e-10);
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);  // K_P_max, K_D_max exactly
  app->Options()->SetIntegerValue("max_iter", options.max_iter);
  if (app->Initialize() != Ipopt::Solve_Succeeded)
    throw std::runtime_error("tune_impedance: Ipopt failed to initialise");
  return app;
}

// The NLP's limits on one axis: F_peak <= min(F_max, F_tau) (the servos' torque as a force
// limit), the optional limits as bounds on the variables.
AxisLimits axis_limits(const ContactAxis& ax, const FullLimits& L, const ImpedanceTuneOptions& options) {
  AxisLimits al;
  al.F_lim = std::min(L.F_max, ax.F_tau);
  al.zeta_min = L.zeta_min;
  al.zeta_max = L.zeta_max.value_or(0.0);
  if (L.ts_max) al.sigma_min = 4.0 / *L.ts_max;
  if (L.kp_max) al.kp_hi = *L.kp_max;
  if (L.kd_max) al.kd_hi = *L.kd_max;
  al.kp_lo = std::min(al.kp_lo, 0.5 * al.kp_hi);
  al.kd_lo = std::min(al.kd_lo, 0.5 * al.kd_hi);
  al.rho_max = options.rho_max;
  return al;
}

using Gains = std::array<double, 2>;  // (k_p, k_d)

// Starts: the given gains, then two heuristics at the stiff and the soft end: a static
// force of half the limit, critically damped in contact; a soft spring with zeta_c ~ 0.8.
std::vector<Gains> start_gains(const ContactAxis& ax, const AxisLimits& al, const std::optional<ImpedanceGains>& start,
                               int axis_i, double delta) {
  const double m = ax.m_e;
  std::vector<Gains> starts;
  if (start && start->K_P(axis_i, axis_i) > 0.0 && start->K_D(axis_i, axis_i) > 0.0)
    starts.push_back({start->K_P(axis_i, axis_i), start->K_D(axis_i, axis_i)});
  const double kp_half = 0.5 * al.F_lim / std::max(delta, 1e-6);
  starts.push_back({kp_half, 2.0 * std::sqrt((kp_half + ax.k_wall) * m)});
  starts.push_back({10.0, 1.6 * std::sqrt(ax.k_wall * m)});
  return starts;
}

// x0 = (ln k_p, ln k_d, ln sigma, t) for gains (kp_s, kd_s) clamped to the bounds: sigma half the
// slow decay rate, t strictly inside g + t >= 0 (phase 1).
void start_point(const ContactAxis& ax, const AxisLimits& al, double kp_s, double kd_s, double* x0) {
  const double kp0 = std::clamp(kp_s, al.kp_lo, al.kp_hi), kd0 = std::clamp(kd_s, al.kd_lo, al.kd_hi);
  const double sig0 = std::clamp(0.5 * slow_decay_rate(ax.m_e, kp0, kd0), al.sigma_min, 1e6);
  x0[0] = std::log(kp0);
  x0[1] = std::log(kd0);
  x0[2] = std::log(sig0);
  double g[kNumCon];
  AxisNlp(ax, al, x0, false).constraints(x0, g);
  x0[3] = std::max(-*std::min_element(g, g + (al.zeta_max > 0.0 ? kNumCon : kNumCon - 1)),
                   -kPhase1Floor) + 1.0;  // strictly inside g + t >= 0
}

bool converged(Ipopt::ApplicationReturnStatus st) {
  return st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
}

struct Phase1 {
  Ipopt::SmartPtr<AxisNlp> nlp;  // the converged run of least t
  double t = kInf;               // its t (kInf: none converged)
  bool converged = false;
};

// Phase 1, from each start in turn until one reaches t <= 0 (phase 1 is nonconvex too, so
// one start proving t* > 0 is not enough). An infeasible axis is settled here (plain Ipopt
// would spend its iterations in restoration); a feasible one gains a start with margin, which
// is appended to starts (an infeasible one's least-violating point replaces them).
Phase1 phase1(Ipopt::IpoptApplication& app, const ContactAxis& ax, const AxisLimits& al, std::vector<Gains>& starts) {
  Phase1 p1;
  for (const auto& s : starts) {
    double x1[4];
    start_point(ax, al, s[0], s[1], x1);
    Ipopt::SmartPtr<AxisNlp> p = new AxisNlp(ax, al, x1, true);
    const Ipopt::ApplicationReturnStatus st1 = app.OptimizeTNLP(p);
    if (converged(st1) && p->solution()[3] < p1.t) {
      p1.nlp = p;
      p1.t = p->solution()[3];
      p1.converged = true;
    }
    if (p1.t <= 0.0) break;
  }
  if (p1.converged && p1.t <= 0.0)
    starts.push_back({std::exp(p1.nlp->solution()[0]), std::exp(p1.nlp->solution()[1])});
  else if (p1.converged)
    starts.assign(1, {std::exp(p1.nlp->solution()[0]), std::exp(p1.nlp->solution()[1])});
  return p1;
}

// The chosen point of one axis.
struct AxisBest {
  bool have_ok = false;  // meets every limit and Ipopt converged there
  double kp = 0.0, kd = 0.0;
  int status = 0;  // Ipopt status at the point
  Check check;
};

// The plain problem from every start (or, if phase 1 proved the axis infeasible, phase 1's
// point as it stands): the fastest-settling feasible converged point, else the least violating.
AxisBest best_point(Ipopt::IpoptApplication& app, const ContactAxis& ax, const AxisLimits& al, const FullLimits& L,
                    const std::vector<Gains>& starts, const Phase1& p1) {
  AxisBest best;
  double best_sigma = -1.0, best_viol = kInf;
  for (const auto& s : starts) {
    double x0[4];
    start_point(ax, al, s[0], s[1], x0);
    Ipopt::SmartPtr<AxisNlp> nlp = new AxisNlp(ax, al, x0, false);
    // Phase 1 said infeasible: its point is the answer, evaluated as it stands.
    const bool solve = !(p1.converged && p1.t > 0.0);
    const Ipopt::ApplicationReturnStatus st = solve ? app.OptimizeTNLP(nlp) : Ipopt::Infeasible_Problem_Detected;
    const double* xs = solve ? nlp->solution() : p1.nlp->solution();
    const double kp = std::exp(xs[0]), kd = std::exp(xs[1]);
    if (!std::isfinite(kp) || !std::isfinite(kd) || kp <= 0.0 || kd <= 0.0) continue;
    const ImpedanceFigures f = impedance_figures(ax, kp, kd);
    const Check c = check_figures(f, kp, kd, L);
    // A point that meets every limit counts only when Ipopt also converged there (statuses 0, 1):
    // Ipopt may stop "infeasible" within kFeasTol of the same optimum, from outside.
    const bool ok = c.violated.empty() && converged(st);
    if (ok && (!best.have_ok || f.decay_rate > best_sigma)) {
      best_sigma = f.decay_rate;
      best = {true, kp, kd, static_cast<int>(st), c};
    } else if (!best.have_ok && c.worst < best_viol) {
      best_viol = c.worst;
      best = {false, kp, kd, static_cast<int>(st), c};
    }
  }
  if (best.kp <= 0.0) throw std::runtime_error("tune_impedance: Ipopt returned no finite point");
  return best;
}

// Which limit is to blame on an infeasible axis: each violated user limit relaxed alone, the best
// value the other limits allow (one more Ipopt solve each, from start s), as sentences.
std::vector<std::string> blame(Ipopt::IpoptApplication& app, const ContactAxis& ax, const AxisLimits& al,
                               const FullLimits& L, const Gains& s, const ImpedanceFigures& fb) {
  std::vector<std::string> alone;
  double x0[4];
  start_point(ax, al, s[0], s[1], x0);
  auto relaxed = [&](int con, const AxisLimits& lim_i) -> std::optional<ImpedanceFigures> {
    Ipopt::SmartPtr<AxisNlp> d = new AxisNlp(ax, lim_i, x0, false);
    if (con >= 0) d->best_of(con);
    if (!converged(app.OptimizeTNLP(d))) return {};
    return impedance_figures(ax, std::exp(d->solution()[0]), std::exp(d->solution()[1]));
  };
  if (fb.F_peak_N > al.F_lim * (1 + kFeasTol)) {
    const auto f = relaxed(kForce, al);
    alone.push_back(f ? fmt::format("the other limits allow F_peak >= {:.4g} N (limit {:.4g} N{})",
                                    f->F_peak_N, al.F_lim, al.F_lim < L.F_max ? ", from tau_max" : "")
                      : "the other limits conflict even without F_max");
  }
  if (fb.zeta_contact < L.zeta_min * (1 - kFeasTol)) {
    const auto f = relaxed(kZetaC, al);
    alone.push_back(f ? fmt::format("the other limits allow zeta_contact <= {:.4g} (limit {:.4g})",
                                    f->zeta_contact, L.zeta_min)
                      : "the other limits conflict even without zeta_min");
  }
  if (L.zeta_max && fb.zeta_free > *L.zeta_max * (1 + kFeasTol)) {
    const auto f = relaxed(kZetaF, al);
    alone.push_back(f ? fmt::format("the other limits allow zeta_free >= {:.4g} (limit {:.4g})",
                                    f->zeta_free, *L.zeta_max)
                      : "the other limits conflict even without zeta_max");
  }
  if (L.ts_max && fb.settling_time_s > *L.ts_max * (1 + kFeasTol)) {
    AxisLimits no_ts = al;
    no_ts.sigma_min = AxisLimits{}.sigma_min;
    const auto f = relaxed(-1, no_ts);
    alone.push_back(f ? fmt::format("the other limits allow settling >= {:.4g} s (limit {:.4g} s)",
                                    f->settling_time_s, *L.ts_max)
                      : "the other limits conflict even without settling_time_max");
  }
  return alone;
}

// Tunes body axis axis_i into res (gains, figures, Ipopt status, active limits). Returns why the
// axis is infeasible ("" when feasible) and clears res.feasible then.
std::string tune_axis(Ipopt::IpoptApplication& app, const ContactAxis& ax, int axis_i, const FullLimits& L,
                      const std::optional<ImpedanceGains>& start, const ImpedanceTuneOptions& options,
                      ImpedanceTuneResult& res) {
  const AxisLimits al = axis_limits(ax, L, options);
  if (!(ax.F_tau > 0.0)) {
    // The servos cannot even hold the arm against gravity at this pose.
    res.feasible = false;
    res.axis_status[axis_i] = Ipopt::Infeasible_Problem_Detected;
    res.K_P(axis_i, axis_i) = start ? start->K_P(axis_i, axis_i) : 1.0;
    res.K_D(axis_i, axis_i) = start ? start->K_D(axis_i, axis_i) : 1.0;
    res.axis_figures[axis_i] = impedance_figures(ax, res.K_P(axis_i, axis_i), res.K_D(axis_i, axis_i));
    return fmt::format("axis {}: gravity torque alone exceeds tau_max at the contact pose (F_tau = {:.4g} N)",
                       kAxisName[axis_i], ax.F_tau);
  }
  std::vector<Gains> starts = start_gains(ax, al, start, axis_i, options.delta);
  const Phase1 p1 = phase1(app, ax, al, starts);
  const AxisBest best = best_point(app, ax, al, L, starts, p1);
  res.K_P(axis_i, axis_i) = best.kp;
  res.K_D(axis_i, axis_i) = best.kd;
  res.axis_figures[axis_i] = impedance_figures(ax, best.kp, best.kd);
  res.axis_status[axis_i] = best.status;
  res.active[axis_i] = join(best.check.active, ", ");
  if (best.have_ok || best.check.violated.empty()) return "";
  res.feasible = false;
  const std::vector<std::string> alone = blame(app, ax, al, L, starts.front(), res.axis_figures[axis_i]);
  return fmt::format("axis {} (m_e {:.4g} kg): no gains meet every limit; at the least "
                     "violating point k_p {:.4g} N/m, k_d {:.4g} N s/m: {}{}{}{}{}",
                     kAxisName[axis_i], ax.m_e, best.kp, best.kd, join(best.check.violated, ", "),
                     best.check.active.empty() ? "" : "; tight: ", join(best.check.active, ", "),
                     alone.empty() ? "" : "; ", join(alone, "; "));
}

// Field-wise worst case over the axes (ImpedanceTuneResult::figures).
ImpedanceFigures worst_case(const std::array<ImpedanceFigures, 3>& axis_figures) {
  ImpedanceFigures w = axis_figures[0];
  for (int i = 1; i < 3; ++i) {
    const ImpedanceFigures& f = axis_figures[i];
    w.m_e = std::min(w.m_e, f.m_e);
    w.omega_n = std::min(w.omega_n, f.omega_n);
    w.zeta_free = std::min(w.zeta_free, f.zeta_free);
    w.decay_rate = std::min(w.decay_rate, f.decay_rate);
    w.settling_time_s = std::max(w.settling_time_s, f.settling_time_s);
    if (f.F_peak_N > w.F_peak_N) {
      w.F_peak_N = f.F_peak_N;
      w.t_peak_s = f.t_peak_s;
    }
    w.F_static_N = std::max(w.F_static_N, f.F_static_N);
    w.zeta_contact = std::min(w.zeta_contact, f.zeta_contact);
    if (f.tau_ratio > w.tau_ratio) {
      w.tau_ratio = f.tau_ratio;
      w.tau_peak_Nm = f.tau_peak_Nm;
      w.tau_joint = f.tau_joint;
    }
    w.rho_free = std::max(w.rho_free, f.rho_free);
    w.nyquist_free = std::max(w.nyquist_free, f.nyquist_free);
    w.rho_contact = std::max(w.rho_contact, f.rho_contact);
  }
  return w;
}

}  // namespace

ImpedanceTuneResult tune_impedance(const ArmModel& arm, const Eigen::VectorXd& q_contact,
                                   const ImpedanceTune& limits, double k_wall, double c_wall,
                                   double rate_hz, double gravity,
                                   const std::optional<ImpedanceGains>& start,
                                   const ImpedanceTuneOptions& options) {
  const FullLimits L = full_limits(limits, options);
  ImpedanceTuneResult res;
  res.F_max = L.F_max;
  res.zeta_min = L.zeta_min;
  res.v0 = L.v0;
  res.feasible = true;
  const Ipopt::SmartPtr<Ipopt::IpoptApplication> app = make_ipopt(options);
  std::vector<std::string> why;
  for (int axis_i = 0; axis_i < 3; ++axis_i) {
    const ContactAxis ax = contact_axis(arm, q_contact, Eigen::Vector3d::Unit(axis_i), k_wall, c_wall,
                                        L.v0, options.delta, rate_hz, gravity);
    const std::string axis_why = tune_axis(*app, ax, axis_i, L, start, options, res);
    if (!axis_why.empty()) why.push_back(axis_why);
  }
  res.why = join(why, "\n");
  res.ipopt_status = 0;
  for (int s : res.axis_status)
    if (s != 0 && res.ipopt_status == 0) res.ipopt_status = s;
  res.figures = worst_case(res.axis_figures);
  return res;
}

ImpedanceTuneResult tune_impedance(const Spec& spec, const Eigen::VectorXd& q_contact,
                                   const ImpedanceTuneOptions& options) {
  std::optional<ImpedanceGains> start;
  if (spec.impedance.has_gains) start = ImpedanceGains{spec.impedance.K_P, spec.impedance.K_D};
  return tune_impedance(spec.arm, q_contact, spec.impedance.tune.value_or(ImpedanceTune{}),
                        spec.environment.k_wall, spec.environment.wall_damping,
                        spec.implementation.rate_hz, spec.frames.gravity, start, options);
}

}  // namespace amcgen
