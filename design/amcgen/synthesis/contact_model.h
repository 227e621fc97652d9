#pragma once
// The contact physics of the impedance loop (paper Sec. 3.3, eq. (40)) along one direction: the
// mass-spring-damper it reduces to, its first-impact force on a wall, settling time, damping ratios,
// the servo torque at the peak and the spectral radii of its sampled implementation. The gains are
// chosen against these figures in impedance_tune.h.
//
// THE MODEL. Along a unit direction e (a contact normal, body frame) the closed loop of eq. (40)
// with K_P = k_p I, K_D = k_d I is, to first order about the contact pose q, a
// mass-spring-damper whose mass is the arm's effective (operational-space) mass along e:
//     m_e = 1 / (e^T J M^-1 J^T e),   J = J_eb(q) (3 x dof, eq. (7)),
//     M = M_m(q) + diag(armature)     (eq. (13) plus the servo rotors reflected through their gears).
// Through M^-1 this is finite wherever J^T e != 0, also at singular poses where J has no inverse
// (Khatib, "A unified approach for motion and force control of robot manipulators: the
// operational space formulation", IEEE J. Robotics Automation 3(1), 1987). The per-direction
// model ignores the off-diagonal coupling of M_e = (J M^-1 J^T)^-1 and C_e (zero at rest), and
// the platform's motion (the adaptive loop holds it, Sec. 3.2); gains are tuned per body axis.
//
// Free space:  m_e x'' + k_d x' + k_p x = 0,
//     omega_n = sqrt(k_p / m_e),  zeta = k_d / (2 sqrt(k_p m_e)),
//     settling time t_s = 4 / sigma (the slow-pole approximation of the 2 % criterion,
//     e^-4 = 1.8 %), sigma = |Re s_slow| = k_d / (2 m_e) if zeta <= 1, else
//     2 k_p / (k_d + sqrt(k_d^2 - 4 k_p m_e)) (the slow root, written without cancellation).
//
// Contact (first impact, paper Sec. 3.4.2 and 4.3): a wall of stiffness k_w and damping c_w
// (eq. (14)) is met at speed v0 > 0 with the reference delta behind it (the paper: 1 cm).
// With x the penetration,
//     m_e x'' + (k_d + c_w) x' + (k_p + k_w) x = k_p delta,   x(0) = 0, x'(0) = v0,
//     F(t) = k_w x(t) + c_w x'(t)   (the force on the wall while x > 0),
//     zeta_c = (k_d + c_w) / (2 sqrt((k_p + k_w) m_e)).
// F - F_static, F_static = k_w k_p delta / (k_p + k_w), solves the homogeneous ODE, so in closed form
//     F(t) - F_static = e^{-a t} (z0 C(t) + (z1 + a z0) S(t)),  a = (k_d + c_w) / (2 m_e),
//     lambda = (k_p + k_w) / m_e - a^2, C = cos(sqrt(lambda) t), S = sin(sqrt(lambda) t)/sqrt(lambda)
//     (cosh, sinh/.. for lambda < 0; 1, t for lambda = 0), z0 = c_w v0 - F_static,
//     z1 = k_w v0 + c_w (k_p delta - (k_d + c_w) v0) / m_e.
// F_peak = sup_{t >= 0} F(t) is the largest of F(0) = c_w v0, F at the first one or two
// stationary points (z1 C + (z2 + a z1) S = 0 solved by atan2 / atanh, z2 = F''(0)) and, for an
// overdamped loop that creeps up, F_static. In the usual case (c_w = 0) it is the first local
// maximum, smooth in the gains in both the under- and the overdamped regime; the peak comes
// before the arm can bounce off: F' = k_w x' + c_w x'' first vanishes while x' >= 0, x > 0.
//
// Torque at the peak (conservative: the wall may be on either side, gravity in either sense):
//     tau_i = |(J^T e)_i| F_peak + |g_m,i(q)| <= tau_max,i,   g_m at a level platform (g_b = [0 0 g]).
//
// Sampled implementation at T = 1/rate: the plant m_e x'' = -k_env x - c_env x' + u (k_env = c_env
// = 0 in free space, = k_w, c_w in contact) discretised exactly under a zero-order hold,
//     [Ad Bd; 0 1] = exp([A B; 0 0] T),  A = [0 1; -k_env/m_e -c_env/m_e],  B = [0; 1/m_e],
// in closed loop with the sampled PD law u[k] = -k_p x[k] - k_d x'[k]:  Phi = Ad - Bd [k_p k_d].
// With m_e small, k_d T / m_e can exceed 2 and the sampled loop goes unstable through z = -1
// although the continuous one is well damped (impedance_tune.h holds it to a margin rho_max).
//
// All functions throw std::invalid_argument on bad input (sizes, non-finite or out-of-range
// numbers) and std::domain_error when the model is degenerate (M not positive definite, e not
// reachable: J^T e = 0).
#include <Eigen/Dense>

