#pragma once
// The design spec: everything amcgen needs to design, analyse and generate the flight and
// interaction controller of the ducted-fan aerial manipulator, read from one YAML file
// (design/specs/ducted_fan_am.yaml holds the paper's vehicle).
//
// Top-level keys (all required except name and frames):
//   name:          free text
//   hover_model:   {A: n x n, B: n x m, states: [n names], inputs: [m names], outputs: [p names of states],
//                   identified_on: vehicle | platform (optional, vehicle)}
//                  eq. (4)-(5): eta' = A eta + B u_b + mu_m, zeta = C_b eta with C_b selecting `outputs`.
//                  identified_on: which rigid body the identified accelerations are those of (HoverReading).
//                  Or the name of a file holding that section under its own key hover_model (what
//                  `amcgen identify` writes: DIR/hover_model.yaml), relative to the spec's folder.
//   inner_loop:    {method: import, K: m x n} | {method: lqr, Q: n x n, R: m x m}
//                  | {method: hinf, weights: {name: number | {num, den}}, margins: {gain_db, phase_deg}}
//                  weight names (amcgen/hinf_synthesis.h): W_S on S_i = (I + K (sI - A)^-1 B)^-1,
//                  W_T on T_i = I - S_i, W_u on K (sI - A_bc)^-1 and W_e on C_b (sI - A_bc)^-1
//                  (effort and output error from mu_m); each stable, applied as w(s) I.
//                  u_b = -K eta + u_ad (Sec. 3.2, eq. (15)).
//   arm:           {base_rotation_z_deg, base_offset: [x, y, z] (optional, m), links: [{a, alpha_deg, d,
//                  theta_offset_deg, q_min_deg, q_max_deg, mass, com: [x, y, z], inertia: 3 x 3,
//                  tau_max, qd_max, qdd_max}]}   Table 2; see amcgen/arm_model.h for the conventions.
//   adaptive:      {gamma, epsilon_mu, bound_relaxation (optional, 1.2), predictor_gain (optional, 7 1/s),
//                   filter: {num, den} | {channels: [{num, den}, ...]} | auto}   eqs. (16)-(23), (36).
//   impedance:     {K_P, K_D} (number = times I_3, or 3 x 3) and/or {tune: {F_max, zeta_min, ...}},
//                  contact_b: [x, y, z] (optional, the end effector's pose at contact, body frame)
//                  eqs. (38)-(41); without tune both gains are required.
//   environment:   {k_wall, wall_damping (optional, 0)}   eq. (14).
//   vehicle:       {m_total, m_b, I_b: 3 x 3, p_cd, duct_radius, blades_per_disc, blade_chord,
//                   blade_root_attack_deg, max_grasp_mass}   Table 1 (only m_total, m_b, I_b required).
//   requirements:  {disk_margin: {gain_db, phase_deg}, time_delay_margin_s, spectral_abscissa_max}
//                  (the last two optional).
//   implementation:{rate_hz, input_delay_s (optional, 0), plant_rate_hz}
//   frames:        {earth: NED, body: FRD, gravity} (optional; only NED/FRD, the frames of eq. (1)-(5)).
// Angles are written in degrees (keys ending in _deg) and held in radians.
#include <Eigen/Dense>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "amcgen/model/arm_model.h"
#include "amcgen/model/error.h"

