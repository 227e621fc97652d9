// amcgen sitl PKG --scenario NAME [--vehicle basic|adaptive] [--arm impedance|pid|joint] [--duration S]
//                 [--mission FILE] [--out DIR] [--compare-native] [--json]
// Software in the loop: the package's flight application, cross-compiled (`amcgen build PKG --for target`)
// and run under the target's emulator, flies the scenario against the host simulator in lock-step
// (codegen/sitl_link.h; the mission runs on the host). Writes DIR/<scenario>_<vehicle>_<arm>_sitl.csv (the
// simulator's log, as `amcgen simulate` writes it), the application's own log DIR/..._sitl.amclog
// (`amcgen log2csv`), and prints the figures (--json: the keys of `amcgen simulate --json` plus "sitl",
// the application's summary). --mission FILE flies the application's on-board mission instead of the host's
// (templates/runtime/mission.hpp: its reference and a sweep phase's chirp on u_b, as on the vehicle; the
// scenario gives the plant, the start and the noise, and its planner's reference stays in the host's log,
// so the figures are against it). --compare-native flies the same generated controller natively (the host
// build through dlopen, codegen/loaded_controller.h) and reports both and their largest relative
// difference. Exit status: 0 done, 1 the flight diverged or failed, 2 bad input.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "amcgen/sim/scenario.h"
#include "amcgen/sim/sim_output.h"
#include "amcgen/sim/simulator.h"
#include "codegen/design_data.h"
#include "codegen/generate.h"
#include "codegen/loaded_controller.h"
#include "codegen/sitl_link.h"
#include "commands.h"

