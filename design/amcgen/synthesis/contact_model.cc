#include "amcgen/synthesis/contact_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "amcgen/model/arm_dynamics.h"
#include "amcgen/model/arm_kinematics.h"
#include "amcgen/numerics/constants.h"
#include "amcgen/numerics/require.h"

namespace amcgen {
namespace {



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

}  // namespace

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

void sampled_pd_trace_det(const Eigen::Matrix2d& Ad, const Eigen::Vector2d& Bd, double k_p, double k_d,
                          double& tr, double& det) {
  const double p00 = Ad(0, 0) - Bd(0) * k_p, p01 = Ad(0, 1) - Bd(0) * k_d;
  const double p10 = Ad(1, 0) - Bd(1) * k_p, p11 = Ad(1, 1) - Bd(1) * k_d;
  tr = p00 + p11;
  det = p00 * p11 - p01 * p10;
}

double sampled_pd_spectral_radius(const Eigen::Matrix2d& Ad, const Eigen::Vector2d& Bd, double k_p,
                                  double k_d) {
  double tr, det;
  sampled_pd_trace_det(Ad, Bd, k_p, k_d, tr, det);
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
  sampled_pd_trace_det(ax.Ad_free, ax.Bd_free, k_p, k_d, tr, det);
  f.rho_free = spectral_radius_2x2(tr, det);
  f.nyquist_free = -min_real_part_2x2(tr, det);
  sampled_pd_trace_det(ax.Ad_contact, ax.Bd_contact, k_p, k_d, tr, det);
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

}  // namespace amcgen
