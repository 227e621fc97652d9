#pragma once
// Will the contact hold? The coupled closed loop in contact (or hovering, for a scenario without a wall), linearised at
// its operating point and sampled at the control rate (paper Sec. 3.3-3.4 and 4.3; issue: a design that would lose the
// contact fails before any simulation).
//
// THE MAP. One control period T of the simulator (simulator.h: the planner's plan() on the measured
// state, the composite controller's step, the actuators' saturation, the plant integrated by the
// simulator's RK4 substeps against the wall of eq. (14)), without sensor noise, as a function of
//     x = [p_b (3); theta (3); v_b (3); w_b (3); q (n); q' (n); vehicle controller state; arm controller state],
// x[k+1] = F(x[k]). theta is the attitude's rotation vector from a fixed R_ref: R = R_ref exp([theta]x).
// The controllers' states are those of VehicleController::state() / ArmController::state()
// (the adaptive law's eta_hat, mu_hat and the two filter states of C(s), eqs. (16)-(22)).
//
// THE OPERATING POINT. The mission's motion is run to its end with the planner fed perfect tracking
// (its references as measurements), and held 1 s more; t_op is then fixed, so that F no longer
// depends on time (the wall does not vanish here). The operating point is the fixed point
// x* = F(x*) with the end effector on the wall, by Newton's method on F(x) - x with central-difference
// Jacobians and backtracking, from: the platform at its reference, the arm at the inverse kinematics
// of the point of the wall nearest to the end-effector reference (without a wall: of the reference),
// the controllers at rest.
//
// THE VERDICT. Phi = dF/dx at x* (central differences, steps 1e-6 max(1, |x_i|)); its eigenvalues z
// (Eigen::EigenSolver), s = ln(z) / T. The contact holds locally iff rho(Phi) < 1: a mode with
// |z| >= 1 grows from any small disturbance until the end effector leaves the wall. The operating
// point must also leave the platform authority to regulate: max |u_b| <= kHoldInputFraction, the
// limit of the platform-hold check (impedance_design.h); beyond it the first impact saturates u_b. The slowest
// modes are reported with their shapes: the entries of the eigenvector over the platform's and the
// arm's positions (p_b, theta, q) and the end effector's penetration y_e, relative to the largest.
//
// Limits: the input delay of SimulationOptions must be 0 (a delay line would add states), and the
// mission's joints must hold (no eq. (42) or random motion, no sweep): otherwise there is no operating point.
#include <Eigen/Dense>
#include <array>
#include <complex>
#include <string>
#include <utility>
#include <vector>

#include "amcgen/control/controllers.h"
#include "amcgen/sim/scenario.h"
#include "amcgen/sim/simulator.h"
#include "amcgen/synthesis/impedance_design.h"

namespace amcgen {

struct ContactMode {
  std::complex<double> z;     ///< eigenvalue of Phi
  std::complex<double> s;     ///< ln(z) / T, 1/s
  double frequency_hz = 0.0;  ///< |Im s| / (2 pi)
  /// Largest entries of the eigenvector over the named position-like states and y_e, as |v_i| / max,
  /// largest first, those >= 0.05.
  std::vector<std::pair<std::string, double>> shape;
  std::string text() const;  ///< "z = ..., s = ... 1/s (f Hz): moves y_b 1.00, phi 0.62 (rad/m), ..."
};

struct ContactOperatingPoint {
  double t = 0.0;  ///< s, the planner's time (end of the mission's motion + 1 s)
  MultibodyState plant;
  ControllerState vehicle_state, arm_state;
  Eigen::Vector3d f_wall_n = Eigen::Vector3d::Zero();  ///< contact force on the end effector, earth frame
  double penetration_m = 0.0;                          ///< y_e - y_wall
  Eigen::Vector4d u_b = Eigen::Vector4d::Zero();
  std::array<double, kMaxArmDof> tau{};
  std::size_t arm_dof = 0;   ///< entries of q and tau in use
  std::uint32_t status = 0;  ///< the composite controller's StatusBit flags at x*
  bool held = false;         ///< the planner held its last reachable reference
  double residual = 0.0;     ///< |F(x*) - x*|_inf
  int iterations = 0;        ///< Newton iterations
};

struct ContactStability {
  std::string scenario;
  bool found = false;        ///< an operating point in contact was found (else `why`)
  bool stable = false;       ///< found, rho < 1 and holds_input
  double u_max = 0.0;        ///< max |u_b| at the operating point
  bool holds_input = false;  ///< u_max <= kHoldInputFraction (impedance_design.h): authority left to regulate
  std::string why;           ///< one line: the verdict with its numbers
  ContactOperatingPoint op;
  std::vector<std::string> names;  ///< of x's entries
  Eigen::MatrixXd Phi;             ///< dF/dx at x*
  Eigen::VectorXcd z;              ///< eigenvalues, by |z| descending
  double rho = 0.0;
  std::vector<ContactMode> modes;  ///< the slowest (largest |z|) distinct modes, at most 4
};

/// The analysis above for scenario `sc` (with a wall: in contact; without: hovering) flown by `vehicle` and `arm`
/// (their states are overwritten; they are left at the operating point). Does not throw on a loop that finds no
/// operating point: found = false with the reason. Throws std::invalid_argument when options.input_delay_s != 0, the
/// plant is not the nonlinear one, or the joints or inputs keep moving (joint motion other than hold, a sweep).
ContactStability contact_stability(const Plant& plant, const Scenario& sc, VehicleController& vehicle,
                                   ArmController& arm, const SimulationOptions& options);

/// `amcgen design`'s use: contact_stability on the spec's `contact` scenario with `vehicle` and
/// ImpedanceController(d.gains), stored in d.stability; appends the checks "contact operating point
/// within the platform's hold limit" (found and holds_input) and "coupled loop stable in contact (rho < 1)"
/// (found and rho < 1, the slowest mode with its shape in the why) and folds them into d.pass.
void add_contact_stability(ImpedanceDesign& d, const Spec& spec, VehicleController& vehicle,
                           const std::string& vehicle_name);

/// `amcgen design`'s report of scenario 3 at the paper's geometry (the shipped `approach-contact-paper`:
/// the wall at +1.8 m, the reference 1 cm behind it, the stop 0.2 m short; issue 13): the same analysis,
/// stored in d.paper_geometry, reported and not a check (the design's own contact is the `contact`
/// scenario's). When the operating point needs more than kHoldInputFraction of an input, the report says
/// how much more authority holding it would take (u_max / kHoldInputFraction).
void add_paper_geometry(ImpedanceDesign& d, const Spec& spec, VehicleController& vehicle,
                        const std::string& vehicle_name);

}  // namespace amcgen
