#include "amcgen/synthesis/impedance_tune.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

// Ipopt's headers have unused parameters; they are not ours to fix.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#include "IpIpoptApplication.hpp"
#include "IpTNLP.hpp"
#pragma GCC diagnostic pop

#include "amcgen/model/arm_dynamics.h"
#include "amcgen/model/arm_kinematics.h"

namespace amcgen {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void require(bool ok, const char* who, const char* what, double value) {
  if (!ok) throw std::invalid_argument(fmt::format("{}: {} (got {})", who, what, value));
}

void check_msd(const char* who, double m, double k, double c) {
  require(std::isfinite(m) && m > 0.0, who, "mass must be positive and finite", m);
  require(std::isfinite(k) && k > 0.0, who, "stiffness must be positive and finite", k);
  require(std::isfinite(c) && c >= 0.0, who, "damping must be non-negative and finite", c);
}

// e^{-a t} C(t) and e^{-a t} S(t) of the header comment. For lambda < 0 both are written with
// e^{(b - a) t} (b < a, so no overflow) and expm1, which keeps sinh(b t)/b accurate as b -> 0.
struct DampedModes {
  double EC, ES;
};
DampedModes damped_modes(double a, double lambda, double t) {
  if (lambda > 0.0) {
    const double w = std::sqrt(lambda), ea = std::exp(-a * t);
    return {ea * std::cos(w * t), ea * std::sin(w * t) / w};
  }
  if (lambda < 0.0) {
    const double b = std::sqrt(-lambda), g = 0.5 * std::exp((b - a) * t);
    const double e2 = std::expm1(-2.0 * b * t);  // e^{-2 b t} - 1
    return {g * (2.0 + e2), -g * e2 / b};
  }
  const double ea = std::exp(-a * t);
  return {ea, t * ea};
}

// Positive times of z' = 0 for z' = e^{-a t} (z1 C + p S): at most the first two (underdamped:
// one maximum and one minimum, whichever comes first) or one (over-/critically damped).
int stationary_times(double lambda, double z1, double p, double t[2]) {
  if (lambda > 0.0) {
    if (z1 == 0.0 && p == 0.0) return 0;
    const double w = std::sqrt(lambda);
    // z1 cos u + (p / w) sin u = 0 with u = w t in [0, pi): the angle whose sine has z1's sign
    // flipped away; atan2 keeps it accurate as w -> 0 (no pi - pi cancellation).
    const double u1 = z1 > 0.0 ? std::atan2(z1 * w, -p) : (z1 < 0.0 ? std::atan2(-z1 * w, p) : 0.0);
    t[0] = u1 / w;
    t[1] = (u1 + M_PI) / w;
    return 2;
  }
  if (p == 0.0) return 0;
  if (lambda < 0.0) {
    const double b = std::sqrt(-lambda), r = -z1 * b / p;  // tanh(b t) = r
    if (r > 0.0 && r < 1.0) {
      t[0] = std::atanh(r) / b;
      return 1;
    }
    return 0;
  }
  const double tc = -z1 / p;
  if (tc > 0.0) {
    t[0] = tc;
    return 1;
  }
  return 0;
}

double spectral_radius_2x2(double tr, double det) {
  const double h = 0.5 * tr, disc = h * h - det;
  return disc >= 0.0 ? std::abs(h) + std::sqrt(disc) : std::sqrt(det);
}

double min_real_part_2x2(double tr, double det) {
  const double h = 0.5 * tr, disc = h * h - det;
  return disc >= 0.0 ? h - std::sqrt(disc) : h;
}

void closed_loop_tr_det(const Eigen::Matrix2d& Ad, const Eigen::Vector2d& Bd, double k_p,
                        double k_d, double& tr, double& det) {
  const double p00 = Ad(0, 0) - Bd(0) * k_p, p01 = Ad(0, 1) - Bd(0) * k_d;
  const double p10 = Ad(1, 0) - Bd(1) * k_p, p11 = Ad(1, 1) - Bd(1) * k_d;
  tr = p00 + p11;
  det = p00 * p11 - p01 * p10;
}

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
    closed_loop_tr_det(ax_.Ad_free, ax_.Bd_free, kp, kd, tr, det);
    g[kJf1] = 1.0 - det;                   // |z|^2 <= 1 for a complex pair
    g[kJf2] = 1.0 - tr + det;              // P(1) >= 0: no real pole beyond +1
    g[kJf3] = 1.0 + tr / r + det / (r * r);  // P(-r) >= 0 and
    g[kJf4] = 1.0 + tr / (2.0 * r);          // mean pole >= -r: every pole has Re z >= -r
    closed_loop_tr_det(ax_.Ad_contact, ax_.Bd_contact, kp, kd, tr, det);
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

}  // namespace

