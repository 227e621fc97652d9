#pragma once
// The motion planner of Fig. 3 (paper Section 3.1): from an end-effector reference to the
// platform's and the arm's references, and the arm's inverse kinematics.
#include <Eigen/Dense>
#include <array>
#include <optional>
#include <string>

#include "amcgen/control/controllers.h"
#include "amcgen/model/arm_model.h"
#include "amcgen/model/multibody.h"
#include "amcgen/sim/scenario.h"

namespace amcgen {

struct IkResult {
  std::array<double, kMaxArmDof> q{};
  double residual = 0.0;  ///< ||p_e(q) - p_target||, m
  bool reachable = false; ///< residual <= tol with q inside the joint ranges
  std::string why;        ///< when not reachable
};

/// Joint angles that put the end effector at ^b p_target (body frame), by damped least squares
/// (Nakamura & Hanafusa 1986; Wampler 1986): dq = J^T (J J^T + lambda^2 I)^-1 e, each iterate
/// clamped to [q_min, q_max], started from q_guess (and, when that descent stalls, from a fixed 3^dof grid of poses). lambda grows as the manipulability
/// sqrt(det(J J^T)) falls, so the iteration crosses singular poses (the straight elbow q3 = 0)
/// without blowing up. Never clips silently: an unreachable target returns reachable = false
/// with the closest pose found and the reason.
IkResult inverse_kinematics(const ArmModel& arm, const Eigen::Vector3d& p_target,
                            const std::array<double, kMaxArmDof>& q_guess, double tol = 1e-6);

/// The split of an earth-frame end-effector reference p_{e,d} into the platform's and the arm's
/// (Fig. 3): with the platform level at hover and heading psi_d, and the arm in the working pose
/// ^b p_{e,d} = p_e_b,
///   p_{b,d} = p_{e,d} - R_z(psi_d) ^b p_{e,d}.
struct PlatformArmSplit {
  Eigen::Vector3d p_b_d = Eigen::Vector3d::Zero();    ///< platform reference, earth frame
  double psi_d = 0.0;
  Eigen::Vector3d p_e_d_b = Eigen::Vector3d::Zero();  ///< ^b p_{e,d}
  std::array<double, kMaxArmDof> q{};                 ///< joint angles of the working pose
};

/// The split above. Throws std::domain_error with inverse_kinematics' why when p_e_b cannot be
/// reached inside the joint ranges: an unreachable reference is refused, never clipped.
PlatformArmSplit split_end_effector_reference(const ArmModel& arm, const Eigen::Vector3d& p_e_d_n, double psi_d,
                                              const Eigen::Vector3d& p_e_b,
                                              const std::array<double, kMaxArmDof>& q_guess);

/// What the planner hands the two controllers for one control period.
struct Plan {
  VehicleReference vehicle;
  ArmReference arm;
  const char* phase = "track";  ///< track | hold | approach | extend
  bool arm_reachable = true;    ///< false: this period's arm reference was out of reach (the last reachable one is held)
};

/// The motion planner of Fig. 3 for a scenario, one plan() per control period (stateful: the
/// approach of scenario 3 switches phase once).
///
///  - Platform steps and joint motion (Sec. 3.4.1, scenarios 1-2): p_{b,d}, psi_d from the steps;
///    joint references from the motion, and the body-frame end-effector reference from them by
///    eqs. (6)-(8): ^b p_{e,d} = p_e(q_d), ^b p'_{e,d} = J_eb q'_d, ^b p''_{e,d} = J_eb q''_d + J'_eb q'_d.
///  - An end-effector ramp (Sec. 3.4.2): the ramp, placed at the platform's reference, is the
///    earth-frame end-effector target p_{e,d} = p_{b,d} + R_z(psi_d) ramp(t) ("the end effector
///    references ... remain stationary"), and the arm's reference compensates the platform's drift:
///      ^b p_{e,d} = R_nb(Phi)^T (p_{e,d} - p_b)   (Phi, p_b measured),
///    so that the end effector holds its earth-frame target (Sec. 4.3: "the manipulator controller
///    could compensate for the deviation caused by the floating platform"), with its rate
///      ^b p'_{e,d} = R_nb(Phi)^T p'_{e,d} - v_b - omega_b x ^b p_{e,d}   (v_b, omega_b measured);
///    the acceleration feed-forward ^b p''_{e,d} is the ramp's own (the platform's acceleration is
///    not measured).
///  - The approach of scenario 3 (Sec. 4.3): the working pose is
///      ^b p_{e,w} = [x_h, y_h + distance, arm_height_b]   (^b p_h = [x_h, y_h, z_h], the hanging pose q0),
///    split_end_effector_reference gives the stop p_{b,d}; the platform flies there along a
///    rest-to-rest cubic of duration max(2 s, 1.5 |p_{b,d} - p_0| / kApproachSpeed) with the arm
///    hanging (phase approach), until it is within kArrivalTolerance of the stop and slower than
///    kArrivalSpeed; then it
///    hovers and the arm extends to ^b p_{e,w} along a 2 s cubic (phase extend), compensating the
///    drift as above.
/// A task-space arm reference also carries joint angles q_d by inverse kinematics (warm-started
/// from the last period), which the joint-space controllers track. A run-time reference out of reach (drift compensation beyond the
/// workspace) is not clipped silently: arm_reachable turns false and the last reachable reference
/// is held; refusals() counts those periods.
/// The constructor refuses (std::invalid_argument naming the scenario file and key, with
/// inverse_kinematics' why) a ramp target or working pose outside the joint ranges.
class MotionPlanner {
 public:
  static constexpr double kApproachSpeed = 0.15;  ///< m/s, peak speed of the approach flight (assumption)
  static constexpr double kRunTimeReachTolerance = 1e-4;  ///< m, the per-period reachability check
  /// The platform has arrived when it is this close to the stop (m) and this slow (m/s): within 5 cm
  /// it was still drifting toward the wall when the arm touched it, and the roll input saturated.
  static constexpr double kArrivalTolerance = 0.02;
  static constexpr double kArrivalSpeed = 0.02;

  MotionPlanner(const ArmModel& arm, const Scenario& sc);
  Plan plan(const Sensors& s);

  /// Approach scenarios: when the platform had arrived and the arm began to extend (-1 before).
  double approach_done_s() const { return approach_done_s_; }
  long refusals() const { return refusals_; }
  const Eigen::Vector3d& approach_platform() const { return approach_platform_; }
  const Eigen::Vector3d& working_pose_b() const { return working_b_; }

 private:
  ArmModel arm_;
  Scenario sc_;
  Eigen::Vector3d home_b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d working_b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d approach_platform_ = Eigen::Vector3d::Zero();
  std::optional<EndEffectorRamp> extension_;
  std::optional<EndEffectorRamp> flight_;  // the approach flight, p_0 to the stop
  double approach_done_s_ = -1.0;
  std::array<double, kMaxArmDof> q_ik_{};
  ArmReference last_reachable_;
  long refusals_ = 0;
};

}  // namespace amcgen
