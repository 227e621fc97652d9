#pragma once
// The bound M on the arm's disturbance of the hover model (paper Section 3.2): mu_m(t) of
// eq. (4) lies in {||mu_m||_2 < M}, and the projection operator of eq. (19) keeps the
// disturbance estimate inside that set. The paper estimates M "by the arm dynamics acting on
// the vehicle and multiplied by a relaxation factor of 1.2, supposing that the arm extends to
// its extreme position while the joint has maximum acceleration".
//
// The disturbance. Eq. (4) adds mu_m to the state derivative of eta_b = [u v w p q r phi theta
// psi] (body velocities, body rates, Euler angles). Linearising eq. (3) about hover, the arm's
// force enters v_dot divided by m_b and its moment enters omega_dot through I_b^-1; the part of
// the arm's wrench that is there at hover (the trim wrench of the arm at rest in the trim pose
// q_trim, which the identified model and its trim input already contain) is no disturbance:
//   mu_m = [ (f_arm - f_trim) / m_b ;  I_b^-1 (n_arm - n_trim) ;  0_3 ],   9 x 1,
// f_arm, n_arm the force and the moment about O_b that the arm exerts ON the platform, in
// Sigma_b (amcgen/arm_dynamics.h: rne), for a level platform at rest (g_b = (0, 0, g)), and
// (f_trim, n_trim) = the same at (q_trim, qd = 0, qdd = 0). The Euler-angle rows are zero: the
// arm does not act on the kinematics of eq. (1).
//
// The worst case. By default the joints are at rest (qd = 0): the paper's case is the arm at an
// extreme position while the joints accelerate hardest, i.e. reversing at a limit, where the
// speed is zero. At qd = 0, mu_m is affine in qdd (rne is linear in qdd), so ||mu_m||_2 is
// convex in qdd and its maximum over the box |qdd_i| <= qdd_max_i is attained at one of the
// 2^dof vertices qdd_i = +-qdd_max_i: enumerating the sign patterns is exact, not a sample.
// Over q the maximum is searched in the joint box [q_min, q_max] by a global method (NLopt
// GN_DIRECT_L, Jones, Perttunen & Stuckman 1993, Gablonsky & Kelley 2001) per sign pattern,
// each followed by a local polish (LN_BOBYQA, Powell 2009) from its best point; all 2^dof box
// corners (the extreme poses) are evaluated too, and the best corner of each pattern polished. Options can add the joint speeds |qd_i| <= qd_max_i as
// further search variables (then the velocity-product forces enter; mu_m is quadratic in qd).
#include <Eigen/Dense>

#include "amcgen/model/arm_model.h"
#include "amcgen/model/spatial.h"
#include "amcgen/model/spec.h"

