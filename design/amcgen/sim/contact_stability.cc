#include "amcgen/sim/contact_stability.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "amcgen/control/composite_controller.h"
#include "amcgen/control/impedance.h"
#include "amcgen/control/planner.h"
#include "amcgen/model/vehicle_model.h"
#include "amcgen/synthesis/impedance_design.h"

namespace amcgen {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d rotation_vector(const Eigen::Quaterniond& q) {
  Eigen::Quaterniond u = q.normalized();
  if (u.w() < 0.0) u.coeffs() = -u.coeffs();  // the short way round
  const Eigen::AngleAxisd aa(u);
  return aa.angle() * aa.axis();
}

Eigen::Quaterniond from_rotation_vector(const Eigen::Vector3d& theta) {
  const double a = theta.norm();
  if (a == 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, theta / a));
}

Sensors measure(const MultibodyState& s, double t, int n) {
  Sensors m;
  m.t = t;
  m.p_n = s.p;
  m.Phi = euler_from_rotation(s.att.toRotationMatrix());
  m.v_b = s.v_b;
  m.w_b = s.w_b;
  for (int i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(i);
    m.q[j] = s.q[j];
    m.qd[j] = s.qd[j];
  }
  return m;
}

// One control period of the simulator as x -> F(x) (see the header), at the fixed time t.
class PeriodMap {
 public:
  PeriodMap(const Plant& plant, const MotionPlanner& planner, VehicleController& vehicle, ArmController& arm,
            const WallSpec& wall, const SimulationOptions& opt, double t)
      : plant_(plant),
        planner_(planner),
        vehicle_(vehicle),
        arm_(arm),
        composite_(plant.arm, vehicle, arm),
        wall_(wall),
        k_wall_(opt.k_wall),
        t_(t),
        n_(plant.body.dof) {
    wall_.vanish_at = std::numeric_limits<double>::infinity();
    substeps_ = std::max(1, static_cast<int>(std::ceil(opt.plant_rate_hz / opt.rate_hz - 1e-9)));
    T_ = 1.0 / opt.rate_hz;
    nv_ = static_cast<int>(vehicle.state().size());
    na_ = static_cast<int>(arm.state().size());
  }

  int size() const { return 12 + 2 * n_ + nv_ + na_; }
  int plant_size() const { return 12 + 2 * n_; }
  double T() const { return T_; }
  void set_reference_attitude(const Eigen::Quaterniond& q) { att_ref_ = q; }

  MultibodyState plant_state(const Eigen::VectorXd& x) const {
    MultibodyState s;
    s.p = x.segment<3>(0);
    s.att = att_ref_ * from_rotation_vector(x.segment<3>(3));
    s.v_b = x.segment<3>(6);
    s.w_b = x.segment<3>(9);
    for (int i = 0; i < n_; ++i) {
      s.q[static_cast<std::size_t>(i)] = x(12 + i);
      s.qd[static_cast<std::size_t>(i)] = x(12 + n_ + i);
    }
    return s;
  }

  Eigen::VectorXd pack(const MultibodyState& s, const ControllerState& xv, const ControllerState& xa) const {
    Eigen::VectorXd x(size());
    x.segment<3>(0) = s.p;
    x.segment<3>(3) = rotation_vector(att_ref_.conjugate() * s.att);
    x.segment<3>(6) = s.v_b;
    x.segment<3>(9) = s.w_b;
    for (int i = 0; i < n_; ++i) {
      x(12 + i) = s.q[static_cast<std::size_t>(i)];
      x(12 + n_ + i) = s.qd[static_cast<std::size_t>(i)];
    }
    x.segment(plant_size(), nv_) = xv;
    x.segment(plant_size() + nv_, na_) = xa;
    return x;
  }

