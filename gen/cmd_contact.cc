// amcgen contact SPEC [--scenario NAME|FILE] [--vehicle basic|adaptive] [--json]
//   Will the contact hold? The coupled closed loop of a wall scenario linearised at its operating point
//   in contact and sampled at the control rate (sim/contact_stability.h): the operating point, rho and
//   the slowest modes with their shapes. Exit status 0 stable, 1 unstable or no operating point, 2 bad input.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "amcgen/model/error.h"
#include "amcgen/model/spec.h"
#include "amcgen/sim/contact_stability.h"
#include "amcgen/sim/controller_factory.h"
#include "commands.h"

namespace amcgen::cli {
namespace {

struct ContactOpts {
  std::string spec, scenario = "contact", vehicle = "adaptive";
  bool json = false;
};

nlohmann::json complex_json(const std::complex<double>& c) { return nlohmann::json::array({c.real(), c.imag()}); }

nlohmann::json stability_json(const ContactStability& r) {
  nlohmann::json modes = nlohmann::json::array();
  for (const ContactMode& m : r.modes) {
    nlohmann::json shape = nlohmann::json::object();
    for (const auto& p : m.shape) shape[p.first] = p.second;
    modes.push_back(
        {{"z", complex_json(m.z)}, {"s", complex_json(m.s)}, {"frequency_hz", m.frequency_hz}, {"shape", shape}});
  }
  nlohmann::json j = {{"scenario", r.scenario},   {"found", r.found}, {"stable", r.stable}, {"rho", r.rho},
                      {"states", r.names.size()}, {"why", r.why},     {"modes", modes}};
  if (r.found) {
    const ContactOperatingPoint& op = r.op;
    nlohmann::json q = nlohmann::json::array(), tau = nlohmann::json::array();
    for (std::size_t i = 0; i < r.op.arm_dof; ++i) {
      q.push_back(op.plant.q[i]);
      tau.push_back(op.tau[i]);
    }
    j["operating_point"] = {{"t", op.t},
                            {"q", q},
                            {"tau", tau},
                            {"p_b", {op.plant.p.x(), op.plant.p.y(), op.plant.p.z()}},
                            {"force_N", op.f_wall_n.norm()},
                            {"penetration_m", op.penetration_m},
                            {"u_b", {op.u_b(0), op.u_b(1), op.u_b(2), op.u_b(3)}},
                            {"status", op.status},
                            {"newton_iterations", op.iterations},
                            {"residual", op.residual}};
  }
  return j;
}

int run(const ContactOpts& o) {
  const Spec spec = load_spec(o.spec);
  const Scenario sc = load_scenario(o.scenario, spec.file);
  if (sc.joints != JointMotion::hold || sc.sweep)
    throw InputError(sc.file, 0, sc.sweep ? "sweep" : "joints",
                     "the joints or the inputs keep moving: no operating point to linearise at");
  const SimulationOptions opt = simulation_options(spec, sc);
  const Plant plant = make_plant(spec, sc.q0);
  const auto vehicle = make_vehicle_controller(o.vehicle, spec, opt);
  const auto arm = make_arm_controller("impedance", spec, opt);
  const ContactStability r = contact_stability(plant, sc, *vehicle, *arm, opt);
  if (o.json) {
    std::cout << stability_json(r).dump(2) << "\n";
  } else {
    std::cout << fmt::format("{} ({} platform, impedance arm): {}\n", sc.name, o.vehicle,
                             r.stable ? "stable" : "NOT stable");
    std::cout << "  " << r.why << "\n";
    for (std::size_t i = 1; i < r.modes.size(); ++i) std::cout << "  next: " << r.modes[i].text() << "\n";
  }
  return r.stable ? 0 : 1;
}

}  // namespace

Runner add_contact(CLI::App& app) {
  auto o = std::make_shared<ContactOpts>();
  auto* sub = app.add_subcommand(
      "contact", "linearise the coupled closed loop of a wall scenario at its contact point: does the contact hold?");
  sub->add_option("SPEC", o->spec, "design spec")->required();
  sub->add_option("--scenario", o->scenario, "a scenario with a wall (default: contact)");
  sub->add_option("--vehicle", o->vehicle, "platform controller")->check(CLI::IsMember({"basic", "adaptive"}));
  sub->add_flag("--json", o->json, "print JSON: found, stable, rho, why, modes, operating_point");
  return [o] { return run(*o); };
}

}  // namespace amcgen::cli