namespace amcgen {

using Vector9d = Eigen::Matrix<double, 9, 1>;

/// The result of disturbance_bound.
struct DisturbanceBound {
  double M = 0.0;           ///< relaxation * max_norm: the bound of eqs. (19) and (24)
  double max_norm = 0.0;    ///< largest ||mu_m||_2 found
  double relaxation = 1.0;  ///< the factor applied (paper: 1.2)
  Eigen::VectorXd q_worst;    ///< dof, rad: the maximising pose
  Eigen::VectorXd qdd_worst;  ///< dof, rad/s^2: the maximising accelerations, each +-qdd_max_i
  Eigen::VectorXd qd_worst;   ///< dof, rad/s: the maximising speeds (zero unless searched)
  Vector9d mu_worst = Vector9d::Zero();  ///< mu_m at (q_worst, qd_worst, qdd_worst)
  int evaluations = 0;        ///< number of mu_m evaluations (rne calls) the search used
};

/// Search budget of disturbance_bound. With the defaults the paper arm's search takes about
/// 1.3 x 10^4 evaluations (~50 ms at -O1); its maximum is already reached, to all printed
/// digits, with a global budget of 100 per pattern, so the default leaves a wide margin.
struct DisturbanceBoundOptions {
  int global_evaluations = 1500;   ///< GN_DIRECT_L budget per sign pattern, >= 1
  int polish_evaluations = 400;    ///< LN_BOBYQA budget per polish start, >= 1
  double polish_xtol_rel = 1e-10;  ///< LN_BOBYQA relative tolerance on the variables, > 0
  bool include_joint_speed = false;  ///< also search |qd_i| <= qd_max_i (2 dof variables)
};

/// Eq. (4)'s arm disturbance for a level platform at rest:
///   mu_m = [ (f_arm(q, qd, qdd) - f_arm(q_trim, 0, 0)) / m_b ;
///            I_b^-1 (n_arm(q, qd, qdd) - n_arm(q_trim, 0, 0)) ;  0_3 ],
/// f_arm, n_arm from rne with BaseMotion{} and g_b = (0, 0, g). Units: m/s^2 and rad/s^2.
/// q, qd, qdd, q_trim: dof each (rad, rad/s, rad/s^2); m_b kg; I_b kg m^2 (body axes, about
/// the platform's centre of mass); g m/s^2. At q = q_trim, qd = qdd = 0 the result is exactly 0.
/// Throws std::invalid_argument when a vector has the wrong length or is not finite, m_b is
/// not finite and positive, I_b is not finite, symmetric and positive definite, g is not
/// finite and >= 0, or the arm is bad (see arm_dynamics.h).
Vector9d arm_disturbance_static(const ArmModel& arm, double m_b, const Eigen::Matrix3d& I_b,
                                const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                const Eigen::VectorXd& qdd, const Eigen::VectorXd& q_trim,
                                double g);

/// Section 3.2's bound: M = relaxation * max ||mu_m(q, qd, qdd)||_2 over q_min <= q <= q_max,
/// qdd_i = +-qdd_max_i (all 2^dof sign patterns) and qd = 0 (or |qd_i| <= qd_max_i with
/// options.include_joint_speed), mu_m as in arm_disturbance_static. The maximum is a search
/// result (see the header comment): a lower estimate of the true maximum, to the polish
/// tolerance when the global stage found the right basin.
/// Throws std::invalid_argument for the inputs arm_disturbance_static rejects, a relaxation
/// that is not finite and >= 1, a joint with q_min >= q_max or a negative or non-finite
/// qdd_max (or qd_max, when searched), a non-positive budget or tolerance, or dof > 8 (the
/// 4^dof corner evaluations).
DisturbanceBound disturbance_bound(const ArmModel& arm, double m_b, const Eigen::Matrix3d& I_b,
                                   const Eigen::VectorXd& q_trim, double relaxation, double g,
                                   const DisturbanceBoundOptions& options = {});

/// The same two with mu_m the accelerations of the rigid body eq. (5) describes when it is the whole
/// vehicle (hover_model.identified_on: vehicle): mu_m = [a_v; a_omega; 0_3] with
/// M_id [a_omega; a_v] = [n_arm - n_trim; f_arm - f_trim], M_id (6 x 6) the body's spatial inertia about
/// the body origin, [angular; linear] (amcgen/model/vehicle_model.h: identified_inertia). Throws as above
/// (with m_b = M_id(5, 5), I_b its rotational block), and when M_id is not symmetric positive definite.
Vector9d arm_disturbance_static(const ArmModel& arm, const Matrix6d& M_id, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd, const Eigen::VectorXd& q_trim,
                                double g);
DisturbanceBound disturbance_bound(const ArmModel& arm, const Matrix6d& M_id, const Eigen::VectorXd& q_trim,
                                   double relaxation, double g, const DisturbanceBoundOptions& options = {});

/// The paper's hover trim pose q0 = [0, 90, 0] deg (Section 3.4.1), in rad.
Eigen::VectorXd paper_trim_pose();

/// disturbance_bound with the spec's arm, vehicle.m_b, vehicle.I_b (and the composite inertia at q_trim
/// when hover_model.identified_on is vehicle), adaptive.bound_relaxation and frames.gravity. Throws as disturbance_bound (e.g. q_trim's length is not the arm's dof).
DisturbanceBound disturbance_bound(const Spec& spec, const Eigen::VectorXd& q_trim = paper_trim_pose(),
                                   const DisturbanceBoundOptions& options = {});

}  // namespace amcgen
