#pragma once
// The coupled closed-loop simulator (paper Sections 2.2-2.4 and 3.4).
//
// Plant: the platform with the force model of vehicle_model.h and the arm as one multibody system
// (multibody.h), integrated by fixed-step RK4 at >= plant_rate_hz (the step divides the control
// period exactly). Controllers are sampled at rate_hz and their commands held (zero-order hold),
// optionally delayed by input_delay_s (rounded to plant steps); u_b is saturated to [-1, 1] and the
// joint torques to the servos' limits. The wall of eq. (14) pushes along -y of the earth frame
// while the end effector is past it, and vanishes at its time. Sensor noise, when asked for, comes
// from a seeded generator. Everything is deterministic: equal inputs give bit-identical outputs.
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "amcgen/control/composite_controller.h"
#include "amcgen/control/controllers.h"
#include "amcgen/control/planner.h"
#include "amcgen/model/arm_model.h"
#include "amcgen/model/multibody.h"
#include "amcgen/model/spec.h"
#include "amcgen/model/vehicle_model.h"
#include "amcgen/sim/scenario.h"

namespace amcgen {

struct Plant {
  ArmModel arm;
  MultibodyModel body;
  VehicleModel vehicle;
  double m_arm = 0.0;
  Eigen::Vector3d f_trim_b = Eigen::Vector3d::Zero();  ///< the arm's static force on the level platform at q0
  Eigen::Vector3d n_trim_b = Eigen::Vector3d::Zero();
  std::array<double, kMaxArmDof> q0{};  ///< the arm's pose at trim
  Eigen::LDLT<Matrix6d> M_id_ldlt;      ///< of vehicle.M_id: mu_m of eq. (4) in accelerations
};

/// The plant of a spec with the trim of a scenario's initial arm pose q0.
Plant make_plant(const Spec& spec, const std::array<double, kMaxArmDof>& q0);

/// Eq. (14) with optional damping: f_y = -k (y_e - y_wall) - c y_e_dot while y_e > y_wall, never pulling.
Eigen::Vector3d wall_force(const WallSpec& wall, double k_default, double t, const Eigen::Vector3d& p_e,
                           const Eigen::Vector3d& v_e);

/// Vehicle model (ii), the nonlinear rigid body coupled exactly to the arm (default), or (i), the
/// identified hover model of eq. (4), eta' = A_b eta + B_b u_b + mu_m, with mu_m built from the arm's
/// wrench (rne) and the arm driven by its own dynamics on the moving base. In (i) the base
/// acceleration the arm sees is the model's own A_b eta + B_b u_b (the mu_m it causes is left out
/// of it, which removes the algebraic loop at the price of a second-order coupling error). The logged
/// mu_m is the one the run's plant applies: (ii) the coupled body's, (i) eq. (4)'s own.
enum class PlantModel { nonlinear, identified };

struct SimulationOptions {
  PlantModel plant = PlantModel::nonlinear;
  double duration = 10.0;
  double rate_hz = 400.0;        ///< controller rate
  double plant_rate_hz = 1000.0; ///< minimum plant rate (the actual one is a multiple of rate_hz)
  double input_delay_s = 0.0;
  double k_wall = 10000.0;       ///< the spec's wall stiffness, used when the scenario gives none
};

SimulationOptions simulation_options(const Spec& spec, const Scenario& sc);

/// The forces on the nonlinear plant at state x with the held commands u_b, tau at time t: the
/// aerodynamics of vehicle_model.h and, when `wall` is given, eq. (14) at the end effector (k_wall the
/// spec's stiffness, used when the wall gives none). The simulator's at every RK4 stage, and the
/// contact-stability check's (contact_stability.h).
MultibodyInput plant_input(const Plant& plant, const MultibodyState& x, const Eigen::Vector4d& u_b,
                           const std::array<double, kMaxArmDof>& tau, const WallSpec* wall, double k_wall, double t);

/// One row per control period.
struct LogRow {
  double t = 0.0;
  Eigen::Vector3d p, Phi, v_b, w_b, p_d;
  double psi_d = 0.0;
  Eigen::Vector4d u_b;                       ///< applied (saturated, delayed)
  std::array<double, kMaxArmDof> q{}, q_d{}, tau{};
  Eigen::Vector3d p_e_n, p_e_b, p_e_d_b;     ///< end effector: earth frame, body frame, body-frame reference
  Eigen::Vector3d f_ext_n;                   ///< contact force on the end effector, earth frame
  Eigen::Matrix<double, 9, 1> mu_m;          ///< the arm's disturbance of eq. (4): M_id^-1 [dn; df] in eta's order
  Eigen::VectorXd diagnostics;               ///< the vehicle controller's (e.g. mu_hat)
  bool arm_reachable = true;                 ///< the planner's arm reference was inside the workspace
  std::uint32_t status = 0;                  ///< the composite controller's status word (StatusBit)
};

struct ContactStats {
  double first_impact_N = 0.0;  ///< peak |f| during the first contact
  double max_force_N = 0.0;
  int impacts = 0;              ///< separate contacts (force rising from zero)
  std::vector<double> peaks_N;  ///< peak |f| of each contact, in order (a decaying sequence is a contact that settles)
};

struct SimulationResult {
  std::vector<LogRow> log;
  ContactStats contact;
  bool diverged = false;
  std::string diverged_why;
  double wall_time_s = 0.0;
  double plant_rate_hz = 0.0;
  long plant_steps = 0;
  double approach_done_s = -1.0;  ///< approach scenarios: when the platform had arrived and the arm began to extend
  long planner_refusals = 0;      ///< control periods whose arm reference was out of reach (MotionPlanner)
};

/// Runs the scenario with the motion planner and the composite controller (vehicle and arm
/// controllers, command saturation) sampled at options.rate_hz: each period
/// ref = planner.plan(sensors), then controller.step(sensors, ref).
SimulationResult simulate(const Plant& plant, const Scenario& sc, MotionPlanner& planner,
                          PeriodController& controller, const SimulationOptions& options);
/// The same with the scenario's MotionPlanner (planner_config) and a CompositeController around the two controllers.
SimulationResult simulate(const Plant& plant, const Scenario& sc, VehicleController& vehicle, ArmController& arm,
                          const SimulationOptions& options);

/// RMSE and max |deviation| of x_b, y_b, z_b (m) and phi, theta, psi (deg) against their references
/// (phi and theta against 0), over the rows with t >= t_from.
struct ErrorMetrics {
  std::array<double, 6> rmse{}, max_abs_dev{};
};
ErrorMetrics error_metrics(const std::vector<LogRow>& log, double t_from = 0.0);
extern const std::array<const char*, 6> kErrorChannels;  ///< x_b y_b z_b phi theta psi

/// The end effector against its reference in the earth frame, p_{e,d}^n = p_b + R_nb(Phi) ^b p_{e,d}
/// (the planner's body-frame reference placed at the measured platform), over t_from <= t <= t_to:
/// RMSE and max |deviation| of x_e, y_e, z_e (m), and the final row's distance |p_e - p_{e,d}|.
struct EndEffectorMetrics {
  std::array<double, 3> rmse{}, max_abs_dev{};
  double final_error_m = 0.0;
  long rows = 0;
};
EndEffectorMetrics end_effector_metrics(const std::vector<LogRow>& log, double t_from = 0.0,
                                        double t_to = std::numeric_limits<double>::infinity());
/// The time of the first row with contact force, or -1 when there is none.
double first_contact_time(const std::vector<LogRow>& log);

}  // namespace amcgen
