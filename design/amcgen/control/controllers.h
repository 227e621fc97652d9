#pragma once
// The interface between the simulator (or the flight runtime) and the controllers (paper Fig. 3).
// A controller is sampled: the simulator calls update() once per control period with what the
// flight computer measures, and holds the returned command until the next call.
//
// Flight-code rules (the whole of control/): update() allocates nothing, throws nothing and runs in
// bounded time; everything a controller needs is checked and precomputed in its constructor, which
// may throw std::invalid_argument. update() assumes finite inputs: CompositeController checks them
// (and the outputs) and calls revert() when an output is not finite (composite_controller.h).
#include <Eigen/Dense>
#include <array>
#include <cstdint>

#include "amcgen/model/arm_model.h"

namespace amcgen {

/// What the flight computer measures (paper Section 4.1: motion capture for position, IMU for
/// attitude and rates, servo feedback for the joints). "All the state variables are measurable" (Sec. 3.2).
struct Sensors {
  double t = 0.0;
  Eigen::Vector3d p_n = Eigen::Vector3d::Zero();    ///< platform position, earth frame (NED), m
  Eigen::Vector3d Phi = Eigen::Vector3d::Zero();    ///< ZYX Euler angles phi, theta, psi, rad
  Eigen::Vector3d v_b = Eigen::Vector3d::Zero();    ///< body-frame velocity u, v, w, m/s
  Eigen::Vector3d w_b = Eigen::Vector3d::Zero();    ///< body rates p, q, r, rad/s
  std::array<double, kMaxArmDof> q{}, qd{};         ///< joint angles and rates
};

/// References of the platform (eq. (22)'s zeta_{b,d} comes from these through the outer PD loop).
struct VehicleReference {
  Eigen::Vector3d p_d = Eigen::Vector3d::Zero();    ///< desired position, earth frame
  Eigen::Vector3d v_d = Eigen::Vector3d::Zero();    ///< desired velocity (feed-forward), earth frame
  double psi_d = 0.0;                               ///< desired yaw, rad
};

/// References of the arm: joint space (PID) and/or the end effector in the body frame (impedance, eq. (38)).
struct ArmReference {
  std::array<double, kMaxArmDof> q_d{}, qd_d{}, qdd_d{};
  Eigen::Vector3d p_e_d = Eigen::Vector3d::Zero();  ///< ^b p_{e,d}
  Eigen::Vector3d pd_e_d = Eigen::Vector3d::Zero();
  Eigen::Vector3d pdd_e_d = Eigen::Vector3d::Zero();
};

/// The bits of ControlOutput::status (composite_controller.h documents when each is set).
enum StatusBit : std::uint32_t {
  kStatusNonFiniteInput = 1u << 0,   ///< a measurement or reference was not finite: outputs zeroed, states held
  kStatusNonFiniteOutput = 1u << 1,  ///< a computed output was not finite: outputs zeroed, states held
  kStatusUbSaturated = 1u << 2,      ///< some u_b channel was clipped to [-1, 1]
  kStatusTauSaturated = 1u << 3,     ///< some joint torque was clipped to its servo's tau_max
  kStatusMuHatOnBoundary = 1u << 4,  ///< the projection of eqs. (19)-(20) was active (mu_hat at |mu_hat| ~ M)
  kStatusArmDamped = 1u << 5,        ///< the impedance law's J^# was damped (manipulability below w0)
  kStatusArmRefHeld = 1u << 6,       ///< the planner held the last reachable arm reference (out of reach)
};

/// Most entries a controller's diagnostics vector may have (mu_hat of the 9-state eta_b).
constexpr int kMaxDiagnostics = 9;
using Diagnostics = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDiagnostics, 1>;

/// Most entries of a controller's dynamic state (the adaptive law's eta_hat and mu_hat, 9 each, and its
/// two filter states, at most 32 each; a joint PID's integrals and previous errors).
constexpr int kMaxControllerState = 96;
using ControllerState = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxControllerState, 1>;

/// The platform controller: returns u_b, the normalised input deviation from trim (eq. (4)).
class VehicleController {
 public:
  virtual ~VehicleController() = default;
  /// One period: computes u_b and advances the controller's state.
  virtual Eigen::Vector4d update(const Sensors& s, const VehicleReference& r) = 0;
  /// Restores the state from before the last update() (a no-op for a stateless controller): the
  /// composite controller's answer to a non-finite output.
  virtual void revert() = 0;
  /// StatusBit flags of the last update() (0 by default).
  virtual std::uint32_t status() const { return 0; }
  /// Diagnostics for logs (for example the disturbance estimate mu_hat); empty by default.
  virtual Diagnostics diagnostics() const { return Diagnostics(); }
  /// The controller's dynamic state as one vector (empty for a static law) and its inverse: what the
  /// design-time linearisation of the sampled closed loop perturbs (sim/contact_stability.h), and
  /// what a runtime would save for a warm restart. set_state() ignores a vector of another size than
  /// state()'s. Not for the per-step path.
  virtual ControllerState state() const { return ControllerState(); }
  virtual void set_state(const ControllerState&) {}
};

/// The arm controller: returns joint torques.
class ArmController {
 public:
  virtual ~ArmController() = default;
  virtual std::array<double, kMaxArmDof> update(const Sensors& s, const ArmReference& r) = 0;
  /// As VehicleController::revert.
  virtual void revert() = 0;
  /// StatusBit flags of the last update() (0 by default).
  virtual std::uint32_t status() const { return 0; }
  /// As VehicleController::state.
  virtual ControllerState state() const { return ControllerState(); }
  virtual void set_state(const ControllerState&) {}
};

}  // namespace amcgen
