#include "amcgen/control/planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

namespace amcgen {

double ik_descent(const ArmModel& arm, const Eigen::Vector3d& p_target, JointVector& q, double tol, int max_iterations,
                  int* iterations) {
  const auto n = q.size();
  double err = 0.0;
  int it = 0;
  ArmPoint k;
  for (; it < max_iterations; ++it) {
    arm_point(arm, q, k);
    const Eigen::Vector3d e = p_target - k.p_e;
    err = e.norm();
    if (err <= tol) break;
    const Eigen::Matrix3d JJt = k.J * k.J.transpose();
    const double w = std::sqrt(std::max(0.0, JJt.determinant()));
    // Damping rises smoothly below a manipulability of w0 (Nakamura's rule).
    const double w0 = 1e-3, lambda_max = 0.05;
    const double lambda2 = w < w0 ? lambda_max * lambda_max * (1.0 - w / w0) * (1.0 - w / w0) : 0.0;
    const JointVector dq = k.J.transpose() * (JJt + (lambda2 + 1e-12) * Eigen::Matrix3d::Identity()).ldlt().solve(e);
    // max |dq_i| by hand: Eigen's packet reduction on a fixed-capacity vector trips a false
    // maybe-uninitialized warning in g++ 12 (the value is the same: max is exact).
    double dq_max = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) dq_max = std::max(dq_max, std::abs(dq(i)));
    const double step = std::min(1.0, 0.5 / std::max(dq_max, 1e-300));  // <= 0.5 rad per iterate
    q += step * dq;
    for (Eigen::Index i = 0; i < n; ++i) {
      const ArmLink& L = arm.links[static_cast<std::size_t>(i)];
      q(i) = std::clamp(q(i), L.q_min, L.q_max);
    }
  }
  if (iterations) *iterations = it;
  return err;
}

namespace {

constexpr int kStaticIkIterations = 200;

std::string vec_text(const Eigen::Vector3d& v, const char* format) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, v.x(), v.y(), v.z());
  return buf;
}

Eigen::Matrix3d Rz(double psi) { return Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

bool finite(const Sensors& s) {
  return std::isfinite(s.t) && s.p_n.allFinite() && s.Phi.allFinite() && s.v_b.allFinite() && s.w_b.allFinite();
}

}  // namespace