  // The wall's force on the end effector at state s (earth frame).
  Eigen::Vector3d wall_force_at(const MultibodyState& s) const {
    const EndEffectorMotion e = end_effector_motion(plant_.body, s);
    return wall_force(wall_, k_wall_, t_, e.p, e.v);
  }
  double penetration(const MultibodyState& s) const { return end_effector_position(plant_.body, s).y() - wall_.y; }

  // F(x); *out receives the period's command and flags when given.
  Eigen::VectorXd operator()(const Eigen::VectorXd& x, ContactOperatingPoint* out = nullptr) {
    MultibodyState s = plant_state(x);
    const Sensors sens = measure(s, t_, n_);
    MotionPlanner planner = planner_;  // plan() advances the planner's warm start: each F starts from the same one
    const PeriodReference ref = planner.plan(sens);
    vehicle_.set_state(x.segment(plant_size(), nv_));
    arm_.set_state(x.segment(plant_size() + nv_, na_));
    const ControlOutput c = composite_.step(sens, ref);
    // The actuators' limits, as the simulator applies them.
    const Eigen::Vector4d u_b = c.u_b.cwiseMax(-1.0).cwiseMin(1.0);
    std::array<double, kMaxArmDof> tau{};
    for (int i = 0; i < n_; ++i) {
      const auto j = static_cast<std::size_t>(i);
      const double lim = plant_.arm.links[j].tau_max;
      tau[j] = std::clamp(c.tau[j], -lim, lim);
    }
    if (out) {
      out->u_b = u_b;
      out->tau = tau;
      out->status = c.status;
      out->held = ref.held;
    }
    const double dt = T_ / substeps_;
    for (int j = 0; j < substeps_; ++j)
      s = rk4_step_with(
          plant_.body, s,
          [&](const MultibodyState& y) { return plant_input(plant_, y, u_b, tau, &wall_, k_wall_, t_); }, dt);
    return pack(s, vehicle_.state(), arm_.state());
  }

  // dF/dx by central differences, steps 1e-6 max(1, |x_i|).
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& x) {
    const int N = size();
    Eigen::MatrixXd J(N, N);
    for (int i = 0; i < N; ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(x(i)));
      Eigen::VectorXd a = x, b = x;
      a(i) += h;
      b(i) -= h;
      J.col(i) = ((*this)(a) - (*this)(b)) / (2.0 * h);
    }
    return J;
  }

  // d y_e / dx over the plant's entries (the end effector's position along the wall normal).
  Eigen::VectorXd penetration_gradient(const Eigen::VectorXd& x) const {
    Eigen::VectorXd g = Eigen::VectorXd::Zero(size());
    for (int i = 0; i < plant_size(); ++i) {
      const double h = 1e-6 * std::max(1.0, std::abs(x(i)));
      Eigen::VectorXd a = x, b = x;
      a(i) += h;
      b(i) -= h;
      g(i) = (penetration(plant_state(a)) - penetration(plant_state(b))) / (2.0 * h);
    }
    return g;
  }

  std::vector<std::string> names() const {
    std::vector<std::string> v = {"x_b", "y_b", "z_b", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"};
    for (int i = 0; i < n_; ++i) v.push_back(fmt::format("q{}", i + 1));
    for (int i = 0; i < n_; ++i) v.push_back(fmt::format("q{}_dot", i + 1));
    for (int i = 0; i < nv_; ++i) v.push_back(fmt::format("vehicle_state_{}", i + 1));
    for (int i = 0; i < na_; ++i) v.push_back(fmt::format("arm_state_{}", i + 1));
    return v;
  }

  int dof() const { return n_; }

 private:
  const Plant& plant_;
  const MotionPlanner& planner_;
  VehicleController& vehicle_;
  ArmController& arm_;
  CompositeController composite_;
  WallSpec wall_;
  double k_wall_, t_;
  int n_, nv_ = 0, na_ = 0, substeps_ = 1;
  double T_ = 0.0;
  Eigen::Quaterniond att_ref_ = Eigen::Quaterniond::Identity();
};

