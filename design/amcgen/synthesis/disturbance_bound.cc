#include "amcgen/synthesis/disturbance_bound.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <optional>
#include <stdexcept>
#include <vector>

#include "amcgen/model/arm_dynamics.h"
#include "amcgen/model/vehicle_model.h"

namespace amcgen {
namespace {

// mu_m of eq. (4) for one arm and platform, with the trim wrench computed once.
class ArmDisturbance {
 public:
  ArmDisturbance(const ArmModel& arm, double m_b, const Eigen::Matrix3d& I_b,
                 const Eigen::VectorXd& q_trim, double g, const char* who)
      : arm_(arm), m_b_(m_b) {
    if (!(std::isfinite(m_b) && m_b > 0.0))
      throw std::invalid_argument(fmt::format("{}: m_b is {} kg; it must be finite and > 0", who, m_b));
    if (!I_b.allFinite())
      throw std::invalid_argument(fmt::format("{}: I_b is not finite", who));
    // I_b comes from a file or a model: a symmetric matrix is stored symmetric to the last
    // bit, so anything beyond rounding of a transposition (exactly 0) plus a few ulps is a typo.
    const double asym = (I_b - I_b.transpose()).cwiseAbs().maxCoeff();
    if (asym > 8.0 * std::numeric_limits<double>::epsilon() * I_b.cwiseAbs().maxCoeff())
      throw std::invalid_argument(
          fmt::format("{}: I_b is not symmetric (largest |I_b - I_b^T| entry {:.3e})", who, asym));
    Eigen::LLT<Eigen::Matrix3d> llt(I_b);
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument(fmt::format(
          "{}: I_b is not positive definite (diagonal [{}, {}, {}])", who, I_b(0, 0), I_b(1, 1), I_b(2, 2)));
    I_b_inv_ = llt.solve(Eigen::Matrix3d::Identity());
    if (!(std::isfinite(g) && g >= 0.0))
      throw std::invalid_argument(fmt::format("{}: gravity g is {} m/s^2; it must be finite and >= 0", who, g));
    base_.g_b = Eigen::Vector3d(0.0, 0.0, g);
    if (q_trim.size() != arm.dof())
      throw std::invalid_argument(fmt::format("{}: q_trim has {} entries, the arm has {} joints", who,
                                              q_trim.size(), arm.dof()));
    // rne validates the arm and q_trim (finite) itself.
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm.dof());
    const ArmWrench trim = rne(arm, q_trim, zero, zero, base_);
    f_trim_ = trim.f_arm;
    n_trim_ = trim.n_arm;
  }

  Vector9d operator()(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                      const Eigen::VectorXd& qdd) const {
    const ArmWrench w = rne(arm_, q, qd, qdd, base_);
    Vector9d mu;
    if (M_id_) {
      Vector6d dW;
      dW << w.n_arm - n_trim_, w.f_arm - f_trim_;
      const Vector6d a = M_id_->solve(dW);
      mu << a.tail<3>(), a.head<3>(), Eigen::Vector3d::Zero();
      return mu;
    }
    mu.segment<3>(0) = (w.f_arm - f_trim_) / m_b_;
    mu.segment<3>(3) = I_b_inv_ * (w.n_arm - n_trim_);
    mu.segment<3>(6).setZero();
    return mu;
  }

  /// mu_m as the accelerations of the rigid body M_id (hover_model.identified_on: vehicle); its mass and
  /// rotational inertia about the origin pass the platform's checks first.
  ArmDisturbance(const ArmModel& arm, const Matrix6d& M_id, const Eigen::VectorXd& q_trim, double g, const char* who)
      : ArmDisturbance(arm, M_id(5, 5), M_id.topLeftCorner<3, 3>(), q_trim, g, who) {
    const double asym = (M_id - M_id.transpose()).cwiseAbs().maxCoeff();
    M_id_.emplace(M_id);
    if (!M_id.allFinite() || asym > 64.0 * std::numeric_limits<double>::epsilon() * M_id.cwiseAbs().maxCoeff() ||
        M_id_->info() != Eigen::Success || !(M_id_->vectorD().minCoeff() > 0.0))
      throw std::invalid_argument(fmt::format("{}: the identified body's spatial inertia is not symmetric positive "
                                              "definite (diagonal [{}, {}, {}, {}, {}, {}])",
                                              who, M_id(0, 0), M_id(1, 1), M_id(2, 2), M_id(3, 3), M_id(4, 4),
                                              M_id(5, 5)));
  }

 private:
  const ArmModel& arm_;
  double m_b_;
  Eigen::Matrix3d I_b_inv_;
  std::optional<Eigen::LDLT<Matrix6d>> M_id_;
  BaseMotion base_;
  Eigen::Vector3d f_trim_, n_trim_;
};

// ||mu_m|| as an NLopt objective of x = [q] or [q; qd] for one fixed qdd, remembering the best
// point it has seen (so a search that stops on a round-off or failure code still counts).
// NLopt's BOBYQA can step outside the box by a rounding error; x is clamped into [lb, ub] so
// that every recorded point is feasible (and a valid start for the next run).
struct Objective {
  const ArmDisturbance* mu = nullptr;
  int dof = 0;
  bool speed = false;
  std::vector<double> lb, ub;
  Eigen::VectorXd q, qd, qdd;
  int evaluations = 0;
  double best = -1.0;
  std::vector<double> best_x, x;

