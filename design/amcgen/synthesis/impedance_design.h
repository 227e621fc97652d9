#pragma once
// `amcgen design`, arm part: the impedance gains of eq. (38) (paper Sec. 3.3) from the spec, or
// tuned for the spec's wall and servos (impedance_tune.h), checked at the contact pose and then
// confirmed in the contact simulation (Sec. 3.4.2, Fig. 9).
//
//  1. the contact pose: q_contact = inverse kinematics of impedance.contact_b (refused when out of reach)
//  2. gains: impedance.{K_P, K_D} as given, or impedance.tune -> tune_impedance (Ipopt)
//  3. per body axis (each a possible contact normal): effective mass, damping ratios in free space
//     and in contact, settling time, first-impact force at the approach speed, peak joint torque,
//     and the spectral radii of the sampled loops at the controller rate, for these gains and, for
//     comparison, for the paper's K_P = 100 I, K_D = 85 I
//  4. checks: sampled loops stable (free and in contact), first impact <= F_max along the wall's
//     normal, joint torques within the servos' limits, and the platform able to hold the arm and
//     the steady contact force within its input range (PlatformHold; the tuner gets K_P <= K_P_hold)
//  5. confirmation: the `contact` scenario flown with the composite controller (sim/contact_confirmation.h)
#include <Eigen/Dense>
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "amcgen/control/controllers.h"
#include "amcgen/control/impedance.h"
#include "amcgen/model/spec.h"
#include "amcgen/synthesis/impedance_tune.h"
#include "amcgen/synthesis/l1_conditions.h"

namespace amcgen {

/// What the `contact` scenario shows with the design's gains (Sec. 3.4.2: first impact, the force
/// decaying over repeated contacts, the end effector settling at its reference once the wall has gone).
struct ContactConfirmation {
  std::string vehicle;                ///< the platform controller flown (adaptive when its design passes)
  double first_impact_N = 0.0;
  double max_force_N = 0.0;
  std::vector<double> peaks_N;        ///< per contact
  bool diverged = false;
  std::string diverged_why;
  double final_error_m = 0.0;         ///< |p_e - p_e,d| at the end of the run, earth frame
  bool decays = false;                ///< each later peak below the first, the last below half of it
  bool settled = false;               ///< final_error_m <= 0.01 m
  bool pass = false;                  ///< first impact <= F_max, decays, settled, not diverged
  std::string why;
};

/// Can the platform hold the arm at the contact pose? The identified model's moment per unit
/// input is I_b B_w (B_w the rows of B_b for p, q, r, eq. (5)), and u_b is normalised to
/// [-1, 1] (Sec. 2.2). Holding the arm extended against a steady contact force F along -y_b
/// needs, about the body origin, the moment change
///   dn(F) = n_arm(q_contact, f_ext = -F e_y) - n_arm(q0)   (the vehicle trims at q0),
/// (q0 = paper_trim_pose() of disturbance_bound.h, the arm's centre of gravity on Z_b), and the
/// least-norm input u(F) = -(I_b B_w)^+ dn(F), which is affine in F. F_hold is the largest
/// F with max_i |u_i(F)| <= kHoldInputFraction (the rest is left for regulation); the stiffness
/// that pushes that hard in steady contact is K_P = F_hold k_w / (k_w delta - F_hold).
struct PlatformHold {
  Eigen::Vector4d u_gravity = Eigen::Vector4d::Zero();   ///< arm weight alone at q_contact
  Eigen::Vector4d u_per_N = Eigen::Vector4d::Zero();     ///< du/dF: u(F) = u_gravity + F u_per_N
  Eigen::Vector4d u_static = Eigen::Vector4d::Zero();    ///< plus the design's steady contact force
  Eigen::Vector4d u_peak = Eigen::Vector4d::Zero();      ///< plus its first-impact peak (transient)
  double F_hold_N = 0.0;
  double K_P_hold = 0.0;  ///< N/m, infinity when any stiffness is held
};
/// 0.6: 40 % of the input range left for regulating the platform in contact (assumption; with 0.8
/// the tuned stiffness pushed hard enough that scenario 3's contact was lost after 8 s, README).
inline constexpr double kHoldInputFraction = 0.6;

/// A wall scenario's closed loop linearised at its contact point (sim/contact_stability.h), as `amcgen design`
/// reports it. For the `contact` scenario its operating point's input and its rho are checks ("contact
/// operating point within the platform's hold limit", "coupled loop stable in contact (rho < 1)"); for
/// scenario 3 at the paper's geometry it is reported only.
struct ContactStabilityReport {
  std::string scenario = "contact";
  std::string vehicle;
  bool found = false, stable = false, holds_input = false;
  double rho = 0.0, u_max = 0.0, force_N = 0.0;
  double frequency_hz = 0.0, growth_per_s = 0.0;  ///< the slowest mode: |Im s| / 2 pi, Re s
  std::string slowest_mode;                       ///< its z, s and shape (ContactMode::text, sim/contact_stability.h)
  std::string why;
};

struct ImpedanceDesign {
  std::string spec_file;
  ImpedanceGains gains;
  std::string source;                         ///< "spec" or "tuned"
  Eigen::Vector3d contact_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d q_contact = Eigen::Vector3d::Zero();
  double F_max = 0.0, zeta_min = 0.0, v0 = 0.0;  ///< the limits used (spec or defaults)
  std::array<ImpedanceFigures, 3> axis;         ///< the design's gains, per body axis x, y, z
  std::array<ImpedanceFigures, 3> paper_axis;   ///< K_P = 100 I, K_D = 85 I at the same pose
  std::optional<ImpedanceTuneResult> tune;
  PlatformHold platform;
  std::vector<Condition> checks;
  std::optional<ContactConfirmation> confirmation;
  std::optional<ContactStabilityReport> stability;
  std::optional<ContactStabilityReport> paper_geometry;  ///< scenario 3 at the paper's geometry: reported, not a check
  bool pass = false;                            ///< every check (and the confirmation, once run) holds
};

/// Steps 1-4 above. The wall's normal is the body y axis (the arm reaches sideways, Sec. 3.4.2),
/// so F_max is checked along y; stability and torques on every axis.
/// Throws std::invalid_argument naming spec.file and impedance.contact_b when the contact pose is
/// out of reach, and whatever tune_impedance throws on bad limits.
ImpedanceDesign design_impedance(const Spec& spec);

/// The gains design_impedance chooses (a tuning costs ~1 s of Ipopt; one per process in practice).
/// Throws std::domain_error with the tuner's why when tuning is infeasible.
ImpedanceGains impedance_gains(const Spec& spec);

/// design.json's "impedance" object and design.md's section.
nlohmann::json impedance_json(const ImpedanceDesign& d);
std::string impedance_markdown(const ImpedanceDesign& d);

}  // namespace amcgen
