#include "amcgen/control/planner.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "amcgen/model/arm_kinematics.h"

namespace amcgen {

namespace {

// One damped-least-squares descent from q (in place); returns the final |e|.
double dls_descent(const ArmModel& arm, const Eigen::Vector3d& p_target, Eigen::VectorXd& q, double tol) {
  const int n = arm.dof();
  double err = 0.0;
  for (int it = 0; it < 200; ++it) {
    const ArmKinematics k = arm_kinematics(arm, q);
    const Eigen::Vector3d e = p_target - k.p_e;
    err = e.norm();
    if (err <= tol) break;
    const Eigen::Matrix3d JJt = k.J_eb * k.J_eb.transpose();
    const double w = std::sqrt(std::max(0.0, JJt.determinant()));
    // Damping rises smoothly below a manipulability of w0 (Nakamura's rule).
    const double w0 = 1e-3, lambda_max = 0.05;
    const double lambda2 = w < w0 ? lambda_max * lambda_max * (1.0 - w / w0) * (1.0 - w / w0) : 0.0;
    const Eigen::VectorXd dq =
        k.J_eb.transpose() * (JJt + (lambda2 + 1e-12) * Eigen::Matrix3d::Identity()).ldlt().solve(e);
    const double step = std::min(1.0, 0.5 / std::max(dq.cwiseAbs().maxCoeff(), 1e-300));  // <= 0.5 rad per iterate
    q += step * dq;
    for (int i = 0; i < n; ++i) {
      const ArmLink& L = arm.links[static_cast<std::size_t>(i)];
      q(i) = std::clamp(q(i), L.q_min, L.q_max);
    }
  }
  return err;
}

}  // namespace

IkResult inverse_kinematics(const ArmModel& arm, const Eigen::Vector3d& p_target,
                            const std::array<double, kMaxArmDof>& q_guess, double tol) {
  const int n = arm.dof();
  Eigen::VectorXd q(n);
  for (int i = 0; i < n; ++i) q(i) = q_guess[static_cast<std::size_t>(i)];
  double err = dls_descent(arm, p_target, q, tol);
  // A clamped descent can stall on a range boundary short of a reachable target; then restart from
  // a fixed grid of poses (1/4, 1/2, 3/4 of each range), keeping the closest, so that "unreachable"
  // means no start found it. Deterministic; costs nothing when the warm start converges.
  if (err > tol && n > 0) {
    long starts = 1;
    for (int i = 0; i < n; ++i) starts *= 3;
    Eigen::VectorXd best = q;
    for (long c = 0; c < starts && err > tol; ++c) {
      Eigen::VectorXd qs(n);
      long code = c;
      for (int i = 0; i < n; ++i, code /= 3) {
        const ArmLink& L = arm.links[static_cast<std::size_t>(i)];
        qs(i) = L.q_min + (0.25 + 0.25 * static_cast<double>(code % 3)) * (L.q_max - L.q_min);
      }
      const double e = dls_descent(arm, p_target, qs, tol);
      if (e < err) {
        err = e;
        best = qs;
      }
    }
    q = best;
  }
  IkResult out;
  for (int i = 0; i < n; ++i) out.q[static_cast<std::size_t>(i)] = q(i);
  out.residual = err;
  out.reachable = err <= tol;
  if (!out.reachable)
    out.why = fmt::format("end-effector target [{:.4f}, {:.4f}, {:.4f}] m (body frame) is out of reach within the "
                          "joint ranges: the closest pose misses it by {:.4f} m",
                          p_target.x(), p_target.y(), p_target.z(), err);
  return out;
}

namespace {

Eigen::Matrix3d Rz(double psi) { return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

Eigen::VectorXd joint_vector(const std::array<double, kMaxArmDof>& a, int n) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = a[static_cast<std::size_t>(i)];
  return v;
}

}  // namespace

PlatformArmSplit split_end_effector_reference(const ArmModel& arm, const Eigen::Vector3d& p_e_d_n, double psi_d,
                                              const Eigen::Vector3d& p_e_b,
                                              const std::array<double, kMaxArmDof>& q_guess) {
  const IkResult ik = inverse_kinematics(arm, p_e_b, q_guess);
  if (!ik.reachable) throw std::domain_error(ik.why);
  PlatformArmSplit out;
  out.psi_d = psi_d;
  out.p_e_d_b = p_e_b;
  out.p_b_d = p_e_d_n - Rz(psi_d) * p_e_b;
  out.q = ik.q;
  return out;
}

MotionPlanner::MotionPlanner(const ArmModel& arm, const Scenario& sc) : arm_(arm), sc_(sc), q_ik_(sc.q0) {
  const int n = arm_.dof();
  if (n > 0) home_b_ = arm_kinematics(arm_, joint_vector(sc_.q0, n)).p_e;
  approach_platform_ = sc_.p0;
  if (sc_.end_effector && n > 0) {
    const IkResult ik = inverse_kinematics(arm_, sc_.end_effector->target_b, sc_.q0);
    if (!ik.reachable) throw std::invalid_argument(fmt::format("{}: end_effector.target_b: {}", sc_.file, ik.why));
  }
  if (sc_.approach && n > 0) {
    working_b_ = Eigen::Vector3d(home_b_.x(), home_b_.y() + sc_.approach->distance, sc_.approach->arm_height_b);
    try {
      approach_platform_ =
          split_end_effector_reference(arm_, sc_.approach->target_n, platform_reference(sc_, 0.0).psi_d, working_b_, sc_.q0)
              .p_b_d;
    } catch (const std::domain_error& e) {
      throw std::invalid_argument(fmt::format("{}: approach: the working pose [{:.3f}, {:.3f}, {:.3f}] m (body frame): {}",
                                              sc_.file, working_b_.x(), working_b_.y(), working_b_.z(), e.what()));
    }
  }
  last_reachable_ = joint_reference(sc_, arm_, 0.0);
  last_reachable_.p_e_d = home_b_;
}

Plan MotionPlanner::plan(const Sensors& s) {
  const int n = arm_.dof();
  Plan out;
  out.vehicle = platform_reference(sc_, s.t);
  if (sc_.approach) {
    // Fly to the stop along a rest-to-rest cubic (no step: a 1.6 m step overshoots into the wall).
    if (!flight_) {
      const double dist = (approach_platform_ - sc_.p0).norm();
      flight_ = EndEffectorRamp{sc_.p0, approach_platform_, 0.0, std::max(2.0, 1.5 * dist / kApproachSpeed)};
    }
    Eigen::Vector3d a;
    end_effector_reference(*flight_, s.t, out.vehicle.p_d, out.vehicle.v_d, a);
    if (!extension_ && s.t >= flight_->t_start + flight_->t_ramp && (s.p_n - approach_platform_).norm() < kArrivalTolerance &&
        s.v_b.norm() < kArrivalSpeed) {
      extension_ = EndEffectorRamp{home_b_, working_b_, s.t, 2.0};
      approach_done_s_ = s.t;
    }
    out.phase = extension_ ? "extend" : "approach";
  }
  if (n == 0) return out;
  const bool task_space = sc_.approach ? extension_.has_value() : sc_.end_effector.has_value();
  if (!task_space) {
    // Joint motion (or the hanging arm during the approach): eqs. (6)-(8) give the task-space reference.
    out.arm = joint_reference(sc_, arm_, s.t);
    const Eigen::VectorXd q = joint_vector(out.arm.q_d, n), qd = joint_vector(out.arm.qd_d, n);
    const ArmKinematics k = arm_kinematics(arm_, q);
    out.arm.p_e_d = k.p_e;
    out.arm.pd_e_d = k.J_eb * qd;
    out.arm.pdd_e_d = k.J_eb * joint_vector(out.arm.qdd_d, n) + J_eb_dot(arm_, q, qd) * qd;
    last_reachable_ = out.arm;
    return out;
  }
  // The end-effector reference is an earth-frame target, p_{e,d} = p_{b,d} + R_z(psi_d) ramp(t)
  // (Sec. 3.4.2: "the end effector references ... remain stationary"; Sec. 4.3): the arm's body-frame
  // reference follows the measured platform so that the end effector holds it against the drift.
  const EndEffectorRamp& ramp = extension_ ? *extension_ : *sc_.end_effector;
  end_effector_reference(ramp, s.t, out.arm.p_e_d, out.arm.pd_e_d, out.arm.pdd_e_d);
  const Eigen::Matrix3d Rd = Rz(out.vehicle.psi_d), Rt = R_nb(s.Phi).transpose();
  const Eigen::Vector3d target_n = out.vehicle.p_d + Rd * out.arm.p_e_d;
  const Eigen::Vector3d target_n_dot = out.vehicle.v_d + Rd * out.arm.pd_e_d;
  out.arm.p_e_d = Rt * (target_n - s.p_n);
  // Its rate, d/dt [R^T (p_{e,d} - p_b)] = R^T p'_{e,d} - v_b - omega_b x ^b p_{e,d}: without the
  // platform's own velocity here the damping K_D (pd_d - pd_e) of eq. (38) would push the end
  // effector into the wall whenever the platform drifts toward it.
  out.arm.pd_e_d = Rt * target_n_dot - s.v_b - s.w_b.cross(out.arm.p_e_d);
  // 0.1 mm: far below what the platform holds, and reached within the iteration budget also next
  // to the straight-arm singularity where damped least squares converges slowly.
  const IkResult ik = inverse_kinematics(arm_, out.arm.p_e_d, q_ik_, kRunTimeReachTolerance);
  if (!ik.reachable) {
    ++refusals_;
    out.arm_reachable = false;
    out.arm = last_reachable_;
    return out;
  }
  q_ik_ = ik.q;
  out.arm.q_d = ik.q;
  last_reachable_ = out.arm;
  return out;
}

}  // namespace amcgen