  double operator()(const std::vector<double>& x_in) {
    x = x_in;
    for (size_t k = 0; k < x.size(); ++k) x[k] = std::min(std::max(x[k], lb[k]), ub[k]);
    for (int i = 0; i < dof; ++i) q(i) = x[static_cast<size_t>(i)];
    if (speed)
      for (int i = 0; i < dof; ++i) qd(i) = x[static_cast<size_t>(dof + i)];
    ++evaluations;
    const double value = (*mu)(q, qd, qdd).norm();
    if (value > best) {
      best = value;
      best_x = x;
    }
    return value;
  }
};

double nlopt_objective(const std::vector<double>& x, std::vector<double>& /*grad*/, void* data) {
  return (*static_cast<Objective*>(data))(x);
}

// One NLopt maximisation from x0. The objective keeps the best point whatever NLopt reports:
// round-off and generic failure codes end a derivative-free run early near a flat optimum and
// are no error of the bound.
void maximise(nlopt::algorithm algorithm, Objective& f, std::vector<double> x0,
              int max_evaluations, double xtol_rel) {
  nlopt::opt opt(algorithm, static_cast<unsigned>(f.lb.size()));
  opt.set_lower_bounds(f.lb);
  opt.set_upper_bounds(f.ub);
  opt.set_max_objective(nlopt_objective, &f);
  opt.set_maxeval(max_evaluations);
  if (xtol_rel > 0.0) opt.set_xtol_rel(xtol_rel);
  double value = 0.0;
  try {
    opt.optimize(x0, value);
  } catch (const std::runtime_error&) {  // nlopt::roundoff_limited, forced_stop, generic failure
  }
}

void check_limits(const ArmModel& arm, bool speed, const char* who) {
  for (int i = 0; i < arm.dof(); ++i) {
    const ArmLink& L = arm.links[static_cast<size_t>(i)];
    if (!(std::isfinite(L.q_min) && std::isfinite(L.q_max) && L.q_min < L.q_max))
      throw std::invalid_argument(fmt::format(
          "{}: joint {} range [{}, {}] rad is not a finite interval with q_min < q_max", who, i + 1,
          L.q_min, L.q_max));
    if (!(std::isfinite(L.qdd_max) && L.qdd_max >= 0.0))
      throw std::invalid_argument(fmt::format(
          "{}: joint {} qdd_max is {} rad/s^2; it must be finite and >= 0", who, i + 1, L.qdd_max));
    // A zero-width speed interval would be a degenerate search box (NLopt's DIRECT rejects it).
    if (speed && !(std::isfinite(L.qd_max) && L.qd_max > 0.0))
      throw std::invalid_argument(fmt::format(
          "{}: joint {} qd_max is {} rad/s; it must be finite and > 0", who, i + 1, L.qd_max));
  }
}

}  // namespace

Vector9d arm_disturbance_static(const ArmModel& arm, double m_b, const Eigen::Matrix3d& I_b,
                                const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                const Eigen::VectorXd& qdd, const Eigen::VectorXd& q_trim,
                                double g) {
  const ArmDisturbance mu(arm, m_b, I_b, q_trim, g, "arm_disturbance_static");
  return mu(q, qd, qdd);
}