namespace amcgen {

/// Which body eq. (5)'s identified accelerations belong to (spec key hover_model.identified_on).
///   vehicle:  the whole aerial manipulator flown with its arm held at the trim pose q0: the force and
///             moment authority B_b and the damping rows of A_b act on the total mass and the composite
///             inertia at q0 (amcgen/model/vehicle_model.h: identified_inertia), and mu_m of eq. (4) is
///             what the arm adds beyond a rigid arm at q0.
///   platform: the platform alone (m_b, I_b of Table 1); the arm's whole wrench beyond its static trim
///             is mu_m, as eq. (3) writes it.
enum class HoverReading { vehicle, platform };

/// The identified hover model of eq. (4)-(5).
struct HoverModel {
  Eigen::MatrixXd A;                ///< n x n
  Eigen::MatrixXd B;                ///< n x m
  std::vector<std::string> states;  ///< n names, e.g. u v w p q r phi theta psi
  std::vector<std::string> inputs;  ///< m names, e.g. alt rol pit yaw (normalised to [-1, 1])
  std::vector<std::string> outputs; ///< p names of states: zeta_b, the adaptive loop's output
  HoverReading identified_on = HoverReading::vehicle;
};

/// "vehicle" or "platform".
const char* to_string(HoverReading r);

/// A disk-margin requirement or target (multivariable, at the plant input).
struct DiskMarginSpec {
  double gain_db = 0.0;    ///< > 0
  double phase_deg = 0.0;  ///< in (0, 90)
};

/// A SISO weight or filter num(s)/den(s), coefficients in descending powers of s.
struct TransferFunctionSpec {
  std::vector<double> num;
  std::vector<double> den;
};

enum class InnerLoopMethod { import, lqr, hinf };

/// The inner state feedback u_b = -K eta_b + u_ad. Only the members of `method` are set.
struct InnerLoopSpec {
  InnerLoopMethod method = InnerLoopMethod::import;
  Eigen::MatrixXd K;  ///< import: m x n
  Eigen::MatrixXd Q;  ///< lqr: n x n, symmetric positive semidefinite
  Eigen::MatrixXd R;  ///< lqr: m x m, symmetric positive definite
  std::map<std::string, TransferFunctionSpec> weights;  ///< hinf: named weights (a number k is k/1)
  DiskMarginSpec margins;                               ///< hinf: margin constraint
};

/// The L1-type adaptive augmentation, eqs. (16)-(23).
struct AdaptiveSpec {
  double gamma = 0.0;             ///< adaptation gain Gamma > 0, eq. (18)
  double epsilon_mu = 0.0;        ///< projection tolerance epsilon_mu > 0, eq. (19)
  double bound_relaxation = 1.2;  ///< M = bound_relaxation * (worst-case arm disturbance), >= 1
  /// k_sp (1/s, >= 0): the state predictor's error feedback, eq. (16) with - k_sp (eta_hat - eta)
  /// (synthesis/adaptive_analysis.h). 0 is the paper's predictor, whose estimation loop (16)+(18) is
  /// nearly undamped (zeta ~ 1e-4 at Gamma = 1000) and grows in contact once the arm couples into it.
  /// The default, 7 1/s, is the gain at which the default design's sampled error dynamics decay fastest
  /// (spectral radius 0.99164 at 400 Hz, Re s = -3.36 1/s; 0.99989 without feedback; larger gains slow
  /// the overdamped root of the smallest eigenvalue of Gamma P again: 0.99337 at 10, 0.99801 at 50).
  double predictor_gain = 7.0;
  /// C(s) = diag(num[i]/den[i]), one channel per input (a single {num, den} is repeated m times).
  /// Empty when filter_auto.
  std::vector<std::vector<double>> filter_num;
  std::vector<std::vector<double>> filter_den;
  bool filter_auto = false;       ///< `filter: auto`: the design step chooses C(s)
};

/// Limits for tuning the impedance gains (all optional, all positive).
struct ImpedanceTune {
  std::optional<double> F_max;              ///< N, largest acceptable contact force
  std::optional<double> zeta_min;           ///< smallest damping ratio of eq. (40)
  std::optional<double> zeta_max;
  std::optional<double> approach_speed;     ///< m/s, end-effector speed at first contact
  std::optional<double> settling_time_max;  ///< s
  std::optional<double> K_P_max;            ///< N/m, per axis
  std::optional<double> K_D_max;            ///< N s/m, per axis
};

/// The position-based impedance law of eq. (38).
struct ImpedanceSpec {
  Eigen::Matrix3d K_P = Eigen::Matrix3d::Zero();  ///< N/m, symmetric positive definite (eq. (41))
  Eigen::Matrix3d K_D = Eigen::Matrix3d::Zero();  ///< N s/m, symmetric positive definite
  bool has_gains = false;                         ///< K_P and K_D were given
  std::optional<ImpedanceTune> tune;              ///< present: tune the gains (given gains are a start)
  /// The end effector's pose at wall contact, body frame (m): the gains are tuned and checked at
  /// the arm's configuration there. Default: the sideways reach of the contact scenario (Sec. 3.4.2).
  Eigen::Vector3d contact_b = Eigen::Vector3d(0.0, 0.155, 0.2);
  int contact_b_line = 0;  ///< the line of contact_b in the spec file (0: not given), for later refusals
};

/// The wall of eq. (14): f = -k_wall (y_e - y_wall) - wall_damping y_e' while in contact.
struct Environment {
  double k_wall = 0.0;        ///< N/m, > 0
  double wall_damping = 0.0;  ///< N s/m, >= 0
};

/// Table 1. Optional entries the file omits are 0.
struct VehicleParams {
  double m_total = 0.0;                          ///< kg
  double m_b = 0.0;                              ///< kg, platform without the arm
  Eigen::Matrix3d I_b = Eigen::Matrix3d::Zero(); ///< kg m^2, platform inertia about its C.G., body axes
  double p_cd = 0.0;                             ///< m, duct centre to C.G.
  double duct_radius = 0.0;                      ///< m
  int blades_per_disc = 0;
  double blade_chord = 0.0;                      ///< m
  double blade_root_attack = 0.0;                ///< rad
  double max_grasp_mass = 0.0;                   ///< kg
};

struct Requirements {
  DiskMarginSpec disk_margin;                   ///< paper Fig. 5: 6 dB, 45 deg
  std::optional<double> time_delay_margin_s;    ///< s, > 0
  std::optional<double> spectral_abscissa_max;  ///< 1/s, < 0: max Re(lambda) of the closed loop
};

struct Implementation {
  double rate_hz = 0.0;        ///< controller loop rate, > 0
  double input_delay_s = 0.0;  ///< s, >= 0, actuator/computation delay
  double plant_rate_hz = 0.0;  ///< simulation rate of the plant, >= rate_hz
};

struct Frames {
  std::string earth = "NED";
  std::string body = "FRD";
  double gravity = 9.81;  ///< m/s^2, > 0
};

struct Spec {
  std::string file;             ///< the path it was loaded from
  std::string hover_model_file;  ///< the file hover_model was read from when the spec names one; else empty
  std::string name;
  HoverModel hover_model;
  InnerLoopSpec inner_loop;
  ArmModel arm;
  AdaptiveSpec adaptive;
  ImpedanceSpec impedance;
  Environment environment;
  VehicleParams vehicle;
  Requirements requirements;
  Implementation implementation;
  Frames frames;
};

/// The weight names inner_loop.method hinf understands (see synthesis/hinf_synthesis.h), in this order.
inline const std::vector<std::string>& hinf_weight_names() {
  static const std::vector<std::string> names = {"W_S", "W_T", "W_u", "W_e"};
  return names;
}

/// Loads and validates a design spec (format above).
///
/// Throws InputError(file, line, key path, message) — line 1-based, 0 for the whole file — when
/// the file is missing or unreadable, is not YAML, has an unknown or repeated key anywhere
/// (the message lists the allowed keys), misses a required key, holds a wrong type or a
/// non-finite number, or breaks a constraint:
///   hover_model: A n x n and B n x m with n, m the lengths of states, inputs; names non-empty
///     and distinct; outputs distinct names of states, as many as inputs (F(s) of eq. (22)
///     inverts the square H_b(s) = C_b (sI - A_bc)^-1 B_bc);
///   inner_loop: K m x n; Q n x n symmetric PSD; R m x m symmetric PD; weights named W_S, W_T,
///     W_u or W_e, proper and stable with nonzero leading denominator coefficient; margins
///     positive, phase below 90 deg;
///   arm: at least one link; mass > 0; inertia symmetric PD (Cholesky) and its principal moments
///     obey the triangle inequality (a rigid body); q_min < q_max; tau_max, qd_max, qdd_max > 0;
///     link masses sum to vehicle.m_total - vehicle.m_b (to 1e-9 m_total);
///   adaptive: gamma > 0, epsilon_mu > 0, bound_relaxation >= 1, predictor_gain >= 0; filter: one channel or one per
///     input, den leading coefficient nonzero, deg num <= deg den;
///   impedance: K_P, K_D symmetric PD; tune limits positive;
///   environment: k_wall > 0, wall_damping >= 0; vehicle: 0 < m_b < m_total, I_b symmetric PD;
///   requirements: margins positive, time_delay_margin_s > 0, spectral_abscissa_max < 0;
///   implementation: rate_hz > 0, input_delay_s >= 0, plant_rate_hz >= rate_hz;
///   frames: earth NED, body FRD, gravity > 0.
Spec load_spec(const std::string& path);

/// Indices into hover_model.states of each output, in output order (zeta_b = eta_b[idx]).
/// Throws std::invalid_argument naming an output that is not a state.
std::vector<int> output_indices(const HoverModel& model);

/// C_b of eq. (4): the p x n selection matrix with C_b(i, output_indices[i]) = 1.
Eigen::MatrixXd output_matrix(const HoverModel& model);

}  // namespace amcgen
