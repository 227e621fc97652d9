#include "amcgen/sim/simulator.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include "amcgen/control/basic_controller.h"
#include "amcgen/control/planner.h"
#include "amcgen/model/arm_dynamics.h"
#include "amcgen/model/arm_kinematics.h"

namespace amcgen {

const std::array<const char*, 6> kErrorChannels = {"x_b", "y_b", "z_b", "phi", "theta", "psi"};

namespace {

Eigen::VectorXd joint_vector(const std::array<double, kMaxArmDof>& a, int n) {
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = a[static_cast<std::size_t>(i)];
  return v;
}

// What the arm adds to eq. (5), as the disturbance mu_m of eq. (4): M_id^-1 (W_arm - W_arm^id) in eta's
// order, W_arm = [n_arm; f_arm] the arm's wrench on the platform and W_arm^id the part of it the
// identified model contains: the arm at rest in the trim pose on a level platform (platform reading), or
// the arm locked at q0 moving with the base (vehicle reading: eq. (5) is the flown vehicle's).
Eigen::Matrix<double, 9, 1> mu_of(const Plant& plant, const ArmWrench& w, const BaseMotion& base) {
  const int n = plant.body.dof;
  Vector6d W;
  W << w.n_arm, w.f_arm;
  if (plant.vehicle.reading == HoverReading::vehicle) {
    const Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    const ArmWrench locked = rne(plant.arm, joint_vector(plant.q0, n), z, z, base);
    W.head<3>() -= locked.n_arm;
    W.tail<3>() -= locked.f_arm;
  } else {
    W.head<3>() -= plant.n_trim_b;
    W.tail<3>() -= plant.f_trim_b;
  }
  const Vector6d a = plant.M_id_ldlt.solve(W);
  Eigen::Matrix<double, 9, 1> mu = Eigen::Matrix<double, 9, 1>::Zero();
  mu.segment<3>(0) = a.tail<3>();
  mu.segment<3>(3) = a.head<3>();
  return mu;
}

// a: the coupled body's accelerations forward_dynamics(plant.body, s, u).
Eigen::Matrix<double, 9, 1> arm_disturbance(const Plant& plant, const MultibodyState& s, const MultibodyInput& u,
                                            const MultibodyAccel& a) {
  const int n = plant.body.dof;
  if (n == 0) return Eigen::Matrix<double, 9, 1>::Zero();
  BaseMotion base;
  base.v = s.v_b;
  base.omega = s.w_b;
  base.v_dot = a.v_b_dot;
  base.omega_dot = a.w_b_dot;
  base.g_b = s.att.toRotationMatrix().transpose() * Eigen::Vector3d(0, 0, plant.body.g);
  const Eigen::Vector3d f_ext_b = s.att.toRotationMatrix().transpose() * u.f_ext_n;
  const ArmWrench w = rne(plant.arm, joint_vector(s.q, n), joint_vector(s.qd, n), joint_vector(a.qdd, n), base, f_ext_b);
  return mu_of(plant, w, base);
}

// Vehicle model (i): eq. (4), the arm on the moving base by its own dynamics (its base accelerates as
// eq. (5) says, explicitly) and mu_m what it adds (into *mu when given: the disturbance this plant applies).
MultibodyDerivative identified_derivative(const Plant& plant, const MultibodyState& s, const MultibodyInput& in,
                                          const Eigen::Vector4d& u_b, Eigen::Matrix<double, 9, 1>* mu = nullptr) {
  const int n = plant.body.dof;
  const Eigen::Matrix3d R = s.att.toRotationMatrix();
  Eigen::Matrix<double, 9, 1> eta;
  eta << s.v_b, s.w_b, euler_from_rotation(R);
  Eigen::Matrix<double, 9, 1> eta_dot = plant.vehicle.A_b * eta + plant.vehicle.B_b * u_b;
  MultibodyDerivative d;
  d.p_dot = R * s.v_b;
  const Eigen::Quaterniond w(0.0, s.w_b.x(), s.w_b.y(), s.w_b.z());
  d.att_dot = 0.5 * (s.att * w).coeffs();
  d.q_dot = s.qd;
  if (n > 0) {
    BaseMotion base;
    base.v = s.v_b;
    base.omega = s.w_b;
    base.v_dot = eta_dot.segment<3>(0);
    base.omega_dot = eta_dot.segment<3>(3);
    base.g_b = R.transpose() * Eigen::Vector3d(0, 0, plant.body.g);
    const Eigen::VectorXd q = joint_vector(s.q, n), qd = joint_vector(s.qd, n);
    const Eigen::Vector3d f_ext_b = R.transpose() * in.f_ext_n;
    const Eigen::VectorXd bias = rne(plant.arm, q, qd, Eigen::VectorXd::Zero(n), base, f_ext_b).tau;
    Eigen::MatrixXd Mm = M_m(plant.arm, q);
    for (int i = 0; i < n; ++i) Mm(i, i) += plant.arm.links[static_cast<std::size_t>(i)].armature;
    const Eigen::VectorXd qdd = Mm.ldlt().solve(joint_vector(in.tau, n) - bias);
    for (int i = 0; i < n; ++i) d.qd_dot[static_cast<std::size_t>(i)] = qdd(i);
    const Eigen::Matrix<double, 9, 1> mu_m = mu_of(plant, rne(plant.arm, q, qd, qdd, base, f_ext_b), base);
    eta_dot += mu_m;
    if (mu) *mu = mu_m;
  } else if (mu) {
    mu->setZero();
  }
  d.v_dot = eta_dot.segment<3>(0);
  d.w_dot = eta_dot.segment<3>(3);
  return d;
}

}  // namespace

Plant make_plant(const Spec& spec, const std::array<double, kMaxArmDof>& q0) {
  Plant p;
  p.arm = spec.arm;
  for (const auto& L : spec.arm.links) p.m_arm += L.mass;
  p.body = make_multibody(spec.vehicle.m_b, spec.vehicle.I_b, spec.arm, spec.frames.gravity);
  p.vehicle = make_vehicle_model(spec, p.body, q0);
  p.M_id_ldlt.compute(p.vehicle.M_id);
  p.q0 = q0;
  const int n = spec.arm.dof();
  if (n > 0) {
    BaseMotion rest;
    rest.g_b = Eigen::Vector3d(0, 0, spec.frames.gravity);
    const Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    const ArmWrench w = rne(spec.arm, joint_vector(q0, n), z, z, rest);
    p.f_trim_b = w.f_arm;
    p.n_trim_b = w.n_arm;
  }
  return p;
}

Eigen::Vector3d wall_force(const WallSpec& wall, double k_default, double t, const Eigen::Vector3d& p_e,
                           const Eigen::Vector3d& v_e) {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  if (t >= wall.vanish_at) return f;
  const double pen = p_e.y() - wall.y;
  if (pen <= 0.0) return f;
  const double k = wall.k > 0.0 ? wall.k : k_default;
  f.y() = std::min(0.0, -k * pen - wall.damping * v_e.y());  // a wall pushes, never pulls
  return f;
}

MultibodyInput plant_input(const Plant& plant, const MultibodyState& x, const Eigen::Vector4d& u_b,
                           const std::array<double, kMaxArmDof>& tau, const WallSpec* wall, double k_wall, double t) {
  MultibodyInput in;
  const Eigen::Vector3d Phi = euler_from_rotation(x.att.toRotationMatrix());
  const Wrench W = vehicle_wrench(plant.vehicle, x.v_b, x.w_b, Phi, u_b);
  in.F_b = W.F;
  in.M_b = W.M;
  in.tau = tau;
  if (wall) {
    const EndEffectorMotion e = end_effector_motion(plant.body, x);
    in.f_ext_n = wall_force(*wall, k_wall, t, e.p, e.v);
  }
  return in;
}

SimulationOptions simulation_options(const Spec& spec, const Scenario& sc) {
  SimulationOptions o;
  o.duration = sc.duration;
  o.rate_hz = spec.implementation.rate_hz;
  o.plant_rate_hz = std::max(1000.0, spec.implementation.plant_rate_hz);
  o.input_delay_s = spec.implementation.input_delay_s;
  o.k_wall = spec.environment.k_wall;
  return o;
}

SimulationResult simulate(const Plant& plant, const Scenario& sc, VehicleController& vehicle, ArmController& arm_ctrl,
                          const SimulationOptions& opt) {
  MotionPlanner planner(plant.arm, planner_config(sc, plant.arm));
  CompositeController controller(plant.arm, vehicle, arm_ctrl);
  return simulate(plant, sc, planner, controller, opt);
}

SimulationResult simulate(const Plant& plant, const Scenario& sc, MotionPlanner& planner,
                          PeriodController& controller, const SimulationOptions& opt) {
  const auto t_wall0 = std::chrono::steady_clock::now();
  const int n = plant.body.dof;
  const int substeps = std::max(1, static_cast<int>(std::ceil(opt.plant_rate_hz / opt.rate_hz - 1e-9)));
  const double T = 1.0 / opt.rate_hz, dt = T / substeps;
  const long periods = std::lround(opt.duration * opt.rate_hz);
  const long delay_steps = std::lround(opt.input_delay_s / dt);

  SimulationResult res;
  res.plant_rate_hz = opt.rate_hz * substeps;
  res.log.reserve(static_cast<std::size_t>(periods));

  MultibodyState s;
  s.p = sc.p0;
  s.att = Eigen::Quaterniond(Eigen::AngleAxisd(sc.psi0, Eigen::Vector3d::UnitZ()));
  s.q = sc.q0;

  std::mt19937_64 rng(sc.noise.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  auto noise = [&](double sd) { return sd > 0.0 ? sd * N01(rng) : 0.0; };

  struct Command {
    Eigen::Vector4d u_b = Eigen::Vector4d::Zero();
    std::array<double, kMaxArmDof> tau{};
  };
  std::vector<Command> issued;  // one per control period
  issued.reserve(static_cast<std::size_t>(periods));
  // Before any command arrives the actuators hold trim (u_b = 0) and the servos hold the arm's weight.
  Command initial;
  {
    BaseMotion rest;
    rest.g_b = Eigen::Vector3d(0, 0, plant.body.g);
    if (n > 0) {
      const Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
      const ArmWrench w = rne(plant.arm, joint_vector(sc.q0, n), z, z, rest);
      for (int i = 0; i < n; ++i) initial.tau[static_cast<std::size_t>(i)] = w.tau(i);
    }
  }
  auto applied_at = [&](long step) -> const Command& {
    const long from = step - delay_steps;
    if (from < 0) return initial;
    return issued[static_cast<std::size_t>(from / substeps)];
  };

  bool in_contact = false;
  double episode_peak = 0.0;
  const WallSpec* wall = sc.wall ? &*sc.wall : nullptr;
  long step = 0;

  for (long k = 0; k < periods && !res.diverged; ++k) {
    const double t = static_cast<double>(k) * T;
    const Eigen::Matrix3d R = s.att.toRotationMatrix();
    Sensors sens;
    sens.t = t;
    sens.p_n = s.p + Eigen::Vector3d(noise(sc.noise.position_sd), noise(sc.noise.position_sd), noise(sc.noise.position_sd));
    sens.Phi = euler_from_rotation(R);
    sens.v_b = s.v_b;
    sens.w_b = s.w_b;
    for (int i = 0; i < 3; ++i) {
      sens.Phi(i) += noise(sc.noise.attitude_sd);
      sens.v_b(i) += noise(sc.noise.velocity_sd);
      sens.w_b(i) += noise(sc.noise.rate_sd);
    }
    for (int i = 0; i < n; ++i) {
      const auto j = static_cast<std::size_t>(i);
      sens.q[j] = s.q[j] + noise(sc.noise.joint_sd);
      sens.qd[j] = s.qd[j];
    }

    const PeriodReference ref = planner.plan(sens);
    const ControlOutput out = controller.step(sens, ref);
    const VehicleReference& vref = ref.vehicle;
    const ArmReference aref = arm_reference(ref, sens);
    // The actuators' own limits, whatever the controller sends.
    Command cmd;
    cmd.u_b = out.u_b;
    if (sc.sweep) cmd.u_b += sweep_input(*sc.sweep, t);  // re-identification: the chirp on top (sweep.h)
    cmd.u_b = cmd.u_b.cwiseMax(-1.0).cwiseMin(1.0);
    for (int i = 0; i < n; ++i) {
      const auto j = static_cast<std::size_t>(i);
      const double lim = plant.arm.links[j].tau_max;
      cmd.tau[j] = std::clamp(out.tau[j], -lim, lim);
    }
    issued.push_back(cmd);

    // The plant's forces at any RK stage: held commands, state-dependent aerodynamics and wall.
    auto input_at = [&](const MultibodyState& x, const Command& c, double time) {
      return plant_input(plant, x, c.u_b, c.tau, wall, opt.k_wall, time);
    };

    // Log the state at t with the command the actuators see now. The nonlinear plant's accelerations there
    // are also the first RK4 stage of the period's first step (same state, command and time): k1_now.
    MultibodyDerivative k1_now;
    {
      const Command& now = applied_at(step);
      const MultibodyInput in = input_at(s, now, t);
      LogRow row;
      row.t = t;
      row.p = s.p;
      row.Phi = euler_from_rotation(R);
      row.v_b = s.v_b;
      row.w_b = s.w_b;
      row.p_d = vref.p_d;
      row.psi_d = vref.psi_d;
      row.u_b = now.u_b;
      row.q = s.q;
      row.q_d = aref.q_d;
      row.tau = now.tau;
      row.p_e_n = end_effector_position(plant.body, s);
      row.p_e_b = R.transpose() * (row.p_e_n - s.p);
      row.p_e_d_b = aref.p_e_d;
      row.f_ext_n = in.f_ext_n;
      if (opt.plant == PlantModel::nonlinear) {
        const MultibodyAccel a = forward_dynamics(plant.body, s, in);
        row.mu_m = arm_disturbance(plant, s, in, a);
        k1_now = derivative(s, a);
      } else
        identified_derivative(plant, s, in, now.u_b, &row.mu_m);
      row.diagnostics = controller.diagnostics();
      row.arm_reachable = !ref.held;
      row.status = out.status;
      res.log.push_back(std::move(row));
    }

    for (int j = 0; j < substeps; ++j, ++step) {
      const Command& c = applied_at(step);
      const double t0 = t + j * dt;
      auto input = [&](const MultibodyState& x) { return input_at(x, c, t0); };
      if (opt.plant == PlantModel::nonlinear && j == 0)
        s = rk4_step_from(plant.body, s, k1_now, input, dt);
      else if (opt.plant == PlantModel::nonlinear)
        s = rk4_step_with(plant.body, s, input, dt);
      else
        s = rk4_step_derivative(s, [&](const MultibodyState& x) { return identified_derivative(plant, x, input_at(x, c, t0), c.u_b); },
                                dt, n);
      if (wall) {
        const EndEffectorMotion e = end_effector_motion(plant.body, s);
        const double f = wall_force(*wall, opt.k_wall, t0 + dt, e.p, e.v).norm();
        if (f > 0.0) {
          if (!in_contact) {
            ++res.contact.impacts;
            episode_peak = 0.0;
            res.contact.peaks_N.push_back(0.0);
          }
          in_contact = true;
          episode_peak = std::max(episode_peak, f);
          res.contact.peaks_N.back() = episode_peak;
          if (res.contact.impacts == 1) res.contact.first_impact_N = episode_peak;
          res.contact.max_force_N = std::max(res.contact.max_force_N, f);
        } else {
          in_contact = false;
        }
      }
      const Eigen::Vector3d Phi = euler_from_rotation(s.att.toRotationMatrix());
      bool finite = s.p.allFinite() && s.v_b.allFinite() && s.w_b.allFinite() && s.att.coeffs().allFinite();
      for (int i = 0; i < n; ++i) finite = finite && std::isfinite(s.qd[static_cast<std::size_t>(i)]);
      if (!finite) {
        res.diverged = true;
        res.diverged_why = fmt::format("state not finite at t = {:.4f} s", t0 + dt);
      } else if ((s.p - vref.p_d).norm() > 20.0) {
        res.diverged = true;
        res.diverged_why = fmt::format("platform {:.1f} m from its reference at t = {:.3f} s", (s.p - vref.p_d).norm(), t0 + dt);
      } else if (std::abs(Phi(0)) > 1.4 || std::abs(Phi(1)) > 1.4) {
        res.diverged = true;
        res.diverged_why = fmt::format("attitude beyond 80 deg (phi {:.1f}, theta {:.1f} deg) at t = {:.3f} s",
                                       Phi(0) * 180 / M_PI, Phi(1) * 180 / M_PI, t0 + dt);
      }
      if (res.diverged) break;
    }
  }
  res.plant_steps = step;
  res.approach_done_s = planner.approach_done_s();
  res.planner_refusals = planner.refusals();
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_wall0).count();
  return res;
}

ErrorMetrics error_metrics(const std::vector<LogRow>& log, double t_from) {
  ErrorMetrics m;
  std::array<double, 6> sq{};
  long count = 0;
  for (const LogRow& r : log) {
    if (r.t < t_from) continue;
    const double deg = 180.0 / M_PI;
    const std::array<double, 6> e = {r.p.x() - r.p_d.x(), r.p.y() - r.p_d.y(), r.p.z() - r.p_d.z(),
                                     r.Phi(0) * deg, r.Phi(1) * deg, wrap_angle(r.Phi(2) - r.psi_d) * deg};
    for (std::size_t i = 0; i < 6; ++i) {
      sq[i] += e[i] * e[i];
      m.max_abs_dev[i] = std::max(m.max_abs_dev[i], std::abs(e[i]));
    }
    ++count;
  }
  for (std::size_t i = 0; i < 6; ++i) m.rmse[i] = count > 0 ? std::sqrt(sq[i] / static_cast<double>(count)) : 0.0;
  return m;
}

EndEffectorMetrics end_effector_metrics(const std::vector<LogRow>& log, double t_from, double t_to) {
  EndEffectorMetrics m;
  std::array<double, 3> sq{};
  for (const LogRow& r : log) {
    if (r.t < t_from || r.t > t_to) continue;
    const Eigen::Vector3d e = r.p_e_n - (r.p + R_nb(r.Phi) * r.p_e_d_b);
    for (int i = 0; i < 3; ++i) {
      const auto k = static_cast<std::size_t>(i);
      sq[k] += e(i) * e(i);
      m.max_abs_dev[k] = std::max(m.max_abs_dev[k], std::abs(e(i)));
    }
    m.final_error_m = e.norm();
    ++m.rows;
  }
  for (std::size_t i = 0; i < 3; ++i) m.rmse[i] = m.rows > 0 ? std::sqrt(sq[i] / static_cast<double>(m.rows)) : 0.0;
  return m;
}

double first_contact_time(const std::vector<LogRow>& log) {
  for (const LogRow& r : log)
    if (r.f_ext_n.norm() > 0.0) return r.t;
  return -1.0;
}

}  // namespace amcgen