namespace amcgen::cli {
namespace {

namespace fs = std::filesystem;

struct SitlOpts {
  std::string pkg, scenario, vehicle = "adaptive", arm = "impedance", out, mission;
  double duration = 0.0;
  bool json = false, native = false;
};

// The figures of one flight, under the key names of `amcgen simulate --json`.
nlohmann::json figures(const Scenario& sc, const SimulationResult& res) {
  const ErrorMetrics m = error_metrics(res.log);
  const EndEffectorMetrics ee = end_effector_metrics(res.log);
  const double t_touch = first_contact_time(res.log);
  const double t_gone = sc.wall ? sc.wall->vanish_at : std::numeric_limits<double>::infinity();
  const EndEffectorMetrics eec = t_touch >= 0.0 ? end_effector_metrics(res.log, t_touch, t_gone) : EndEffectorMetrics{};
  auto ch = [](const std::array<double, 6>& v) {
    nlohmann::json j = nlohmann::json::object();
    for (std::size_t i = 0; i < v.size(); ++i) j[kErrorChannels[i]] = v[i];
    return j;
  };
  auto xyz = [](const std::array<double, 3>& a) { return nlohmann::json{{"x_e", a[0]}, {"y_e", a[1]}, {"z_e", a[2]}}; };
  return {{"rmse", ch(m.rmse)},
          {"max_abs_dev", ch(m.max_abs_dev)},
          {"contact",
           {{"first_impact_N", res.contact.first_impact_N},
            {"max_force_N", res.contact.max_force_N},
            {"impacts", res.contact.impacts},
            {"first_contact_s", t_touch}}},
          {"end_effector",
           {{"rmse", xyz(ee.rmse)},
            {"max_abs_dev", xyz(ee.max_abs_dev)},
            {"final_error_m", ee.final_error_m},
            {"in_contact", {{"rows", eec.rows}, {"max_abs_dev", xyz(eec.max_abs_dev)}}}}},
          {"diverged", res.diverged},
          {"diverged_why", res.diverged_why},
          {"rows", res.log.size()}};
}

// The largest |a - b| / |b| over the numbers of two figure sets, for |b| above `floor` (a figure of
// 1e-12 m is rounding, and its relative difference says nothing).
double max_relative(const nlohmann::json& a, const nlohmann::json& b, double floor, std::string& where,
                    const std::string& path = "") {
  double worst = -1.0;
  for (auto it = b.begin(); it != b.end(); ++it) {
    if (!a.is_object() || !a.contains(it.key())) continue;
    const std::string key = path.empty() ? it.key() : path + "." + it.key();
    std::string w = key;
    double r = 0.0;
    if (it->is_object()) {
      r = max_relative(a.at(it.key()), *it, floor, w, key);
    } else if (it->is_number() && std::fabs(it->get<double>()) > floor) {
      r = std::fabs(a.at(it.key()).get<double>() - it->get<double>()) / std::fabs(it->get<double>());
    } else {
      continue;
    }
    if (r > worst) {
      worst = r;
      where = w;
    }
  }
  return std::max(worst, 0.0);
}

int run_sitl(const SitlOpts& o) {
  const codegen::DesignData d = codegen::read_design((fs::path(o.pkg) / "design.json").string());
  const Spec spec = codegen::design_spec(d);
  const Scenario sc = load_scenario(o.scenario);
  SimulationOptions opts = simulation_options(spec, sc);
  if (o.duration > 0.0) opts.duration = o.duration;
  const Plant plant = make_plant(spec, sc.q0);
  const bool adaptive = o.vehicle == "adaptive", impedance = o.arm == "impedance";
  const fs::path dir = o.out.empty() ? fs::path("out") / "sitl" / sc.name : fs::path(o.out);
  fs::create_directories(dir);
  const std::string stem = fmt::format("{}_{}_{}", sc.name, o.vehicle, o.arm);
  const std::string log_path = (dir / (stem + "_sitl.amclog")).string();

  MotionPlanner planner(plant.arm, planner_config(sc, plant.arm));
  codegen::SitlLink link(o.pkg, adaptive, impedance, log_path, o.mission);
  const SimulationResult res = simulate(plant, sc, planner, link, opts);
  const nlohmann::json app = link.finish();
  const std::string csv = (dir / (stem + "_sitl.csv")).string();
  write_csv(csv, res.log, spec.arm.dof());

  nlohmann::json j = figures(sc, res);
  j["scenario"] = sc.name;
  j["vehicle"] = o.vehicle;
  j["arm"] = o.arm;
  j["duration_s"] = opts.duration;
  j["rate_hz"] = opts.rate_hz;
  j["planner_refusals"] = res.planner_refusals;
  j["approach_done_s"] = res.approach_done_s;
  j["wall_time_s"] = res.wall_time_s;
  j["csv"] = csv;
  j["log"] = log_path;
  if (!o.mission.empty()) j["mission"] = o.mission;
  j["sitl"] = app;
  j["sitl"]["safe_periods_seen"] = link.safe_periods();
  if (o.native) {
    MotionPlanner planner2(plant.arm, planner_config(sc, plant.arm));
    codegen::LoadedController native(o.pkg, adaptive, impedance);
    const SimulationResult nres = simulate(plant, sc, planner2, native, opts);
    j["native"] = figures(sc, nres);
    std::string where;
    const double rel = max_relative(j, j["native"], 1e-9, where);
    j["native_max_relative_difference"] = rel;
    j["native_max_relative_difference_at"] = where;
  }
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("{}: SITL under {} of {}: {} periods, {} overruns, {} in the safe state; step {:.1f} us "
                             "mean, {:.1f} us max (period {:.0f} us)\n",
                             sc.name, "the target's emulator", o.pkg, app.value("periods", 0), app.value("overruns", 0),
                             app.value("safe_periods", 0), app.value("tick_us_mean", 0.0),
                             app.value("tick_us_max", 0.0), app.value("period_us", 0.0));
    std::string rm = "  RMSE     ";
    for (const char* c : kErrorChannels) rm += fmt::format(" {} {:.5g}", c, j["rmse"][c].get<double>());
    std::cout << rm << "\n";
    if (o.native)
      std::cout << fmt::format("  native: largest relative difference {:.3g} ({})\n",
                               j["native_max_relative_difference"].get<double>(),
                               j["native_max_relative_difference_at"].get<std::string>());
    std::cout << "  wrote " << csv << "\n  wrote " << log_path << "\n";
  }
  return res.diverged ? 1 : 0;
}

}  // namespace

Runner add_sitl(CLI::App& app) {
  auto o = std::make_shared<SitlOpts>();
  auto* sub = app.add_subcommand("sitl", "Fly the package's flight application under the target's emulator "
                                         "against the host simulator");
  sub->add_option("PKG", o->pkg, "a package folder built with `amcgen build PKG --for target`")
      ->required()
      ->check(CLI::ExistingDirectory);
  sub->add_option("--scenario", o->scenario, "a scenario of design/scenarios/ or a .yaml path")->required();
  sub->add_option("--vehicle", o->vehicle, "basic | adaptive")
      ->check(CLI::IsMember({"basic", "adaptive"}))
      ->capture_default_str();
  sub->add_option("--arm", o->arm, "impedance | pid | joint")
      ->check(CLI::IsMember({"impedance", "pid", "joint"}))
      ->capture_default_str();
  sub->add_option("--duration", o->duration, "simulated time in s (default: the scenario's)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--out", o->out, "output folder (default out/sitl/<scenario>)");
  auto* mission = sub->add_option("--mission", o->mission,
                                  "fly the application's on-board mission file (amc_flight --mission) instead "
                                  "of the host's")
                      ->check(CLI::ExistingFile);
  sub->add_flag("--compare-native", o->native, "also fly the host build natively and compare the figures")
      ->excludes(mission);
  sub->add_flag("--json", o->json, "print the figures as JSON");
  return [o]() -> int { return run_sitl(*o); };
}

}  // namespace amcgen::cli
