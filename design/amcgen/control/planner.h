#pragma once
// The motion planner of Fig. 3 (paper Section 3.1): the mission's phases and trajectories, the split
// of an end-effector reference into the platform's and the arm's, and the arm's inverse kinematics.
// It runs in the flight runtime beside the composite controller: plan() allocates nothing, throws
// nothing and runs in bounded time (kRunTimeIkIterations); the constructor does the static checks.
#include <Eigen/Dense>
#include <array>
#include <optional>
#include <string>

#include "amcgen/control/arm_reference.h"
#include "amcgen/control/controllers.h"
#include "amcgen/control/kinematics.h"
#include "amcgen/control/mission.h"
#include "amcgen/model/arm_model.h"

namespace amcgen {

struct IkResult {
  std::array<double, kMaxArmDof> q{};
  double residual = 0.0;  ///< ||p_e(q) - p_target||, m
  bool reachable = false; ///< residual <= tol with q inside the joint ranges
  std::string why;        ///< when not reachable
};

/// One damped-least-squares descent (Nakamura & Hanafusa 1986; Wampler 1986) from q, in place:
///   dq = J^T (J J^T + (lambda^2 + 1e-12) I)^-1 e,  e = p_target - p_e(q),
/// scaled to at most 0.5 rad per joint and clamped to [q_min, q_max], for at most max_iterations
/// iterates or until |e| <= tol. lambda^2 = lambda_max^2 (1 - w / w0)^2 below the manipulability
/// w0 = 1e-3 m^3 (w = sqrt(det(J J^T))), lambda_max = 0.05 m, so the iteration crosses singular poses
/// (the straight elbow q3 = 0) without blowing up. Returns the final |e| (m); *iterations (if given)
/// counts the iterates taken. No heap, no exceptions (q has dof entries, finite).
double ik_descent(const ArmModel& arm, const Eigen::Vector3d& p_target, JointVector& q, double tol, int max_iterations,
                  int* iterations = nullptr);

/// Joint angles that put the end effector at ^b p_target (body frame): ik_descent from q_guess
/// (200 iterates), and, when that stalls, from a fixed 3^dof grid of poses (1/4, 1/2, 3/4 of each
/// range), keeping the closest. Never clips silently: an unreachable target returns
/// reachable = false with the closest pose found and the reason. For the static checks (design time
/// and the planner's constructor): up to 28 x 200 iterates.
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

/// The planner's phases: track (platform steps with joint motion or an end-effector ramp), approach
/// (scenario 3's flight with the arm hanging), extend (scenario 3's arm extension).
enum class PlannerPhase { track, approach, extend };
const char* phase_name(PlannerPhase p);  ///< "track", "approach", "extend"

/// The motion planner of Fig. 3 for a mission, one plan() per control period (stateful: the
/// approach of scenario 3 switches phase once).
///
///  - Platform steps and joint motion (Sec. 3.4.1, scenarios 1-2): p_{b,d}, psi_d from the steps;
///    joint references from the motion, and the body-frame end-effector reference from them by
///    eqs. (6)-(8): ^b p_{e,d} = p_e(q_d), ^b p'_{e,d} = J_eb q'_d, ^b p''_{e,d} = J_eb q''_d + J'_eb q'_d
///    (ArmTargetFrame::body).
///  - An end-effector ramp (Sec. 3.4.2): the ramp, placed at the platform's reference, is the
///    earth-frame end-effector target p_{e,d} = p_{b,d} + R_z(psi_d) ramp(t) ("the end effector
///    references ... remain stationary"), with rate p'_{e,d} = v_{b,d} + R_z(psi_d) ramp'(t) and the ramp's own
///    acceleration as the body-frame feed-forward (ArmTargetFrame::earth): the composite controller turns it into
///    the body-frame reference each period with the measured pose (arm_reference.h, body_frame_reference).
///  - The approach of scenario 3 (Sec. 4.3): the working pose is
///      ^b p_{e,w} = [x_h, y_h + distance, arm_height_b]   (^b p_h = [x_h, y_h, z_h], the hanging pose q0),
///    split_end_effector_reference gives the stop p_{b,d}; the platform flies there along a
///    rest-to-rest cubic of duration max(2 s, 1.5 |p_{b,d} - p_0| / kApproachSpeed) with the arm
///    hanging (phase approach), until it is within kArrivalTolerance of the stop and slower than
///    kArrivalSpeed; then it hovers and the arm extends to ^b p_{e,w} along a 2 s cubic (phase extend),
///    an earth-frame target as above.
/// An earth-frame target also carries joint angles q_d, by a warm-started ik_descent on this period's
/// body-frame reference, which the joint-space controllers track. The run-time budget is
/// kRunTimeIkIterations iterates and no grid restarts; the descent starts where the previous period's
/// stopped (its solution, or after a refusal its last iterate), so a solve that needs more than one
/// budget is spread over several periods. A reference that the descent does not reach to
/// kRunTimeReachTolerance (drift compensation beyond the workspace, or a solve still under way) is not
/// clipped silently: the last reachable body-frame reference is held (PeriodReference::held,
/// ArmTargetFrame::body) and refusals() counts those periods.
/// A period whose measurement (p_n, Phi, v_b, w_b, t) is not finite returns the last period's reference
/// and changes no state.
/// The constructor refuses (std::invalid_argument naming the mission's file and key, with
/// inverse_kinematics' why) a ramp target or working pose outside the joint ranges, a mission with
/// both a ramp and an approach, an empty platform list, or an arm with more than kMaxArmDof joints.
class MotionPlanner {
 public:
  static constexpr double kApproachSpeed = 0.15;  ///< m/s, peak speed of the approach flight (assumption)
  static constexpr double kRunTimeReachTolerance = 1e-4;  ///< m, the per-period reachability check
  /// The per-period descent's budget. From the last period's solution the descent reaches 1e-4 m in
  /// 0-2 iterates (a period moves the target by at most a few mm: 0.15 m/s at 400 Hz is 0.4 mm), so 30
  /// is 15 times the usual need and bounds the period at 30 kinematic passes (a few us). The slow case
  /// is the straight-elbow singularity (the hanging q0) with a radial error, which lies in the null
  /// space of J^T: there the descent needs up to a few hundred iterates, which the continuation
  /// spreads over periods (the old per-period 200 iterates with 27 grid restarts cost up to 2 ms).
  static constexpr int kRunTimeIkIterations = 30;
  /// The platform has arrived when it is this close to the stop (m) and this slow (m/s): within 5 cm
  /// it was still drifting toward the wall when the arm touched it, and the roll input saturated.
  static constexpr double kArrivalTolerance = 0.02;
  static constexpr double kArrivalSpeed = 0.02;

  MotionPlanner(const ArmModel& arm, PlannerConfig config);
  PeriodReference plan(const Sensors& s);

  PlannerPhase phase() const { return phase_; }
  /// Approach missions: when the platform had arrived and the arm began to extend (-1 before).
  double approach_done_s() const { return approach_done_s_; }
  long refusals() const { return refusals_; }
  const Eigen::Vector3d& approach_platform() const { return approach_platform_; }
  const Eigen::Vector3d& working_pose_b() const { return working_b_; }
  const PlannerConfig& config() const { return cfg_; }

 private:
  PeriodReference joint_space(const Sensors& s, const VehicleReference& v) const;

  ArmModel arm_;
  PlannerConfig cfg_;
  Eigen::Vector3d home_b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d working_b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d approach_platform_ = Eigen::Vector3d::Zero();
  EndEffectorRamp flight_;                   // the approach flight, p_0 to the stop
  std::optional<EndEffectorRamp> extension_;
  PlannerPhase phase_ = PlannerPhase::track;
  double approach_done_s_ = -1.0;
  JointVector q_ik_;
  PeriodReference last_reachable_, last_;
  long refusals_ = 0;
};

}  // namespace amcgen