// The planner fed its own references as measurements (perfect tracking) until its mission's motion
// has ended, and 1 s more. Returns that time.
double run_planner_to_rest(MotionPlanner& planner, const Scenario& sc, double T) {
  double t_end = 0.0;
  for (const PlatformStep& st : sc.platform) t_end = std::max(t_end, st.t);
  if (sc.end_effector) t_end = std::max(t_end, sc.end_effector->t_start + sc.end_effector->t_ramp);
  Sensors s;
  s.p_n = sc.p0;
  s.Phi = Eigen::Vector3d(0, 0, sc.psi0);
  s.q = sc.q0;
  const double kMaxMission = 600.0;  // s: an approach that has not arrived by then never will
  for (long k = 0;; ++k) {
    s.t = static_cast<double>(k) * T;
    const PeriodReference r = planner.plan(s);
    if (sc.approach && planner.approach_done_s() >= 0.0) t_end = std::max(t_end, planner.approach_done_s() + 2.0);
    const bool arrived = !sc.approach || planner.approach_done_s() >= 0.0;
    if (arrived && s.t >= t_end + 1.0) return s.t;
    if (s.t > kMaxMission)
      throw std::domain_error(
          fmt::format("the planner's approach has not ended after {} s of perfect tracking", kMaxMission));
    s.p_n = r.vehicle.p_d;
    s.Phi = Eigen::Vector3d(0, 0, r.vehicle.psi_d);
    s.v_b = rotation_nb(s.Phi).transpose() * r.vehicle.v_d;
    s.q = r.q_d;
    s.qd = r.qd_d;
  }
}

struct Guess {
  bool ok = false;
  std::string why;
  Eigen::VectorXd x;
};

// Platform at its reference, level; arm at the inverse kinematics of the wall point nearest to the
// end-effector reference (0.1 mm into the wall); controllers at rest.
Guess initial_guess(const Plant& plant, const MotionPlanner& warm, const WallSpec& wall, PeriodMap& F, double t,
                    const ControllerState& xv0, const ControllerState& xa0) {
  Guess g;
  MotionPlanner planner = warm;
  Sensors s;
  s.t = t;
  const PeriodReference probe = planner.plan(s);  // the platform's reference does not depend on the measurement
  MultibodyState x;
  x.p = probe.vehicle.p_d;
  x.att = Eigen::Quaterniond(Eigen::AngleAxisd(probe.vehicle.psi_d, Eigen::Vector3d::UnitZ()));
  const Eigen::Matrix3d R = x.att.toRotationMatrix();
  const Eigen::Vector3d target_n = probe.frame == ArmTargetFrame::earth ? probe.p_e_d : x.p + R * probe.p_e_d;
  Eigen::Vector3d on_wall = target_n;
  if (!std::isfinite(wall.y)) {
    // Free space: the arm at its reference.
  } else if (target_n.y() <= wall.y) {
    g.why = fmt::format("the end-effector reference is {:.4f} m in front of the wall at rest: no contact to hold",
                        wall.y - target_n.y());
    return g;
  } else {
    on_wall.y() = wall.y + 1e-4;
  }
  const IkResult ik = inverse_kinematics(plant.arm, R.transpose() * (on_wall - x.p), probe.q_d);
  if (!ik.reachable) {
    g.why = "the wall point nearest to the end-effector reference is out of the arm's reach: " + ik.why;
    return g;
  }
  x.q = ik.q;
  F.set_reference_attitude(x.att);
  g.x = F.pack(x, ControllerState::Zero(xv0.size()), ControllerState::Zero(xa0.size()));
  g.ok = true;
  return g;
}

double inf_norm(const Eigen::VectorXd& v) { return v.cwiseAbs().maxCoeff(); }

