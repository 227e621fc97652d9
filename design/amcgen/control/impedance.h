#pragma once
// The position-based impedance law of the arm (paper Section 3.3, eqs. (38)-(40)), made robust
// to kinematic singularities by a damped least-squares inverse of the Jacobian.
//
// Frames as in arm_kinematics.h: ^b p_e is the end effector in the body frame Sigma_b, and
// J = J_eb(q) of eq. (7) maps joint rates to its body-frame velocity, ^b pd_e = J qd. The law
// needs a 3-DOF arm so that J is square (eq. (39) inverts it).
//
// Inertia. The plant's joint-space inertia is M = M_m(q) + diag(armature): the reflected servo
// rotor inertia ArmLink::armature adds to the diagonal (as multibody.h and the simulator have it).
// Every "M" below is that sum. It is constant, so C_m (the Christoffel matrix of M_m) is also the
// Coriolis matrix of M.
//
// Base motion. Like the paper, the law treats the platform as fixed apart from its attitude,
// which enters through gravity, g_b = ^nR_b(Phi_b)^T [0 0 g]: the platform's own accelerations
// are what the adaptive controller of Section 3.2 compensates, and appear here as disturbances.
//
// Flight code: ImpedanceController::update and impedance_torque_core allocate nothing and throw
// nothing (kinematics.h, newton_euler.h); the checked functions below are for design and tests.
#include <Eigen/Dense>
#include <array>
#include <cstdint>

#include "amcgen/control/controllers.h"
#include "amcgen/model/arm_model.h"

