#include "amcgen/synthesis/impedance_design.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "amcgen/control/planner.h"
#include "amcgen/model/arm_dynamics.h"
#include "amcgen/model/json_eigen.h"
#include "amcgen/model/vehicle_model.h"
#include "amcgen/synthesis/disturbance_bound.h"

namespace amcgen {
namespace {

constexpr const char* kAxis[3] = {"x_b", "y_b", "z_b"};
constexpr int kWallAxis = 1;  // the arm reaches sideways into the wall (Sec. 3.4.2)

Eigen::VectorXd contact_pose(const Spec& spec) {
  std::array<double, kMaxArmDof> guess{};
  for (int i = 0; i < spec.arm.dof(); ++i) {
    const ArmLink& L = spec.arm.links[static_cast<std::size_t>(i)];
    guess[static_cast<std::size_t>(i)] = 0.5 * (L.q_min + L.q_max);
  }
  const IkResult ik = inverse_kinematics(spec.arm, spec.impedance.contact_b, guess);
  if (!ik.reachable) throw std::invalid_argument(fmt::format("{}: impedance.contact_b: {}", spec.file, ik.why));
  Eigen::VectorXd q(spec.arm.dof());
  for (int i = 0; i < spec.arm.dof(); ++i) q(i) = ik.q[static_cast<std::size_t>(i)];
  return q;
}

std::array<ImpedanceFigures, 3> figures_per_axis(const Spec& spec, const Eigen::VectorXd& q, const Eigen::Matrix3d& K_P,
                                                 const Eigen::Matrix3d& K_D, double v0) {
  std::array<ImpedanceFigures, 3> out;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(i);
    // Along e the law's stiffness and damping are e^T K e (the tuner's gains are diagonal).
    out[static_cast<std::size_t>(i)] =
        impedance_figures(spec.arm, q, e, e.dot(K_P * e), e.dot(K_D * e), spec.environment.k_wall,
                          spec.environment.wall_damping, v0, kDefaultDelta, spec.implementation.rate_hz, spec.frames.gravity);
  }
  return out;
}

// The moment about the body origin per unit input: M_id [B_omega; B_v] (vehicle_model.h), whose moment
// rows are I_b B_omega for the platform reading.
Eigen::MatrixXd moment_per_input(const Spec& spec) {
  const auto& st = spec.hover_model.states;
  Eigen::MatrixXd Bw(3, spec.hover_model.B.cols());
  const char* rates[3] = {"p", "q", "r"};
  for (int i = 0; i < 3; ++i) {
    const auto it = std::find(st.begin(), st.end(), rates[i]);
    if (it == st.end())
      throw std::invalid_argument(fmt::format("{}: hover_model.states has no '{}': the platform-hold check needs the "
                                              "body rates p, q, r",
                                              spec.file, rates[i]));
    Bw.row(i) = spec.hover_model.B.row(std::distance(st.begin(), it));
  }
  Eigen::MatrixXd Bv(3, spec.hover_model.B.cols());
  const char* speeds[3] = {"u", "v", "w"};
  for (int i = 0; i < 3; ++i) {
    const auto it = std::find(st.begin(), st.end(), speeds[i]);
    Bv.row(i) = it == st.end() ? Eigen::RowVectorXd::Zero(Bv.cols())
                               : Eigen::RowVectorXd(spec.hover_model.B.row(std::distance(st.begin(), it)));
  }
  if (spec.hover_model.identified_on == HoverReading::platform) return spec.vehicle.I_b * Bw;
  const Matrix6d M_id = identified_inertia(spec, paper_trim_pose());
  return M_id.topLeftCorner<3, 3>() * Bw + M_id.topRightCorner<3, 3>() * Bv;
}

// The hold figures that do not depend on the gains: u(F) = u_gravity + F u_per_N, F_hold, K_P_hold.
PlatformHold platform_hold(const Spec& spec, const Eigen::VectorXd& q) {
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(moment_per_input(spec));
  BaseMotion rest;
  rest.g_b = Eigen::Vector3d(0, 0, spec.frames.gravity);
  const Eigen::VectorXd z = Eigen::VectorXd::Zero(spec.arm.dof());
  const Eigen::Vector3d n0 = rne(spec.arm, paper_trim_pose(), z, z, rest).n_arm;
  auto u_for = [&](double F) -> Eigen::Vector4d {
    const Eigen::Vector3d dn = rne(spec.arm, q, z, z, rest, Eigen::Vector3d(0, -F, 0)).n_arm - n0;
    return -cod.solve(dn);
  };
  PlatformHold h;
  h.u_gravity = u_for(0.0);
  h.u_per_N = u_for(1.0) - h.u_gravity;
  // The largest F keeping every |u_i(F)| <= the fraction.
  const Eigen::Vector4d& du = h.u_per_N;
  double F = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    if (std::abs(h.u_gravity(i)) > kHoldInputFraction) F = 0.0;
    else if (du(i) > 0.0) F = std::min(F, (kHoldInputFraction - h.u_gravity(i)) / du(i));
    else if (du(i) < 0.0) F = std::min(F, (-kHoldInputFraction - h.u_gravity(i)) / du(i));
  }
  h.F_hold_N = F;
  const double kw = spec.environment.k_wall;
  h.K_P_hold = kw * kDefaultDelta > F ? F * kw / (kw * kDefaultDelta - F) : std::numeric_limits<double>::infinity();
  return h;
}