#include "amcgen/model/arm_model.h"

namespace amcgen {

/// Assumed contact conditions when ImpedanceTune leaves them out (documented assumptions, not the
/// paper's tuning rule): approach speed 0.1 m/s a slow docking; delta = 0.01 m the reference
/// behind the wall of Sec. 4.3.
inline constexpr double kDefaultApproachSpeed = 0.1;
inline constexpr double kDefaultDelta = 0.01;

/// Everything about one contact direction that does not depend on the gains.
struct ContactAxis {
  Eigen::Vector3d normal_b = Eigen::Vector3d::UnitY();  ///< unit contact normal e, body frame
  double m_e = 0.0;          ///< kg, effective mass along e
  Eigen::VectorXd JTe;       ///< J^T e, m/rad (dof)
  Eigen::VectorXd g_tau;     ///< |g_m(q)|, N m (dof), level platform
  Eigen::VectorXd tau_max;   ///< N m (dof)
  double k_wall = 0.0;       ///< N/m
  double c_wall = 0.0;       ///< N s/m
  double v0 = 0.0;           ///< m/s approach speed
  double delta = 0.0;        ///< m, reference behind the wall
  double T = 0.0;            ///< s, controller sample time
  Eigen::Matrix2d Ad_free, Ad_contact;  ///< ZOH state matrices of the plant
  Eigen::Vector2d Bd_free, Bd_contact;  ///< ZOH input vectors
  double F_tau = 0.0;        ///< N, largest F_peak the servos hold: min_i (tau_max_i - g_i) / |JTe_i|
};

/// The figures of merit of one direction for given scalar gains k_p (N/m), k_d (N s/m).
struct ImpedanceFigures {
  double m_e = 0.0;              ///< kg
  double omega_n = 0.0;          ///< rad/s, sqrt(k_p / m_e)
  double zeta_free = 0.0;        ///< k_d / (2 sqrt(k_p m_e))
  double decay_rate = 0.0;       ///< sigma = |Re s_slow|, 1/s
  double settling_time_s = 0.0;  ///< 4 / sigma
  double F_peak_N = 0.0;         ///< first-impact peak force on the wall
  double t_peak_s = 0.0;         ///< time of the peak after contact (infinity: creeps up to F_static)
  double F_static_N = 0.0;       ///< k_w k_p delta / (k_p + k_w)
  double zeta_contact = 0.0;     ///< (k_d + c_w) / (2 sqrt((k_p + k_w) m_e))
  double tau_peak_Nm = 0.0;      ///< max_i |(J^T e)_i| F_peak + |g_i|
  int tau_joint = 0;             ///< 0-based joint with the largest tau_i / tau_max_i
  double tau_ratio = 0.0;        ///< max_i tau_i / tau_max_i (<= 1 required)
  double rho_free = 0.0;         ///< spectral radius of the sampled free loop (< 1)
  double nyquist_free = 0.0;     ///< -min Re z over the sampled free loop's poles (<= rho_max)
  double rho_contact = 0.0;      ///< spectral radius of the sampled contact loop
};

/// Effective mass m_e = 1 / (e^T J M^-1 J^T e) of the arm at q along unit e (body frame), kg,
/// M = M_m(q) + diag(armature), by a Cholesky factor M = L L^T: e^T J M^-1 J^T e = |L^-1 J^T e|^2.
/// Throws std::invalid_argument on a bad q or a zero / non-finite e (e is normalised),
/// std::domain_error if M is not positive definite or J^T e = 0 (the arm cannot move along e).
double effective_mass(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::Vector3d& e);

/// zeta = c / (2 sqrt(k m)) of m x'' + c x' + k x = 0. Throws std::invalid_argument unless
/// m > 0, k > 0, c >= 0, all finite.
double damping_ratio(double m, double k, double c);

/// sigma = |Re s_slow| of m s^2 + c s + k (see the header comment), 1/s. Same checks as damping_ratio.
double slow_decay_rate(double m, double k, double c);

struct ContactPeak {
  double F_peak = 0.0;    ///< N
  double t_peak = 0.0;    ///< s (infinity when F creeps up to F_static)
  double F_static = 0.0;  ///< N
};

/// First-impact peak force of m x'' + (k_d + c_w) x' + (k_p + k_w) x = k_p delta, x(0) = 0,
/// x'(0) = v0, F = k_w x + c_w x', in closed form (header comment). Throws std::invalid_argument
/// unless m, k_p, k_w > 0, k_d, c_w, v0, delta >= 0, all finite.
ContactPeak contact_peak_force(double m, double k_p, double k_d, double k_w, double c_w,
                               double v0, double delta);

/// Exact ZOH discretisation of m x'' = -k_env x - c_env x' + u over T:
/// [Ad Bd; 0 1] = exp([A B; 0 0] T) (Eigen's scaling-and-squaring Pade matrix exponential).
/// Throws std::invalid_argument unless m > 0, T > 0, k_env, c_env >= 0, all finite.
void zoh_mass_spring_damper(double m, double k_env, double c_env, double T, Eigen::Matrix2d& Ad,
                            Eigen::Vector2d& Bd);

/// Trace tr and determinant det of the sampled PD loop Phi = Ad - Bd [k_p k_d] (2 x 2, entrywise:
/// tr = Phi_00 + Phi_11, det = Phi_00 Phi_11 - Phi_01 Phi_10); its poles are the roots of
/// z^2 - tr z + det. Allocation-free, no checks.
void sampled_pd_trace_det(const Eigen::Matrix2d& Ad, const Eigen::Vector2d& Bd, double k_p, double k_d,
                          double& tr, double& det);

/// Spectral radius of Phi = Ad - Bd [k_p k_d] from its trace and determinant (2 x 2, closed form).
double sampled_pd_spectral_radius(const Eigen::Matrix2d& Ad, const Eigen::Vector2d& Bd, double k_p,
                                  double k_d);

/// Builds the gain-independent data of direction normal_b (normalised) at pose q.
/// rate_hz > 0, k_wall > 0, c_wall >= 0, v0 > 0, delta >= 0, gravity >= 0.
/// Throws as effective_mass, and std::invalid_argument on the scalars.
ContactAxis contact_axis(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::Vector3d& normal_b,
                         double k_wall, double c_wall, double v0, double delta, double rate_hz,
                         double gravity);

/// Figures of one direction for gains k_p > 0, k_d > 0 (throws std::invalid_argument otherwise).
/// Allocation-free.
ImpedanceFigures impedance_figures(const ContactAxis& axis, double k_p, double k_d);

/// contact_axis followed by impedance_figures.
ImpedanceFigures impedance_figures(const ArmModel& arm, const Eigen::VectorXd& q_contact,
                                   const Eigen::Vector3d& normal_b, double k_p, double k_d,
                                   double k_wall, double c_wall, double v0, double delta,
                                   double rate_hz, double gravity);

}  // namespace amcgen