namespace {

DisturbanceBound search_bound(const ArmModel& arm, const ArmDisturbance& mu, double relaxation,
                              const DisturbanceBoundOptions& options, const char* who) {
  const int dof = arm.dof();
  if (dof > 8)
    throw std::invalid_argument(fmt::format(
        "{}: the arm has {} joints; at most 8 are searched (4^dof corner evaluations)", who, dof));
  if (!(std::isfinite(relaxation) && relaxation >= 1.0))
    throw std::invalid_argument(
        fmt::format("{}: relaxation is {}; it must be finite and >= 1", who, relaxation));
  if (options.global_evaluations < 1 || options.polish_evaluations < 1 ||
      !(std::isfinite(options.polish_xtol_rel) && options.polish_xtol_rel > 0.0))
    throw std::invalid_argument(fmt::format(
        "{}: budgets must be >= 1 and the tolerance > 0 (global {}, polish {}, xtol_rel {})", who,
        options.global_evaluations, options.polish_evaluations, options.polish_xtol_rel));
  const bool speed = options.include_joint_speed;
  check_limits(arm, speed, who);

  // Search variables x = [q] or [q; qd] in their box.
  const size_t n = static_cast<size_t>(speed ? 2 * dof : dof);
  std::vector<double> lb(n), ub(n);
  for (int i = 0; i < dof; ++i) {
    const ArmLink& L = arm.links[static_cast<size_t>(i)];
    lb[static_cast<size_t>(i)] = L.q_min;
    ub[static_cast<size_t>(i)] = L.q_max;
    if (speed) {
      lb[static_cast<size_t>(dof + i)] = -L.qd_max;
      ub[static_cast<size_t>(dof + i)] = L.qd_max;
    }
  }
  std::vector<double> centre(n), x(n, 0.0);
  for (size_t k = 0; k < n; ++k) centre[k] = 0.5 * (lb[k] + ub[k]);

  Objective f;
  f.mu = &mu;
  f.dof = dof;
  f.speed = speed;
  f.lb = lb;
  f.ub = ub;
  f.q = Eigen::VectorXd::Zero(dof);
  f.qd = Eigen::VectorXd::Zero(dof);
  f.qdd = Eigen::VectorXd::Zero(dof);

  double best = -1.0;
  std::vector<double> best_x;
  Eigen::VectorXd best_qdd;
  const int patterns = 1 << dof;
  for (int s = 0; s < patterns; ++s) {
    // Bit i of s set: joint i accelerates at -qdd_max_i.
    for (int i = 0; i < dof; ++i) {
      const double a = arm.links[static_cast<size_t>(i)].qdd_max;
      f.qdd(i) = ((s >> i) & 1) ? -a : a;
    }
    // The extreme poses: every corner of the joint box, at rest.
    f.best = -1.0;
    for (int c = 0; c < patterns; ++c) {
      for (int i = 0; i < dof; ++i) {
        const ArmLink& L = arm.links[static_cast<size_t>(i)];
        x[static_cast<size_t>(i)] = ((c >> i) & 1) ? L.q_max : L.q_min;
      }
      f(x);
    }
    const std::vector<double> corner = f.best_x;
    // Global stage, then a polish from its best point and one from the best corner (a
    // maximiser on an edge next to a corner is never a DIRECT cell centre).
    f.best = -1.0;
    maximise(nlopt::GN_DIRECT_L, f, centre, options.global_evaluations, 0.0);
    const std::vector<double> global = f.best_x;
    maximise(nlopt::LN_BOBYQA, f, global, options.polish_evaluations, options.polish_xtol_rel);
    maximise(nlopt::LN_BOBYQA, f, corner, options.polish_evaluations, options.polish_xtol_rel);
    if (f.best > best) {
      best = f.best;
      best_x = f.best_x;
      best_qdd = f.qdd;
    }
  }

  DisturbanceBound out;
  out.relaxation = relaxation;
  out.q_worst = Eigen::VectorXd(dof);
  out.qd_worst = Eigen::VectorXd::Zero(dof);
  for (int i = 0; i < dof; ++i) {
    out.q_worst(i) = best_x[static_cast<size_t>(i)];
    if (speed) out.qd_worst(i) = best_x[static_cast<size_t>(dof + i)];
  }
  out.qdd_worst = best_qdd;
  out.mu_worst = mu(out.q_worst, out.qd_worst, out.qdd_worst);  // deterministic: norm == best
  out.max_norm = out.mu_worst.norm();
  out.M = relaxation * out.max_norm;
  out.evaluations = f.evaluations;
  return out;
}

}  // namespace

DisturbanceBound disturbance_bound(const ArmModel& arm, double m_b, const Eigen::Matrix3d& I_b,
                                   const Eigen::VectorXd& q_trim, double relaxation, double g,
                                   const DisturbanceBoundOptions& options) {
  constexpr const char* who = "disturbance_bound";
  return search_bound(arm, ArmDisturbance(arm, m_b, I_b, q_trim, g, who), relaxation, options, who);
}

DisturbanceBound disturbance_bound(const ArmModel& arm, const Matrix6d& M_id, const Eigen::VectorXd& q_trim,
                                   double relaxation, double g, const DisturbanceBoundOptions& options) {
  constexpr const char* who = "disturbance_bound";
  return search_bound(arm, ArmDisturbance(arm, M_id, q_trim, g, who), relaxation, options, who);
}

Vector9d arm_disturbance_static(const ArmModel& arm, const Matrix6d& M_id, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& qd, const Eigen::VectorXd& qdd, const Eigen::VectorXd& q_trim,
                                double g) {
  return ArmDisturbance(arm, M_id, q_trim, g, "arm_disturbance_static")(q, qd, qdd);
}

Eigen::VectorXd paper_trim_pose() { return Eigen::Vector3d(0.0, 0.5 * M_PI, 0.0); }

DisturbanceBound disturbance_bound(const Spec& spec, const Eigen::VectorXd& q_trim,
                                   const DisturbanceBoundOptions& options) {
  if (spec.hover_model.identified_on == HoverReading::platform)
    return disturbance_bound(spec.arm, spec.vehicle.m_b, spec.vehicle.I_b, q_trim, spec.adaptive.bound_relaxation,
                             spec.frames.gravity, options);
  return disturbance_bound(spec.arm, identified_inertia(spec, q_trim), q_trim, spec.adaptive.bound_relaxation,
                           spec.frames.gravity, options);
}

}  // namespace amcgen