Condition check(std::string name, std::string channel, bool holds, std::string why) {
  Condition c;
  c.name = std::move(name);
  c.channel = std::move(channel);
  c.holds = holds;
  c.why = std::move(why);
  return c;
}

nlohmann::json figures_json(const ImpedanceFigures& f) {
  return {{"m_e", f.m_e},
          {"omega_n", f.omega_n},
          {"zeta_free", f.zeta_free},
          {"settling_time_s", f.settling_time_s},
          {"F_peak_N", f.F_peak_N},
          {"F_static_N", f.F_static_N},
          {"zeta_contact", f.zeta_contact},
          {"tau_peak_Nm", f.tau_peak_Nm},
          {"tau_ratio", f.tau_ratio},
          {"rho_free", f.rho_free},
          {"rho_contact", f.rho_contact}};
}

}  // namespace

ImpedanceDesign design_impedance(const Spec& spec) {
  ImpedanceDesign d;
  d.spec_file = spec.file;
  d.contact_b = spec.impedance.contact_b;
  const Eigen::VectorXd q = contact_pose(spec);
  d.q_contact = q.head<3>();
  const ImpedanceTune lim = spec.impedance.tune.value_or(ImpedanceTune{});
  d.F_max = lim.F_max.value_or(kDefaultFMax);
  d.zeta_min = lim.zeta_min.value_or(kDefaultZetaMin);
  d.v0 = lim.approach_speed.value_or(kDefaultApproachSpeed);
  // The platform's input range bounds the steady push the arm may exert (PlatformHold).
  d.platform = platform_hold(spec, q);
  if (spec.impedance.tune) {
    Spec limited = spec;
    ImpedanceTune& t = *limited.impedance.tune;
    // 1 % inside the hold limit, so that the hold check below is not decided by rounding.
    const double cap = 0.99 * d.platform.K_P_hold;
    if (std::isfinite(cap) && cap > 0.0) t.K_P_max = std::min(t.K_P_max.value_or(cap), cap);
    d.tune = tune_impedance(limited, q);
    d.gains.K_P = d.tune->K_P;
    d.gains.K_D = d.tune->K_D;
    d.source = "tuned";
    d.checks.push_back(check("impedance gains tuned within every limit", "all", d.tune->feasible,
                             d.tune->feasible ? fmt::format("Ipopt found gains meeting F_max = {} N, zeta_min = {} at "
                                                            "v0 = {} m/s (active: x {}; y {}; z {})",
                                                            d.F_max, d.zeta_min, d.v0, d.tune->active[0],
                                                            d.tune->active[1], d.tune->active[2])
                                              : d.tune->why));
  } else {
    d.gains.K_P = spec.impedance.K_P;
    d.gains.K_D = spec.impedance.K_D;
    d.source = "spec";
  }
  d.axis = figures_per_axis(spec, q, d.gains.K_P, d.gains.K_D, d.v0);
  d.paper_axis = figures_per_axis(spec, q, 100.0 * Eigen::Matrix3d::Identity(), 85.0 * Eigen::Matrix3d::Identity(), d.v0);

  const double T = 1.0 / spec.implementation.rate_hz;
  for (int i = 0; i < 3; ++i) {
    const ImpedanceFigures& f = d.axis[static_cast<std::size_t>(i)];
    const double kd = Eigen::Vector3d::Unit(i).dot(d.gains.K_D * Eigen::Vector3d::Unit(i));
    d.checks.push_back(check(
        "sampled impedance loop stable in free space", kAxis[i], f.rho_free < 1.0,
        fmt::format("spectral radius {:.5f} at {} Hz (m_e = {:.4f} kg, k_d T / m_e = {:.3f}; the sampled PD on a mass "
                    "is unstable through z = -1 once that passes ~2)",
                    f.rho_free, spec.implementation.rate_hz, f.m_e, kd * T / f.m_e)));
    d.checks.push_back(check("sampled impedance loop stable in contact", kAxis[i], f.rho_contact < 1.0,
                             fmt::format("spectral radius {:.5f} against k_wall = {} N/m, zeta_c = {:.3f}", f.rho_contact,
                                         spec.environment.k_wall, f.zeta_contact)));
  }
  const ImpedanceFigures& w = d.axis[kWallAxis];
  d.checks.push_back(check("first impact <= F_max", kAxis[kWallAxis], w.F_peak_N <= d.F_max,
                           fmt::format("{:.2f} N at {} m/s into k_wall = {} N/m with the reference {} m behind the wall "
                                       "(limit {} N)",
                                       w.F_peak_N, d.v0, spec.environment.k_wall, kDefaultDelta, d.F_max)));
  d.checks.push_back(check("joint torques within the servos' limits at first impact", kAxis[kWallAxis],
                           w.tau_ratio <= 1.0,
                           fmt::format("joint {} needs {:.2f} N m, {:.0f} % of its limit", w.tau_joint + 1, w.tau_peak_Nm,
                                       100.0 * w.tau_ratio)));
  d.platform.u_static = d.platform.u_gravity + w.F_static_N * d.platform.u_per_N;
  d.platform.u_peak = d.platform.u_gravity + w.F_peak_N * d.platform.u_per_N;
  const double u_static = d.platform.u_static.cwiseAbs().maxCoeff();
  d.checks.push_back(check(
      "platform holds the arm and the steady contact force", "all", u_static <= kHoldInputFraction,
      fmt::format("at the contact pose the arm's weight needs max |u_b| = {:.3f} and with the steady push of {:.2f} N "
                  "(K_P delta) {:.3f} of the [-1, 1] range (allowed {}; the first-impact peak of {:.2f} N would need "
                  "{:.3f} for its few milliseconds); the platform holds at most {:.2f} N here, K_P <= {:.0f} N/m",
                  d.platform.u_gravity.cwiseAbs().maxCoeff(), w.F_static_N, u_static, kHoldInputFraction, w.F_peak_N,
                  d.platform.u_peak.cwiseAbs().maxCoeff(), d.platform.F_hold_N, d.platform.K_P_hold)));
  d.pass = true;
  for (const Condition& c : d.checks) d.pass = d.pass && c.holds;
  return d;
}