// ---------------------------------------------------------------------------------------------

double effective_mass(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::Vector3d& e) {
  const double n = e.norm();
  if (!std::isfinite(n) || n == 0.0)
    throw std::invalid_argument(fmt::format(
        "effective_mass: direction must be finite and non-zero (got [{}, {}, {}])", e(0), e(1), e(2)));
  const ArmKinematics kin = arm_kinematics(arm, q);
  Eigen::MatrixXd M = M_m(arm, q);
  for (int i = 0; i < arm.dof(); ++i) M(i, i) += arm.links[i].armature;
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success)
    throw std::domain_error(fmt::format(
        "effective_mass: M_m + armature is not positive definite at this pose (min diagonal {})",
        M.diagonal().minCoeff()));
  const Eigen::VectorXd JTe = kin.J_eb.transpose() * (e / n);
  const double inv_me = llt.matrixL().solve(JTe).squaredNorm();
  // J^T e below rounding of J itself: the arm cannot move along e at this pose.
  if (!(JTe.norm() > 16.0 * std::numeric_limits<double>::epsilon() * kin.J_eb.norm()) ||
      !(inv_me > 0.0))
    throw std::domain_error(fmt::format(
        "effective_mass: the arm cannot move along [{}, {}, {}] at this pose (|J^T e| = {:.3g})",
        e(0) / n, e(1) / n, e(2) / n, JTe.norm()));
  return 1.0 / inv_me;
}

double damping_ratio(double m, double k, double c) {
  check_msd("damping_ratio", m, k, c);
  return c / (2.0 * std::sqrt(k * m));
}

double slow_decay_rate(double m, double k, double c) {
  check_msd("slow_decay_rate", m, k, c);
  const double disc = c * c - 4.0 * k * m;
  if (disc <= 0.0) return c / (2.0 * m);
  return 2.0 * k / (c + std::sqrt(disc));  // = (c - sqrt(disc)) / (2 m) without cancellation
}

ContactPeak contact_peak_force(double m, double k_p, double k_d, double k_w, double c_w, double v0,
                               double delta) {
  const char* who = "contact_peak_force";
  require(std::isfinite(m) && m > 0.0, who, "m must be positive and finite", m);
  require(std::isfinite(k_p) && k_p > 0.0, who, "k_p must be positive and finite", k_p);
  require(std::isfinite(k_d) && k_d >= 0.0, who, "k_d must be non-negative and finite", k_d);
  require(std::isfinite(k_w) && k_w > 0.0, who, "k_wall must be positive and finite", k_w);
  require(std::isfinite(c_w) && c_w >= 0.0, who, "c_wall must be non-negative and finite", c_w);
  require(std::isfinite(v0) && v0 >= 0.0, who, "v0 must be non-negative and finite", v0);
  require(std::isfinite(delta) && delta >= 0.0, who, "delta must be non-negative and finite", delta);
  const double c = k_d + c_w, k = k_p + k_w;
  const double a = c / (2.0 * m), lambda = k / m - a * a;
  ContactPeak out;
  out.F_static = k_w * k_p * delta / k;
  // z = F - F_static obeys m z'' + c z' + k z = 0 (header comment).
  const double z0 = c_w * v0 - out.F_static;
  const double z1 = k_w * v0 + c_w * (k_p * delta - c * v0) / m;
  const double z2 = -(c * z1 + k * z0) / m;
  const double p = z2 + a * z1;
  double best = z0, t_best = 0.0;
  double ts[2];
  const int nt = stationary_times(lambda, z1, p, ts);
  for (int i = 0; i < nt; ++i) {
    const DampedModes d = damped_modes(a, lambda, ts[i]);
    const double z = z0 * d.EC + (z1 + a * z0) * d.ES;
    if (z > best) {
      best = z;
      t_best = ts[i];
    }
  }
  if (best < 0.0) {  // z rises towards its limit 0 without reaching it
    best = 0.0;
    t_best = kInf;
  }
  out.F_peak = out.F_static + best;
  out.t_peak = t_best;
  return out;
}

