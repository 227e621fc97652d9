#pragma once
// The interface between the simulator (or the flight runtime) and the controllers (paper Fig. 3).
// A controller is sampled: the simulator calls update() once per control period with what the
// flight computer measures, and holds the returned command until the next call.
#include <Eigen/Dense>
#include <array>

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

/// The platform controller: returns u_b, the normalised input deviation from trim (eq. (4)).
class VehicleController {
 public:
  virtual ~VehicleController() = default;
  virtual Eigen::Vector4d update(const Sensors& s, const VehicleReference& r) = 0;
  /// Diagnostics for logs (for example the disturbance estimate mu_hat); empty by default.
  virtual Eigen::VectorXd diagnostics() const { return Eigen::VectorXd(); }
};

/// The arm controller: returns joint torques.
class ArmController {
 public:
  virtual ~ArmController() = default;
  virtual std::array<double, kMaxArmDof> update(const Sensors& s, const ArmReference& r) = 0;
};

}  // namespace amcgen