ImpedanceGains impedance_gains(const Spec& spec) {
  if (!spec.impedance.tune) {
    ImpedanceGains g;
    g.K_P = spec.impedance.K_P;
    g.K_D = spec.impedance.K_D;
    return g;
  }
  const ImpedanceDesign d = design_impedance(spec);
  if (d.tune && !d.tune->feasible)
    throw std::domain_error(fmt::format("{}: impedance.tune: no gains meet the limits: {}", spec.file, d.tune->why));
  return d.gains;
}

namespace {

// A linearised contact report as design.json holds it (impedance.contact_stability, impedance.paper_geometry).
nlohmann::json contact_report_json(const ContactStabilityReport& c) {
  return {{"scenario", c.scenario}, {"vehicle", c.vehicle},         {"found", c.found},
          {"stable", c.stable},     {"holds_input", c.holds_input}, {"rho", c.rho},
          {"u_max", c.u_max},       {"force_N", c.force_N},         {"frequency_hz", c.frequency_hz},
          {"growth_per_s", c.growth_per_s}, {"slowest_mode", c.slowest_mode}, {"why", c.why}};
}

}  // namespace

nlohmann::json impedance_json(const ImpedanceDesign& d) {
  nlohmann::json axes = nlohmann::json::array(), paper = nlohmann::json::array(), checks = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) {
    nlohmann::json a = figures_json(d.axis[static_cast<std::size_t>(i)]);
    a["axis"] = kAxis[i];
    axes.push_back(a);
    nlohmann::json p = figures_json(d.paper_axis[static_cast<std::size_t>(i)]);
    p["axis"] = kAxis[i];
    paper.push_back(p);
  }
  for (const Condition& c : d.checks)
    checks.push_back({{"name", c.name}, {"channel", c.channel}, {"holds", c.holds}, {"why", c.why}});
  nlohmann::json j{{"K_P", to_json(Eigen::MatrixXd(d.gains.K_P))},
                   {"K_D", to_json(Eigen::MatrixXd(d.gains.K_D))},
                   {"source", d.source},
                   {"contact_b", to_json_vector(d.contact_b)},
                   {"q_contact", to_json_vector(d.q_contact)},
                   {"limits", {{"F_max", d.F_max}, {"zeta_min", d.zeta_min}, {"approach_speed", d.v0}, {"delta", kDefaultDelta}}},
                   {"axes", axes},
                   {"paper_gains_axes", paper},
                   {"platform_hold",
                    {{"u_gravity", to_json_vector(d.platform.u_gravity)},
                     {"u_static", to_json_vector(d.platform.u_static)},
                     {"u_peak", to_json_vector(d.platform.u_peak)},
                     {"F_hold_N", to_json_number(d.platform.F_hold_N)},
                     {"K_P_hold", to_json_number(d.platform.K_P_hold)},
                     {"input_fraction", kHoldInputFraction}}},
                   {"checks", checks},
                   {"verdict", d.pass ? "pass" : "fail"}};
  if (d.tune)
    j["tune"] = {{"feasible", d.tune->feasible}, {"why", d.tune->why}, {"ipopt_status", d.tune->ipopt_status},
                 {"active", {d.tune->active[0], d.tune->active[1], d.tune->active[2]}}};
  if (d.stability) j["contact_stability"] = contact_report_json(*d.stability);
  if (d.paper_geometry) {
    j["paper_geometry"] = contact_report_json(*d.paper_geometry);
    j["paper_geometry"]["authority_needed"] = d.paper_geometry->u_max / kHoldInputFraction;
  }
  if (d.confirmation) {
    const ContactConfirmation& c = *d.confirmation;
    j["confirmation"] = {{"scenario", "contact"},     {"vehicle", c.vehicle},
                         {"first_impact_N", c.first_impact_N}, {"max_force_N", c.max_force_N},
                         {"peaks_N", c.peaks_N},       {"diverged", c.diverged},
                         {"final_error_m", c.final_error_m},   {"decays", c.decays},
                         {"settled", c.settled},       {"pass", c.pass},
                         {"why", c.why}};
  }
  return j;
}