void zoh_mass_spring_damper(double m, double k_env, double c_env, double T, Eigen::Matrix2d& Ad,
                            Eigen::Vector2d& Bd) {
  const char* who = "zoh_mass_spring_damper";
  require(std::isfinite(m) && m > 0.0, who, "m must be positive and finite", m);
  require(std::isfinite(k_env) && k_env >= 0.0, who, "k_env must be non-negative and finite", k_env);
  require(std::isfinite(c_env) && c_env >= 0.0, who, "c_env must be non-negative and finite", c_env);
  require(std::isfinite(T) && T > 0.0, who, "T must be positive and finite", T);
  Eigen::Matrix3d Z = Eigen::Matrix3d::Zero();
  Z(0, 1) = T;
  Z(1, 0) = -k_env / m * T;
  Z(1, 1) = -c_env / m * T;
  Z(1, 2) = T / m;
  const Eigen::Matrix3d E = Z.exp();
  Ad = E.topLeftCorner<2, 2>();
  Bd = E.block<2, 1>(0, 2);
}

double sampled_pd_spectral_radius(const Eigen::Matrix2d& Ad, const Eigen::Vector2d& Bd, double k_p,
                                  double k_d) {
  double tr, det;
  closed_loop_tr_det(Ad, Bd, k_p, k_d, tr, det);
  return spectral_radius_2x2(tr, det);
}

ContactAxis contact_axis(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::Vector3d& normal_b,
                         double k_wall, double c_wall, double v0, double delta, double rate_hz,
                         double gravity) {
  const char* who = "contact_axis";
  require(std::isfinite(k_wall) && k_wall > 0.0, who, "k_wall must be positive and finite", k_wall);
  require(std::isfinite(c_wall) && c_wall >= 0.0, who, "c_wall must be non-negative and finite", c_wall);
  require(std::isfinite(v0) && v0 > 0.0, who, "approach speed must be positive and finite", v0);
  require(std::isfinite(delta) && delta >= 0.0, who, "delta must be non-negative and finite", delta);
  require(std::isfinite(rate_hz) && rate_hz > 0.0, who, "rate_hz must be positive and finite", rate_hz);
  require(std::isfinite(gravity) && gravity >= 0.0, who, "gravity must be non-negative and finite", gravity);
  ContactAxis ax;
  ax.m_e = effective_mass(arm, q, normal_b);  // validates q and normal_b
  ax.normal_b = normal_b.normalized();
  ax.JTe = arm_kinematics(arm, q).J_eb.transpose() * ax.normal_b;
  ax.g_tau = g_m(arm, q, Eigen::Vector3d(0.0, 0.0, gravity)).cwiseAbs();
  ax.tau_max.resize(arm.dof());
  ax.F_tau = kInf;
  for (int i = 0; i < arm.dof(); ++i) {
    ax.tau_max(i) = arm.links[i].tau_max;
    require(std::isfinite(ax.tau_max(i)) && ax.tau_max(i) > 0.0, who,
            "every link's tau_max must be positive and finite", ax.tau_max(i));
    const double headroom = ax.tau_max(i) - ax.g_tau(i), lever = std::abs(ax.JTe(i));
    ax.F_tau = std::min(ax.F_tau, lever > 0.0 ? headroom / lever : (headroom >= 0.0 ? kInf : -kInf));
  }
  ax.k_wall = k_wall;
  ax.c_wall = c_wall;
  ax.v0 = v0;
  ax.delta = delta;
  ax.T = 1.0 / rate_hz;
  zoh_mass_spring_damper(ax.m_e, 0.0, 0.0, ax.T, ax.Ad_free, ax.Bd_free);
  zoh_mass_spring_damper(ax.m_e, k_wall, c_wall, ax.T, ax.Ad_contact, ax.Bd_contact);
  return ax;
}