// Newton on G(x) = F(x) - x with backtracking. Returns false with why when it stalls.
bool newton_fixed_point(PeriodMap& F, Eigen::VectorXd& x, int& iterations, double& residual, std::string& why) {
  const double tol = 1e-10;
  Eigen::VectorXd g = F(x) - x;
  residual = inf_norm(g);
  for (iterations = 0; iterations < 40 && residual > tol * std::max(1.0, inf_norm(x)); ++iterations) {
    const Eigen::MatrixXd J = F.jacobian(x) - Eigen::MatrixXd::Identity(F.size(), F.size());
    const Eigen::VectorXd dx = J.colPivHouseholderQr().solve(-g);
    bool accepted = false;
    for (double lambda = 1.0; lambda >= 1.0 / 1024.0; lambda *= 0.5) {
      const Eigen::VectorXd xn = x + lambda * dx;
      const Eigen::VectorXd gn = F(xn) - xn;
      if (gn.allFinite() && inf_norm(gn) < (1.0 - 1e-4 * lambda) * residual) {
        x = xn;
        g = gn;
        residual = inf_norm(g);
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      why = fmt::format("Newton's method stalled at |F(x) - x| = {:.3g} after {} iterations", residual, iterations);
      return false;
    }
  }
  if (residual > tol * std::max(1.0, inf_norm(x))) {
    why =
        fmt::format("Newton's method did not converge: |F(x) - x| = {:.3g} after {} iterations", residual, iterations);
    return false;
  }
  return true;
}

ContactMode make_mode(const std::complex<double>& z, const Eigen::VectorXcd& v, const Eigen::VectorXd& dy_e,
                      const std::vector<std::string>& names, int dof, double T) {
  ContactMode m;
  m.z = z;
  m.s = std::log(z) / T;
  m.frequency_hz = std::abs(m.s.imag()) / (2.0 * kPi);
  std::vector<std::pair<std::string, double>> e;
  for (int i = 0; i < 6; ++i) e.emplace_back(names[static_cast<std::size_t>(i)], std::abs(v(i)));
  for (int i = 0; i < dof; ++i) e.emplace_back(names[static_cast<std::size_t>(12 + i)], std::abs(v(12 + i)));
  const std::complex<double> y_e(dy_e.dot(v.real()), dy_e.dot(v.imag()));
  e.emplace_back("y_e", std::abs(y_e));
  double top = 0.0;
  for (const auto& p : e) top = std::max(top, p.second);
  for (const auto& p : e)
    if (top > 0.0 && p.second / top >= 0.05) m.shape.emplace_back(p.first, p.second / top);
  std::stable_sort(m.shape.begin(), m.shape.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  return m;
}

}  // namespace

std::string ContactMode::text() const {
  std::string shape_text;
  for (const auto& p : shape)
    shape_text += fmt::format("{}{} {:.2f}", shape_text.empty() ? "" : ", ", p.first, p.second);
  const std::string kind =
      frequency_hz > 0.0 ? fmt::format("{:+.4f} +- {:.4f}i 1/s ({:.3f} Hz)", s.real(), std::abs(s.imag()), frequency_hz)
                         : fmt::format("{:+.4f} 1/s", s.real());
  return fmt::format("|z| = {:.6f}, s = {}; moves {} (m and rad)", std::abs(z), kind, shape_text);
}

ContactStability contact_stability(const Plant& plant, const Scenario& sc, VehicleController& vehicle,
                                   ArmController& arm, const SimulationOptions& opt) {
  if (opt.input_delay_s != 0.0)
    throw std::invalid_argument(
        fmt::format("contact_stability: input_delay_s = {} s; the check needs 0", opt.input_delay_s));
  if (sc.joints != JointMotion::hold || sc.sweep)
    throw std::invalid_argument(sc.file +
                                ": contact_stability: the joints or the inputs keep moving: no operating point");
  if (opt.plant != PlantModel::nonlinear)
    throw std::invalid_argument("contact_stability: linearises the nonlinear coupled plant only");
  ContactStability r;
  r.scenario = sc.name;
  const double T = 1.0 / opt.rate_hz;
  MotionPlanner planner(plant.arm, planner_config(sc, plant.arm));
  const double t = run_planner_to_rest(planner, sc, T);
  const ControllerState xv0 = vehicle.state(), xa0 = arm.state();
  WallSpec wall;  // none: beyond reach
  wall.y = std::numeric_limits<double>::infinity();
  if (sc.wall) wall = *sc.wall;
  PeriodMap F(plant, planner, vehicle, arm, wall, opt, t);
  r.names = F.names();
  const Guess g = initial_guess(plant, planner, wall, F, t, xv0, xa0);
  if (!g.ok) {
    r.why = "no operating point in contact: " + g.why;
    return r;
  }
  Eigen::VectorXd x = g.x;
  std::string why;
  ContactOperatingPoint& op = r.op;
  op.t = t;
  op.arm_dof = static_cast<std::size_t>(plant.body.dof);
  if (!newton_fixed_point(F, x, op.iterations, op.residual, why)) {
    r.why = "no operating point in contact: " + why;
    return r;
  }
  // Re-centre the attitude's chart at x* and linearise there.
  op.plant = F.plant_state(x);
  F.set_reference_attitude(op.plant.att);
  x = F.pack(op.plant, x.segment(F.plant_size(), static_cast<Eigen::Index>(xv0.size())),
             x.segment(F.plant_size() + static_cast<Eigen::Index>(xv0.size()), static_cast<Eigen::Index>(xa0.size())));
  op.vehicle_state = x.segment(F.plant_size(), static_cast<Eigen::Index>(xv0.size()));
  op.arm_state =
      x.segment(F.plant_size() + static_cast<Eigen::Index>(xv0.size()), static_cast<Eigen::Index>(xa0.size()));
  F(x, &op);
  op.f_wall_n = F.wall_force_at(op.plant);
  op.penetration_m = F.penetration(op.plant);
  if (sc.wall && op.penetration_m <= 0.0) {
    r.why = fmt::format("no operating point in contact: the loop's equilibrium is {:.4f} m off the wall",
                        -op.penetration_m);
    return r;
  }
  r.found = true;
  r.Phi = F.jacobian(x);
  // Leave the controllers at the operating point.
  vehicle.set_state(op.vehicle_state);
  arm.set_state(op.arm_state);

  Eigen::EigenSolver<Eigen::MatrixXd> es(r.Phi);
  const Eigen::VectorXcd ev = es.eigenvalues();
  std::vector<int> order(static_cast<std::size_t>(ev.size()));
  for (int i = 0; i < ev.size(); ++i) order[static_cast<std::size_t>(i)] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return std::abs(ev(a)) > std::abs(ev(b)); });
  r.z.resize(ev.size());
  for (int i = 0; i < ev.size(); ++i) r.z(i) = ev(order[static_cast<std::size_t>(i)]);
  r.rho = std::abs(r.z(0));
  r.u_max = op.u_b.cwiseAbs().maxCoeff();
  r.holds_input = r.u_max <= kHoldInputFraction;
  r.stable = r.rho < 1.0 && r.holds_input;
  const Eigen::VectorXd dy_e = F.penetration_gradient(x);
  for (int k : order) {
    if (r.modes.size() >= 4) break;
    if (ev(k).imag() < 0.0) continue;  // its conjugate is listed
    r.modes.push_back(make_mode(ev(k), es.eigenvectors().col(k), dy_e, r.names, F.dof(), T));
  }
  std::string flags;
  if (op.status & kStatusUbSaturated) flags += "; u_b saturated at the operating point";
  if (op.status & kStatusTauSaturated) flags += "; a joint torque saturated at the operating point";
  if (op.status & kStatusMuHatOnBoundary) flags += "; mu_hat on the projection bound";
  if (op.held) flags += "; the planner holds its reference (out of reach)";
  const std::string where = sc.wall ? fmt::format("in contact (force {:.2f} N, penetration {:.3f} mm",
                                                  op.f_wall_n.norm(), 1e3 * op.penetration_m)
                                    : std::string("in free space (no wall");
  const std::string hold = fmt::format("max |u_b| {:.3f} {} {} of the range{}", r.u_max, r.holds_input ? "<=" : ">",
                                       kHoldInputFraction, r.holds_input ? "" : ": BEYOND what the platform holds");
  r.why = fmt::format("rho = {:.6f} {} 1 {}, {}){}; {} mode: {}", r.rho, r.rho < 1.0 ? "<" : ">=", where, hold, flags,
                      r.rho < 1.0 ? "slowest" : "growing", r.modes.empty() ? std::string("-") : r.modes.front().text());
  return r;
}