namespace amcgen {

/// The target impedance of eq. (38): stiffness K_P (N/m) and damping K_D (N s/m), both symmetric
/// positive definite (eq. (41) uses K_P as a Lyapunov weight; K_D > 0 makes (40) dissipative).
/// The paper uses K_P = 100 I, K_D = 85 I.
struct ImpedanceGains {
  Eigen::Matrix3d K_P = 100.0 * Eigen::Matrix3d::Identity();
  Eigen::Matrix3d K_D = 85.0 * Eigen::Matrix3d::Identity();
};

/// Throws std::invalid_argument, with the matrix, if K_P or K_D is not finite, not symmetric
/// (|K - K^T| > 16 eps max|K| entrywise) or not positive definite (Cholesky fails). `who` prefixes
/// the message.
void check_impedance_gains(const ImpedanceGains& gains, const char* who);

/// Damping schedule of the singularity-robust inverse (Nakamura & Hanafusa 1986).
///
/// Scale of the paper's arm (Table 2; l2 = 0.15 m, l3 = 0.16 m): |det J_eb| = l2 l3 |sin q3| r,
/// with r the end effector's distance from joint 1's axis Z_b, so the manipulability peaks at
/// about l2 l3 (l2 + l3) = 7.4e-3 m^3 and is 3.6e-3 m^3 at the contact scenario's wall-contact pose
/// ^b p_e = [0, 0.155, 0.2] m (impedance.contact_b, design/scenarios/contact.yaml). w0 = 1e-3 m^3
/// starts the damping at l2 l3 |sin q3| r < w0: |q3| < 16 deg at that reach (< 9 deg at r = 0.26 m). lambda_max = 0.05 m caps ||J^#|| <= 1 / (2 lambda) = 10 rad/m
/// at the singular poses, so a reference acceleration of 1 m/s^2 asks at most 10 rad/s^2 of
/// the joints (the servos' qdd_max). Both equal the planner's inverse-kinematics values.
struct DlsOptions {
  double w0 = 1e-3;          ///< m^3, manipulability below which damping starts; > 0
  double lambda_max = 0.05;  ///< m, damping at w = 0; > 0
};

/// The singularity-robust (damped least-squares) inverse of a 3 x n Jacobian:
///   J^# = J^T (J J^T + lambda^2 I_3)^-1,   n x 3,
///   lambda^2 = lambda_max^2 (1 - (w / w0)^2) for w < w0, else 0,   w = sqrt(det(J J^T)),
/// (Nakamura & Hanafusa, "Inverse kinematic solutions with singularity robustness for robot
/// manipulator control", ASME J. Dyn. Syst. Meas. Control 108, 1986). Continuous in J (lambda
/// is continuous in w and J J^T + lambda^2 I stays definite), bounded by ||J^#||_2 <= 1/(2 lambda)
/// near singularities, and equal to the pseudo-inverse J^+ (= J^-1 for n = 3) for w >= w0.
/// Damped, J^# is computed from the SVD J = U S V^T as V diag(s_i / (s_i^2 + lambda^2)) U^T, with
/// w = s1 s2 s3 (0 when n < 3): accurate to O(eps cond(J)) (forming J J^T would square the
/// condition number). For n = 3 the SVD has a fixed capacity (no heap; dls3 below). Undamped and square, J^-1 is formed by cofactors with w = |det J|, which is
/// as accurate there because w >= w0 bounds cond(J) <= s1^2 s2 / w0 (~30 for the paper's arm).
/// Optionally returns w (m^3 for a positional Jacobian) and lambda.
/// Throws std::invalid_argument if J has no columns or is not finite, or if w0 or lambda_max is
/// not positive and finite.
Eigen::MatrixXd dls_inverse(const Eigen::Matrix3Xd& J, const DlsOptions& options,
                            double* manipulability = nullptr, double* lambda = nullptr);

/// The task-space terms of eq. (39) at (q, qd), for diagnostics and design checks.
struct TaskSpaceTerms {
  Eigen::Matrix3d M_e;        ///< kg, task-space inertia J^#T M J^#
  Eigen::Matrix3d C_e;        ///< kg/s, J^#T (C_m - M J^# Jdot) J^#
  Eigen::Vector3d p_e;        ///< m, ^b p_e(q)
  Eigen::Vector3d pd_e;       ///< m/s, J qd
  Eigen::Matrix3d J;          ///< J_eb(q), m/rad
  Eigen::Matrix3d J_dot;      ///< dJ_eb/dt along (q, qd)
  Eigen::Matrix3d J_sharp;    ///< J^#, rad/m
  Eigen::Matrix3d M;          ///< M_m(q) + diag(armature), kg m^2
  double manipulability = 0;  ///< w = |det J|, m^3
  double lambda = 0;          ///< damping used in J^#, m
};

/// Throws std::invalid_argument unless w0 and lambda_max are positive and finite; `who` prefixes the message.
void check_dls_options(const DlsOptions& options, const char* who);

/// The 3 x 3 case of dls_inverse without checks, heap or exceptions (the flight code's): J finite,
/// options checked. Sets w and lambda.
Eigen::Matrix3d dls3(const Eigen::Matrix3d& J, const DlsOptions& options, double& w, double& lambda);

/// Eq. (39) with the singularity-robust J^# in place of J^-1 (identical for w >= w0):
///   M_e = J^#T M J^#,   C_e = J^#T (C_m(q, qd) - M J^# Jdot) J^#,   M = M_m + diag(armature).
/// M_e is the inertia the end effector shows along task directions: for w >= w0,
/// M_e = (J M^-1 J^T)^-1, and 1 / (u^T J M^-1 J^T u) is the effective mass along a unit u.
/// M_m and C_m are formed column by column from Newton-Euler passes (newton_euler.h):
/// M_m e_i = rne(q, 0, e_i; 0) and C_m(q, qd) e_i = h((qd + e_i)/2) - h((qd - e_i)/2), h(v) = rne(q, v, 0; 0),
/// the polarisation identity of the symmetric bilinear form C_m(q, v) x (see impedance_torque).
/// Throws std::invalid_argument if the arm does not have 3 joints, q or qd has the wrong size or
/// is not finite, a link is bad (see arm_dynamics.h), or the options are bad (see dls_inverse).
TaskSpaceTerms task_space_terms(const ArmModel& arm, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd, const DlsOptions& options);

/// Eq. (38), the impedance law, in joint torques (N m, 3):
///   tau = J^T (M_e pdd_d + C_e pd_d + K_D (pd_d - pd_e) + K_P (p_d - p_e)) + g_m(q, g_b),
/// with p_e = ^b p_e(q), pd_e = J qd, and g_m of arm_dynamics.h for body-frame gravity g_b
/// (g_b = R_nb(Phi_b)^T [0 0 g] gives the paper's g_m(q, Phi_b)).
///
/// Bounded form. Substituting (39) with J^-1, J^T M_e = J^T J^-T M J^-1 = M J^-1 and
/// J^T C_e = (C_m - M J^-1 Jdot) J^-1, so (38) is exactly
///   tau = M J^-1 (pdd_d - Jdot J^-1 pd_d) + C_m J^-1 pd_d
///         + J^T (K_D (pd_d - J qd) + K_P (p_d - p_e)) + g_m.
/// This routine evaluates that form with J^# for J^-1. Then only the feed-forward terms see the
/// inverse, and they stay bounded (||J^#|| <= 1/(2 lambda)) and continuous through singular
/// poses, while the feedback is the Jacobian-transpose law J^T (K_D .. + K_P ..), bounded
/// everywhere. (Putting J^# into (39) and then into (38) instead would leave a projector
/// J^T J^#T = (J^# J)^T in front of M J^#; the two agree whenever w >= w0.) Closing the loop with
/// M qdd + C_m qd + g_m = tau + J^T f_ext and J invertible gives eq. (40):
///   M_e e'' + (C_e + K_D) e' + K_P e = -f_ext,  e = p_d - p_e
/// (the paper writes f_ext for the force that the end effector applies to the environment).
///
/// Cost: M a + C_m x + g_m with a = J^# (pdd_d - Jdot x), x = J^# pd_d comes from two recursive
/// Newton-Euler passes, using that C_m(q, qd) x is a symmetric bilinear form in (qd, x)
/// (Christoffel symbols are symmetric in their last two indices): with h(v) = C_m(q, v) v,
/// C_m(q, qd) x = h((qd + x)/2) - h((qd - x)/2), so
///   M_m a + C_m x + g_m = rne(q, (qd + x)/2, a; g_b) - rne(q, (qd - x)/2, 0; 0).
/// One kinematic pass (frames, J, Jdot) shared by both Newton-Euler passes, no heap allocation:
/// ~0.55 us per call at -O2 (0.7 us at damped poses, for the SVD), against ~1.8 us for forming
/// M_e and C_e with M_m and C_m (task_space_terms).
/// Throws std::invalid_argument if the arm does not have 3 joints, a vector has the wrong size or
/// is not finite, the gains are bad (see check_impedance_gains), or the options are bad.
Eigen::Vector3d impedance_torque(const ArmModel& arm, const ImpedanceGains& gains,
                                 const DlsOptions& options, const Eigen::VectorXd& q,
                                 const Eigen::VectorXd& qd, const Eigen::Vector3d& g_b,
                                 const Eigen::Vector3d& p_d, const Eigen::Vector3d& pd_d,
                                 const Eigen::Vector3d& pdd_d);

/// impedance_torque without its checks (the flight code's): the arm has 3 good joints, the gains and
/// options are checked, every vector is finite. No heap, no exceptions. *lambda (if given) is the
/// damping used in J^# (0 when undamped).
Eigen::Vector3d impedance_torque_core(const ArmModel& arm, const ImpedanceGains& gains, const DlsOptions& options,
                                      const Eigen::Vector3d& q, const Eigen::Vector3d& qd, const Eigen::Vector3d& g_b,
                                      const Eigen::Vector3d& p_d, const Eigen::Vector3d& pd_d,
                                      const Eigen::Vector3d& pdd_d, double* lambda = nullptr);

/// Eq. (38) as a sampled arm controller: each update() evaluates impedance_torque at the
/// measured q, qd (Sensors::q, qd) and the attitude Sensors::Phi (g_b = R_nb(Phi)^T [0 0 g]),
/// against ArmReference::p_e_d, pd_e_d, pdd_e_d (body frame).
/// Beyond a joint's range [q_min, q_max] it adds the servo's position limit as a virtual stop,
///   tau_i -= kStopStiffness (q_i - q_lim,i),
/// inactive inside the range: the task-space law knows nothing of the ranges, and from the
/// straight-arm singularity (the paper's q0, with q3 = 0 at its upper limit) it can fold the elbow
/// into the mirrored branch outside them (seen in scenario 3 before this stop existed). The simulator holds the torque
/// until the next call (zero-order hold) and applies the servos' tau_max; this class does not
/// saturate. Stateless: no integrator, so no reset is needed (revert() does nothing). status() has
/// kStatusArmDamped when the last update's J^# was damped.
class ImpedanceController : public ArmController {
 public:
  /// N m/rad: ~45 rad/s on the ~0.01 kg m^2 a joint sees with its armature. No damping term: the
  /// stop's torque is then continuous where the range ends (eq. (42) drives q3 to its limit 0).
  static constexpr double kStopStiffness = 20.0;

  /// Throws std::invalid_argument if the arm does not have 3 joints, the gains or the options are
  /// bad, or gravity is not finite and >= 0 (m/s^2).
  ImpedanceController(ArmModel arm, ImpedanceGains gains, double gravity = 9.81,
                      DlsOptions dls = {});
  /// No checks (the composite controller checks the inputs): a non-finite input gives non-finite torques.
  std::array<double, kMaxArmDof> update(const Sensors& s, const ArmReference& r) override;
  void revert() override {}
  std::uint32_t status() const override { return status_; }

  const ImpedanceGains& gains() const { return gains_; }
  const DlsOptions& dls_options() const { return dls_; }

 private:
  ArmModel arm_;
  ImpedanceGains gains_;
  double gravity_;
  DlsOptions dls_;
  std::uint32_t status_ = 0;
};

}  // namespace amcgen
