#pragma once
// The planner's reference for one control period (what the motion planner hands the composite
// controller; the generated C ABI mirrors it field by field), and the per-period function that turns
// an earth-frame end-effector target into the arm's body-frame reference (Sec. 3.4.2, Sec. 4.3).
#include <Eigen/Dense>
#include <array>
#include <cstdint>

#include "amcgen/control/controllers.h"
#include "amcgen/model/arm_model.h"

namespace amcgen {

/// The frame of PeriodReference's end-effector reference.
enum class ArmTargetFrame : std::uint8_t {
  body,   ///< ^b p_{e,d}, ^b pd_{e,d}, ^b pdd_{e,d}: used as they are (joint motion; a held reference)
  earth,  ///< p_{e,d}^n, pd_{e,d}^n (earth frame) and ^b pdd_{e,d}: through body_frame_reference each period
};

/// One period's references. q_d, qd_d, qdd_d are the joint-space references of the joint controllers
/// (for an earth-frame target, q_d is the planner's inverse kinematics of this period's body-frame
/// reference, and qd_d = qdd_d = 0).
struct PeriodReference {
  VehicleReference vehicle;
  ArmTargetFrame frame = ArmTargetFrame::body;
  Eigen::Vector3d p_e_d = Eigen::Vector3d::Zero();    ///< m, in `frame`
  Eigen::Vector3d pd_e_d = Eigen::Vector3d::Zero();   ///< m/s, in `frame`
  Eigen::Vector3d pdd_e_d = Eigen::Vector3d::Zero();  ///< m/s^2, body frame (the platform's acceleration is not measured)
  std::array<double, kMaxArmDof> q_d{}, qd_d{}, qdd_d{};
  bool held = false;  ///< the planner held the last reachable reference (kStatusArmRefHeld)
};

/// The per-period function: the body-frame image of an earth-frame target at the measured pose,
///   ^b p_{e,d}  = R_nb(Phi)^T (p_{e,d}^n - p_b),
///   ^b pd_{e,d} = R_nb(Phi)^T pd_{e,d}^n - v_b - omega_b x ^b p_{e,d},
/// so that the end effector holds its earth-frame target against the platform's drift (Sec. 4.3:
/// "the manipulator controller could compensate for the deviation caused by the floating platform").
/// The rate is d/dt of the first line along the measured motion: without v_b in it the damping
/// K_D (pd_d - pd_e) of eq. (38) would push the end effector into the wall whenever the platform
/// drifts toward it. Uses s.p_n, s.Phi, s.v_b, s.w_b. No heap, no exceptions.
void body_frame_reference(const Eigen::Vector3d& p_e_d_n, const Eigen::Vector3d& pd_e_d_n, const Sensors& s,
                          Eigen::Vector3d& p_e_d_b, Eigen::Vector3d& pd_e_d_b);

/// The arm controllers' reference of a period: r's joint references, and its end-effector reference in
/// the body frame (body_frame_reference for ArmTargetFrame::earth, as it is for body).
ArmReference arm_reference(const PeriodReference& r, const Sensors& s);

}  // namespace amcgen