std::string impedance_markdown(const ImpedanceDesign& d) {
  std::string s = "\n## Impedance control of the arm (Sec. 3.3, eqs. (38)-(41))\n\n";
  s += fmt::format("Gains ({}): K_P = diag({:.1f}, {:.1f}, {:.1f}) N/m, K_D = diag({:.1f}, {:.1f}, {:.1f}) N s/m; the "
                   "paper uses K_P = 100 I, K_D = 85 I. Evaluated at the contact pose ^b p_e = [{:.3f}, {:.3f}, {:.3f}] m "
                   "(q = [{:.1f}, {:.1f}, {:.1f}] deg), approach speed {} m/s, reference {} m behind a wall of the spec's "
                   "stiffness; limits F_max = {} N, zeta_min = {}.\n\n",
                   d.source == "tuned" ? "tuned with Ipopt" : "from the spec", d.gains.K_P(0, 0), d.gains.K_P(1, 1),
                   d.gains.K_P(2, 2), d.gains.K_D(0, 0), d.gains.K_D(1, 1), d.gains.K_D(2, 2), d.contact_b.x(),
                   d.contact_b.y(), d.contact_b.z(), d.q_contact(0) * 180 / M_PI, d.q_contact(1) * 180 / M_PI,
                   d.q_contact(2) * 180 / M_PI, d.v0, kDefaultDelta, d.F_max, d.zeta_min);
  s += "Per body axis (each a possible contact normal; the wall of the contact scenarios is along y_b). The "
       "closed loop of eq. (40) along an axis is a mass-spring-damper with the arm's effective mass m_e there "
       "(impedance_tune.h):\n\n";
  s += "| axis | gains | m_e (kg) | zeta free | settling (s) | first impact (N) | zeta contact | torque / limit | rho free | rho contact |\n";
  s += "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (int i = 0; i < 3; ++i)
    for (int which = 0; which < 2; ++which) {
      const ImpedanceFigures& f = which == 0 ? d.axis[static_cast<std::size_t>(i)] : d.paper_axis[static_cast<std::size_t>(i)];
      s += fmt::format("| {} | {} | {:.4f} | {:.2f} | {:.2f} | {:.2f} | {:.3f} | {:.0f} % | {:.5f} | {:.5f} |\n", kAxis[i],
                       which == 0 ? "design" : "paper (100, 85)", f.m_e, f.zeta_free, f.settling_time_s, f.F_peak_N,
                       f.zeta_contact, 100.0 * f.tau_ratio, f.rho_free, f.rho_contact);
    }
  s += "\nChecks:\n\n";
  for (const Condition& c : d.checks)
    s += fmt::format("- [{}] {} ({}): {}\n", c.holds ? "ok" : "FAIL", c.name, c.channel, c.why);
  if (d.stability) {
    const ContactStabilityReport& c = *d.stability;
    s += fmt::format("\nContact stability (`contact` scenario linearised at its contact point, sampled at the control "
                     "rate, {} platform controller; `amcgen contact`): {}{}\n",
                     c.vehicle, c.why,
                     c.found && c.rho >= 1.0 ? fmt::format(". WARNING: a mode of {:.2f} Hz grows at {:.3f} 1/s (doubling in "
                                                           "{:.1f} s): the check 'coupled loop stable in contact (rho < 1)' fails",
                                                           c.frequency_hz, c.growth_per_s, std::log(2.0) / c.growth_per_s)
                                             : std::string());
  }
  if (d.paper_geometry) {
    const ContactStabilityReport& c = *d.paper_geometry;
    s += fmt::format("\nScenario 3 at the paper's geometry (`{}`: the wall at +1.8 m, the reference 1 cm behind it, the "
                     "stop 0.2 m short; reported, not a check): {}{}\n",
                     c.scenario, c.why,
                     c.found && !c.holds_input
                         ? fmt::format(". The platform cannot hold it: holding it within {} of the input range needs "
                                       "{:.2f}x the identified authority, or the moment of the arm and the push cut to "
                                       "{:.2f} of this one",
                                       kHoldInputFraction, c.u_max / kHoldInputFraction, kHoldInputFraction / c.u_max)
                         : std::string());
  }
  if (d.confirmation) {
    const ContactConfirmation& c = *d.confirmation;
    s += fmt::format("\nConfirmed in simulation (`contact` scenario, nonlinear coupled model, {} platform controller, "
                     "impedance arm): {}. {}\n",
                     c.vehicle, c.pass ? "pass" : "FAIL", c.why);
  }
  s += fmt::format("\nImpedance verdict: {}\n", d.pass ? "pass" : "fail");
  return s;
}

}  // namespace amcgen