namespace {

// contact_stability on the named shipped scenario with `vehicle` and ImpedanceController(gains), as a report.
ContactStabilityReport contact_report(const ImpedanceDesign& d, const Spec& spec, const std::string& scenario,
                                      VehicleController& vehicle, const std::string& vehicle_name) {
  const Scenario sc = load_scenario(scenario, spec.file);
  const SimulationOptions opt = simulation_options(spec, sc);
  ContactStabilityReport rep;
  rep.scenario = scenario;
  rep.vehicle = vehicle_name;
  if (opt.input_delay_s != 0.0) {
    rep.why = fmt::format("not analysed: implementation.input_delay_s = {} s (the check needs 0)", opt.input_delay_s);
  } else {
    ImpedanceController arm(spec.arm, d.gains, spec.frames.gravity);
    const ContactStability r = contact_stability(make_plant(spec, sc.q0), sc, vehicle, arm, opt);
    rep.found = r.found;
    rep.stable = r.stable;
    rep.holds_input = r.holds_input;
    rep.rho = r.rho;
    rep.u_max = r.u_max;
    rep.force_N = r.op.f_wall_n.norm();
    if (!r.modes.empty()) {
      rep.frequency_hz = r.modes.front().frequency_hz;
      rep.growth_per_s = r.modes.front().s.real();
      rep.slowest_mode = r.modes.front().text();
    }
    rep.why = r.why;
  }
  return rep;
}

}  // namespace