ImpedanceFigures impedance_figures(const ContactAxis& ax, double k_p, double k_d) {
  const char* who = "impedance_figures";
  require(std::isfinite(k_p) && k_p > 0.0, who, "k_p must be positive and finite", k_p);
  require(std::isfinite(k_d) && k_d > 0.0, who, "k_d must be positive and finite", k_d);
  ImpedanceFigures f;
  f.m_e = ax.m_e;
  f.omega_n = std::sqrt(k_p / ax.m_e);
  f.zeta_free = damping_ratio(ax.m_e, k_p, k_d);
  f.decay_rate = slow_decay_rate(ax.m_e, k_p, k_d);
  f.settling_time_s = 4.0 / f.decay_rate;
  const ContactPeak pk = contact_peak_force(ax.m_e, k_p, k_d, ax.k_wall, ax.c_wall, ax.v0, ax.delta);
  f.F_peak_N = pk.F_peak;
  f.t_peak_s = pk.t_peak;
  f.F_static_N = pk.F_static;
  f.zeta_contact = damping_ratio(ax.m_e, k_p + ax.k_wall, k_d + ax.c_wall);
  f.tau_ratio = -kInf;
  for (Eigen::Index i = 0; i < ax.JTe.size(); ++i) {
    const double tau = std::abs(ax.JTe(i)) * pk.F_peak + ax.g_tau(i);
    if (tau / ax.tau_max(i) > f.tau_ratio) {
      f.tau_ratio = tau / ax.tau_max(i);
      f.tau_peak_Nm = tau;
      f.tau_joint = static_cast<int>(i);
    }
  }
  double tr, det;
  closed_loop_tr_det(ax.Ad_free, ax.Bd_free, k_p, k_d, tr, det);
  f.rho_free = spectral_radius_2x2(tr, det);
  f.nyquist_free = -min_real_part_2x2(tr, det);
  closed_loop_tr_det(ax.Ad_contact, ax.Bd_contact, k_p, k_d, tr, det);
  f.rho_contact = spectral_radius_2x2(tr, det);
  return f;
}

ImpedanceFigures impedance_figures(const ArmModel& arm, const Eigen::VectorXd& q_contact,
                                   const Eigen::Vector3d& normal_b, double k_p, double k_d,
                                   double k_wall, double c_wall, double v0, double delta,
                                   double rate_hz, double gravity) {
  return impedance_figures(
      contact_axis(arm, q_contact, normal_b, k_wall, c_wall, v0, delta, rate_hz, gravity), k_p, k_d);
}

