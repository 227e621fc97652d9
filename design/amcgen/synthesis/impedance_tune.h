#pragma once
// Tuning of the impedance gains K_P, K_D of eq. (38) (paper Sec. 3.3) against contact-force,
// damping, settling, torque and sampled-implementation limits, with Ipopt. The per-axis contact
// model the limits are evaluated on (effective mass, first-impact force, settling time, damping
// ratios, sampled-loop spectral radii) is contact_model.h.
//
// The sampled-loop margin rho_max (default 0.98) is applied as:
//   contact loop: rho_contact = max |eig(Phi_contact)| <= rho_max (all its modes are fast);
//   free loop:    rho_free < 1 and every pole has Re z >= -rho_max (nyquist_free <= rho_max).
// The free loop is NOT held to rho_free <= rho_max: its slow pole is e^{-sigma T} to first order,
// 0.997 for the paper's gains (sigma = 1.2 1/s at T = 2.5 ms), and rho_free <= 0.98 would force
// sigma >= -ln(0.98) / T = 8.1 1/s, i.e. a 0.5 s settling time, a performance demand rather than
// a stability margin; the settling time has its own limit.
//
// All functions throw std::invalid_argument on bad input (sizes, non-finite or out-of-range
// numbers) and std::domain_error when the model is degenerate (M not positive definite, e not
// reachable: J^T e = 0).
#include <Eigen/Dense>
#include <array>
#include <optional>
#include <string>

#include "amcgen/control/impedance.h"
#include "amcgen/model/arm_model.h"
#include "amcgen/model/spec.h"
#include "amcgen/synthesis/contact_model.h"

namespace amcgen {

/// Assumed limits when ImpedanceTune leaves them out (documented assumptions, not the paper's
/// tuning rule): F_max = 5 N is the first-impact force the paper reports for its gains (Fig. 9,
/// "less than 5 N"); zeta_min = 0.7 a common well-damped target; rho_max = 0.98 leaves a 2 %
/// margin to the unit circle for the sampled loops (see the header comment for where). The
/// approach speed and delta default to kDefaultApproachSpeed and kDefaultDelta (contact_model.h).
inline constexpr double kDefaultFMax = 5.0;
inline constexpr double kDefaultZetaMin = 0.7;
inline constexpr double kDefaultRhoMax = 0.98;

struct ImpedanceTuneOptions {
  double delta = kDefaultDelta;      ///< m
  double rho_max = kDefaultRhoMax;   ///< sampled-loop margin (header comment), in (0, 1]
  int max_iter = 200;                ///< Ipopt iterations per start
  int print_level = 0;               ///< Ipopt print_level
};

struct ImpedanceTuneResult {
  Eigen::Matrix3d K_P = Eigen::Matrix3d::Zero();  ///< diagonal, N/m
  Eigen::Matrix3d K_D = Eigen::Matrix3d::Zero();  ///< diagonal, N s/m
  /// Field-wise worst case over the three axes (smallest m_e, zeta_free and zeta_contact;
  /// largest settling time, F_peak, tau, rho), the envelope the limits are checked against.
  ImpedanceFigures figures;
  std::array<ImpedanceFigures, 3> axis_figures;  ///< per body axis x, y, z
  std::array<std::string, 3> active;             ///< per axis: the constraints tight at the optimum
  bool feasible = false;
  std::string why;          ///< when not feasible: per axis the violated constraints and their values
  int ipopt_status = 0;     ///< Ipopt::ApplicationReturnStatus of the worst axis (0: Solve_Succeeded)
  std::array<int, 3> axis_status{};
  double F_max = 0.0, zeta_min = 0.0, v0 = 0.0;  ///< the limits used (defaults filled in)
};

/// Per body axis e in {x, y, z} (each a possible contact normal with its own m_e at q_contact),
/// chooses k_p, k_d to minimise the free-space settling time 4 / sigma subject to
///   F_peak <= F_max,  tau_i <= tau_max_i (as F_peak <= F_tau),  zeta_c >= zeta_min,
///   zeta_free <= zeta_max (if given),  4 / sigma <= settling_time_max (if given),
///   k_p <= K_P_max, k_d <= K_D_max (if given),  rho_contact <= rho_max,
///   rho_free < 1 and nyquist_free <= rho_max.
/// Formulation (smooth; Ipopt, interior point, limited-memory Hessian, central finite-difference
/// Jacobian): variables (ln k_p, ln k_d, ln sigma); sigma <= |Re s_slow| as the two smooth
/// conditions that the shifted polynomial m(s - sigma)^2 + k_d (s - sigma) + k_p be Hurwitz,
///   k_d - 2 m sigma >= 0,  m sigma^2 - k_d sigma + k_p >= 0;
/// rho_contact <= r as the Schur-Cohn (Jury) conditions of P(z) = z^2 - tr z + det on the disc
/// of radius r, 1 - det/r^2 >= 0, 1 -+ tr/r + det/r^2 >= 0; the free loop's conditions as
/// 1 - det >= 0, P(1) >= 0, P(-r)/r^2 >= 0, 1 + tr/(2r) >= 0 (tr, det of Phi are affine in
/// k_p, k_d).
/// Per axis: first the elastic phase-1 problem (minimise t subject to g_i + t >= 0 for every
/// scaled constraint) settles feasibility; t* > 0 means no gains meet every limit. If feasible,
/// the plain problem is solved from the spec's gains (when given), two heuristic points and the
/// phase-1 point; the fastest-settling converged point that re-checks feasible (impedance_figures,
/// relative tolerance 1e-8) wins. Missing limits take the kDefault* values above.
/// If an axis is infeasible, feasible = false and `why` names, per axis, the violated limits with
/// their values at the least-violating (minimax) point, whose gains are returned (nothing is
/// clipped silently), and for each violated user limit the best value the other limits allow
/// (e.g. "the other limits allow F_peak >= 1.118 N (limit 0.05 N)"), from one more Ipopt solve.
/// Throws std::invalid_argument on bad scalars or non-positive limits, and as contact_axis.
ImpedanceTuneResult tune_impedance(const ArmModel& arm, const Eigen::VectorXd& q_contact,
                                   const ImpedanceTune& limits, double k_wall, double c_wall,
                                   double rate_hz, double gravity,
                                   const std::optional<ImpedanceGains>& start = std::nullopt,  // its diagonals are used
                                   const ImpedanceTuneOptions& options = {});

/// The spec's limits (impedance.tune, or the defaults), environment, rate, gravity and gains
/// (as a start, when given).
ImpedanceTuneResult tune_impedance(const Spec& spec, const Eigen::VectorXd& q_contact,
                                   const ImpedanceTuneOptions& options = {});

}  // namespace amcgen