void add_contact_stability(ImpedanceDesign& d, const Spec& spec, VehicleController& vehicle,
                           const std::string& vehicle_name) {
  const ContactStabilityReport rep = contact_report(d, spec, "contact", vehicle, vehicle_name);
  Condition c;
  c.name = "contact operating point within the platform's hold limit";
  c.channel = "all";
  c.holds = rep.found && rep.holds_input;
  c.why = rep.found ? fmt::format(
                          "the contact scenario's loop settles on the wall with {:.2f} N needing max |u_b| = {:.3f} "
                          "(allowed {}; linearised there, rho = {:.6f})",
                          rep.force_N, rep.u_max, kHoldInputFraction, rep.rho)
                    : rep.why;
  d.checks.push_back(c);
  d.pass = d.pass && c.holds;
  // The gate: a mode with |z| >= 1 grows from any small disturbance until the end effector leaves the wall.
  Condition g;
  g.name = "coupled loop stable in contact (rho < 1)";
  g.channel = "all";
  g.holds = rep.found && rep.rho < 1.0;
  g.why = !rep.found ? "not run: " + rep.why
          : fmt::format("the contact scenario's coupled loop linearised at its contact point has rho = {:.6f} {} 1; "
                        "{} mode: {}{}",
                        rep.rho, g.holds ? "<" : ">=", g.holds ? "slowest" : "growing", rep.slowest_mode,
                        g.holds ? "" : " (the adaptive law's estimation modes are damped by adaptive.predictor_gain)");
  d.checks.push_back(g);
  d.pass = d.pass && g.holds;
  d.stability = rep;
}

void add_paper_geometry(ImpedanceDesign& d, const Spec& spec, VehicleController& vehicle,
                        const std::string& vehicle_name) {
  d.paper_geometry = contact_report(d, spec, "approach-contact-paper", vehicle, vehicle_name);
}

}  // namespace amcgen