ImpedanceTuneResult tune_impedance(const ArmModel& arm, const Eigen::VectorXd& q_contact,
                                   const ImpedanceTune& limits, double k_wall, double c_wall,
                                   double rate_hz, double gravity,
                                   const std::optional<ImpedanceGains>& start,
                                   const ImpedanceTuneOptions& options) {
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

  FullLimits L{limits.F_max.value_or(kDefaultFMax), limits.zeta_min.value_or(kDefaultZetaMin),
               limits.approach_speed.value_or(kDefaultApproachSpeed), limits.zeta_max,
               limits.settling_time_max, limits.K_P_max, limits.K_D_max, options.rho_max};

  ImpedanceTuneResult res;
  res.F_max = L.F_max;
  res.zeta_min = L.zeta_min;
  res.v0 = L.v0;
  res.feasible = true;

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

  std::vector<std::string> why;
  for (int axis_i = 0; axis_i < 3; ++axis_i) {
    const ContactAxis ax = contact_axis(arm, q_contact, Eigen::Vector3d::Unit(axis_i), k_wall, c_wall,
                                        L.v0, options.delta, rate_hz, gravity);
    const double m = ax.m_e;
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

    if (!(ax.F_tau > 0.0)) {
      // The servos cannot even hold the arm against gravity at this pose.
      res.feasible = false;
      res.axis_status[axis_i] = Ipopt::Infeasible_Problem_Detected;
      why.push_back(fmt::format(
          "axis {}: gravity torque alone exceeds tau_max at the contact pose (F_tau = {:.4g} N)",
          kAxisName[axis_i], ax.F_tau));
      res.K_P(axis_i, axis_i) = start ? start->K_P(axis_i, axis_i) : 1.0;
      res.K_D(axis_i, axis_i) = start ? start->K_D(axis_i, axis_i) : 1.0;
      res.axis_figures[axis_i] = impedance_figures(ax, res.K_P(axis_i, axis_i), res.K_D(axis_i, axis_i));
      continue;
    }

    // Starts: the given gains, then two heuristics at the stiff and the soft end: a static
    // force of half the limit, critically damped in contact; a soft spring with zeta_c ~ 0.8.
    std::vector<std::array<double, 2>> starts;
    if (start && start->K_P(axis_i, axis_i) > 0.0 && start->K_D(axis_i, axis_i) > 0.0)
      starts.push_back({start->K_P(axis_i, axis_i), start->K_D(axis_i, axis_i)});
    const double kp_half = 0.5 * al.F_lim / std::max(options.delta, 1e-6);
    starts.push_back({kp_half, 2.0 * std::sqrt((kp_half + k_wall) * m)});
    starts.push_back({10.0, 1.6 * std::sqrt(k_wall * m)});

    bool have_ok = false;
    double best_sigma = -1.0, best_viol = kInf;
    double kp_best = 0.0, kd_best = 0.0;
    int status_best = 0;
    Check check_best;
    auto start_point = [&](double kp_s, double kd_s, double* x0) {
      const double kp0 = std::clamp(kp_s, al.kp_lo, al.kp_hi), kd0 = std::clamp(kd_s, al.kd_lo, al.kd_hi);
      const double sig0 = std::clamp(0.5 * slow_decay_rate(m, kp0, kd0), al.sigma_min, 1e6);
      x0[0] = std::log(kp0);
      x0[1] = std::log(kd0);
      x0[2] = std::log(sig0);
      double g[kNumCon];
      AxisNlp(ax, al, x0, false).constraints(x0, g);
      x0[3] = std::max(-*std::min_element(g, g + (al.zeta_max > 0.0 ? kNumCon : kNumCon - 1)),
                       -kPhase1Floor) + 1.0;  // strictly inside g + t >= 0
    };

    // Phase 1, from each start in turn until one reaches t <= 0 (phase 1 is nonconvex too, so
    // one start proving t* > 0 is not enough). An infeasible axis is settled here (plain Ipopt
    // would spend its iterations in restoration); a feasible one gains a start with margin.
    Ipopt::SmartPtr<AxisNlp> p1;
    double t1 = kInf;
    bool p1_converged = false;
    for (const auto& s : starts) {
      double x1[4];
      start_point(s[0], s[1], x1);
      Ipopt::SmartPtr<AxisNlp> p = new AxisNlp(ax, al, x1, true);
      const Ipopt::ApplicationReturnStatus st1 = app->OptimizeTNLP(p);
      if ((st1 == Ipopt::Solve_Succeeded || st1 == Ipopt::Solved_To_Acceptable_Level) &&
          p->solution()[3] < t1) {
        p1 = p;
        t1 = p->solution()[3];
        p1_converged = true;
      }
      if (t1 <= 0.0) break;
    }
    if (p1_converged && t1 <= 0.0)
      starts.push_back({std::exp(p1->solution()[0]), std::exp(p1->solution()[1])});
    else if (p1_converged)
      starts.assign(1, {std::exp(p1->solution()[0]), std::exp(p1->solution()[1])});

    for (const auto& s : starts) {
      double x0[4];
      start_point(s[0], s[1], x0);
      Ipopt::SmartPtr<AxisNlp> nlp = new AxisNlp(ax, al, x0, false);
      // Phase 1 said infeasible: its point is the answer, evaluated as it stands.
      const bool solve = !(p1_converged && t1 > 0.0);
      const Ipopt::ApplicationReturnStatus st = solve ? app->OptimizeTNLP(nlp) : Ipopt::Infeasible_Problem_Detected;
      const double* xs = solve ? nlp->solution() : p1->solution();
      const double kp = std::exp(xs[0]), kd = std::exp(xs[1]);
      if (!std::isfinite(kp) || !std::isfinite(kd) || kp <= 0.0 || kd <= 0.0) continue;
      const ImpedanceFigures f = impedance_figures(ax, kp, kd);
      const Check c = check_figures(f, kp, kd, L);
      // A point that meets every limit counts only when Ipopt also converged there (statuses 0, 1):
      // Ipopt may stop "infeasible" within kFeasTol of the same optimum, from outside.
      const bool ok = c.violated.empty() && (st == Ipopt::Solve_Succeeded ||
                                             st == Ipopt::Solved_To_Acceptable_Level);
      if (ok && (!have_ok || f.decay_rate > best_sigma)) {
        have_ok = true;
        best_sigma = f.decay_rate;
        kp_best = kp;
        kd_best = kd;
        status_best = static_cast<int>(st);
        check_best = c;
      } else if (!have_ok && c.worst < best_viol) {
        best_viol = c.worst;
        kp_best = kp;
        kd_best = kd;
        status_best = static_cast<int>(st);
        check_best = c;
      }
    }
    if (kp_best <= 0.0) throw std::runtime_error("tune_impedance: Ipopt returned no finite point");
    res.K_P(axis_i, axis_i) = kp_best;
    res.K_D(axis_i, axis_i) = kd_best;
    res.axis_figures[axis_i] = impedance_figures(ax, kp_best, kd_best);
    res.axis_status[axis_i] = status_best;
    res.active[axis_i] = join(check_best.active, ", ");
    if (!have_ok && !check_best.violated.empty()) {
      res.feasible = false;
      // Which limit is to blame: relax each user limit alone and ask how far the others let it go.
      std::vector<std::string> alone;
      double x0[4];
      start_point(starts.front()[0], starts.front()[1], x0);
      auto relaxed = [&](int con, const AxisLimits& lim_i) -> std::optional<ImpedanceFigures> {
        Ipopt::SmartPtr<AxisNlp> d = new AxisNlp(ax, lim_i, x0, false);
        if (con >= 0) d->best_of(con);
        const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(d);
        if (st != Ipopt::Solve_Succeeded && st != Ipopt::Solved_To_Acceptable_Level) return {};
        return impedance_figures(ax, std::exp(d->solution()[0]), std::exp(d->solution()[1]));
      };
      const ImpedanceFigures& fb = res.axis_figures[axis_i];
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
      why.push_back(fmt::format("axis {} (m_e {:.4g} kg): no gains meet every limit; at the least "
                                "violating point k_p {:.4g} N/m, k_d {:.4g} N s/m: {}{}{}{}{}",
                                kAxisName[axis_i], m, kp_best, kd_best,
                                join(check_best.violated, ", "),
                                check_best.active.empty() ? "" : "; tight: ",
                                join(check_best.active, ", "), alone.empty() ? "" : "; ",
                                join(alone, "; ")));
    }
  }
  res.why = join(why, "\n");
  res.ipopt_status = 0;
  for (int s : res.axis_status)
    if (s != 0 && res.ipopt_status == 0) res.ipopt_status = s;

  ImpedanceFigures& w = res.figures;
  w = res.axis_figures[0];
  for (int i = 1; i < 3; ++i) {
    const ImpedanceFigures& f = res.axis_figures[i];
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