IkResult inverse_kinematics(const ArmModel& arm, const Eigen::Vector3d& p_target,
                            const std::array<double, kMaxArmDof>& q_guess, double tol) {
  const int n = arm.dof();
  if (n > kMaxArmDof)
    throw std::invalid_argument("inverse_kinematics: the arm has " + std::to_string(n) + " joints, at most " +
                                std::to_string(kMaxArmDof));
  JointVector q = joint_vector_of(q_guess, n);
  double err = ik_descent(arm, p_target, q, tol, kStaticIkIterations);
  // A clamped descent can stall on a range boundary short of a reachable target; then restart from
  // a fixed grid of poses (1/4, 1/2, 3/4 of each range), keeping the closest, so that "unreachable"
  // means no start found it. Deterministic; costs nothing when the warm start converges.
  if (err > tol && n > 0) {
    long starts = 1;
    for (int i = 0; i < n; ++i) starts *= 3;
    JointVector best = q;
    for (long c = 0; c < starts && err > tol; ++c) {
      JointVector qs(n);
      long code = c;
      for (int i = 0; i < n; ++i, code /= 3) {
        const ArmLink& L = arm.links[static_cast<std::size_t>(i)];
        qs(i) = L.q_min + (0.25 + 0.25 * static_cast<double>(code % 3)) * (L.q_max - L.q_min);
      }
      const double e = ik_descent(arm, p_target, qs, tol, kStaticIkIterations);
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
  if (!out.reachable) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4f", err);
    out.why = "end-effector target " + vec_text(p_target, "[%.4f, %.4f, %.4f]") +
              " m (body frame) is out of reach within the joint ranges: the closest pose misses it by " + buf + " m";
  }
  return out;
}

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

const char* phase_name(PlannerPhase p) {
  switch (p) {
    case PlannerPhase::approach: return "approach";
    case PlannerPhase::extend: return "extend";
    case PlannerPhase::track: break;
  }
  return "track";
}

MotionPlanner::MotionPlanner(const ArmModel& arm, PlannerConfig config) : arm_(arm), cfg_(std::move(config)) {
  const int n = arm_.dof();
  const std::string& file = cfg_.file;
  if (n > kMaxArmDof)
    throw std::invalid_argument(file + ": the arm has " + std::to_string(n) + " joints, the planner at most " +
                                std::to_string(kMaxArmDof));
  if (cfg_.platform.empty()) throw std::invalid_argument(file + ": platform: the mission needs at least one platform step");
  if (cfg_.end_effector && cfg_.approach)
    throw std::invalid_argument(file + ": end_effector and approach: a mission has at most one of them");
  q_ik_ = joint_vector_of(cfg_.q0, n);
  ArmPoint home;
  if (n > 0) {
    arm_point(arm_, q_ik_, home);
    home_b_ = home.p_e;
  }
  approach_platform_ = cfg_.p0;
  if (cfg_.end_effector && n > 0) {
    const IkResult ik = inverse_kinematics(arm_, cfg_.end_effector->target_b, cfg_.q0);
    if (!ik.reachable) throw std::invalid_argument(file + ": end_effector.target_b: " + ik.why);
  }
  if (cfg_.approach && n > 0) {
    working_b_ = Eigen::Vector3d(home_b_.x(), home_b_.y() + cfg_.approach->distance, cfg_.approach->arm_height_b);
    try {
      approach_platform_ = split_end_effector_reference(arm_, cfg_.approach->target_n,
                                                        platform_reference(cfg_, 0.0).psi_d, working_b_, cfg_.q0)
                               .p_b_d;
    } catch (const std::domain_error& e) {
      throw std::invalid_argument(file + ": approach: the working pose " + vec_text(working_b_, "[%.3f, %.3f, %.3f]") +
                                  " m (body frame): " + e.what());
    }
  }
  if (cfg_.approach) {
    // Fly to the stop along a rest-to-rest cubic (no step: a 1.6 m step overshoots into the wall).
    const double dist = (approach_platform_ - cfg_.p0).norm();
    flight_ = EndEffectorRamp{cfg_.p0, approach_platform_, 0.0, std::max(2.0, 1.5 * dist / kApproachSpeed)};
    phase_ = PlannerPhase::approach;
  }
  const ArmReference a = joint_reference(cfg_, n, 0.0);
  last_reachable_.q_d = a.q_d;
  last_reachable_.qd_d = a.qd_d;
  last_reachable_.qdd_d = a.qdd_d;
  last_reachable_.p_e_d = home_b_;
  last_.vehicle = platform_reference(cfg_, 0.0);
  last_.q_d = cfg_.q0;
  last_.p_e_d = home_b_;
}

PeriodReference MotionPlanner::joint_space(const Sensors& s, const VehicleReference& v) const {
  // Joint motion (or the hanging arm during the approach): eqs. (6)-(8) give the task-space reference.
  const int n = arm_.dof();
  const ArmReference a = joint_reference(cfg_, n, s.t);
  PeriodReference out;
  out.vehicle = v;
  out.q_d = a.q_d;
  out.qd_d = a.qd_d;
  out.qdd_d = a.qdd_d;
  const JointVector q = joint_vector_of(a.q_d, n), qd = joint_vector_of(a.qd_d, n);
  ArmPoint k;
  arm_point(arm_, q, qd, k);
  out.p_e_d = k.p_e;
  out.pd_e_d = k.J * qd;
  out.pdd_e_d = k.J * joint_vector_of(a.qdd_d, n) + k.J_dot * qd;
  return out;
}

PeriodReference MotionPlanner::plan(const Sensors& s) {
  if (!finite(s)) return last_;
  const int n = arm_.dof();
  PeriodReference out;
  out.vehicle = platform_reference(cfg_, s.t);
  if (cfg_.approach) {
    Eigen::Vector3d a;
    end_effector_reference(flight_, s.t, out.vehicle.p_d, out.vehicle.v_d, a);
    if (!extension_ && s.t >= flight_.t_start + flight_.t_ramp &&
        (s.p_n - approach_platform_).norm() < kArrivalTolerance && s.v_b.norm() < kArrivalSpeed) {
      extension_ = EndEffectorRamp{home_b_, working_b_, s.t, 2.0};
      approach_done_s_ = s.t;
    }
    phase_ = extension_ ? PlannerPhase::extend : PlannerPhase::approach;
  }
  if (n == 0) return last_ = out;
  const bool task_space = cfg_.approach ? extension_.has_value() : cfg_.end_effector.has_value();
  if (!task_space) {
    out = joint_space(s, out.vehicle);
    last_reachable_ = out;
    return last_ = out;
  }
  // The end-effector reference is an earth-frame target, p_{e,d} = p_{b,d} + R_z(psi_d) ramp(t)
  // (Sec. 3.4.2: "the end effector references ... remain stationary"; Sec. 4.3).
  const EndEffectorRamp& ramp = extension_ ? *extension_ : *cfg_.end_effector;
  Eigen::Vector3d p, pd;
  end_effector_reference(ramp, s.t, p, pd, out.pdd_e_d);
  const Eigen::Matrix3d Rd = Rz(out.vehicle.psi_d);
  out.frame = ArmTargetFrame::earth;
  out.p_e_d = out.vehicle.p_d + Rd * p;
  out.pd_e_d = out.vehicle.v_d + Rd * pd;
  // The joint references: this period's body-frame reference by the warm-started descent. 0.1 mm:
  // far below what the platform holds.
  Eigen::Vector3d p_b, pd_b;
  body_frame_reference(out.p_e_d, out.pd_e_d, s, p_b, pd_b);
  // The descent continues from where the last one stopped, also after a refusal: from the
  // straight-elbow singularity it needs more than one period's budget (see planner.h).
  JointVector& q = q_ik_;
  if (ik_descent(arm_, p_b, q, kRunTimeReachTolerance, kRunTimeIkIterations) > kRunTimeReachTolerance) {
    ++refusals_;
    PeriodReference held = last_reachable_;
    held.vehicle = out.vehicle;
    held.held = true;
    return last_ = held;
  }
  for (int i = 0; i < n; ++i) out.q_d[static_cast<std::size_t>(i)] = q(i);
  // What a later refusal holds: this period's reference in the body frame.
  last_reachable_ = out;
  last_reachable_.frame = ArmTargetFrame::body;
  last_reachable_.p_e_d = p_b;
  last_reachable_.pd_e_d = pd_b;
  return last_ = out;
}

}  // namespace amcgen
