// amcgen simulate SPEC --scenario NAME [--vehicle basic|adaptive] [--arm pid|impedance|joint]
//                     [--duration S] [--out DIR] [--json]
// Runs the closed loop of the spec's plant and the named controllers through a scenario
// (design/scenarios/NAME.yaml or a .yaml path) and writes DIR/<scenario>_<vehicle>_<arm>.csv and
// its plots (DIR defaults to out/<spec file name>/<scenario>). Exit status: 0 done, 1 the run
// diverged (files and report still written) or the controller cannot be built from the spec
// (no K_des), 2 bad input (nothing written).
#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <iostream>
#include <nlohmann/json.hpp>

#include "amcgen/control/planner.h"
#include "amcgen/ident/hover_model_yaml.h"
#include "amcgen/model/error.h"
#include "amcgen/model/spec.h"
#include "amcgen/sim/controller_factory.h"
#include "amcgen/sim/scenario.h"
#include "amcgen/sim/sim_output.h"
#include "amcgen/sim/simulator.h"
#include "codegen/design_data.h"
#include "codegen/loaded_controller.h"
#include "codegen/package.h"
#include "commands.h"

namespace amcgen::cli {
namespace {

// A name safe to put in a file name: anything but letters, digits, '.', '-', '_' becomes '_'.
std::string file_token(const std::string& s) {
  std::string r;
  for (char c : s) r += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_') ? c : '_';
  return r.empty() ? "_" : r;
}

nlohmann::json channels(const std::array<double, 6>& v) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = 0; i < v.size(); ++i) j[kErrorChannels[i]] = v[i];
  return j;
}

// The paper's legends: BC / AC for the platform (Figs. 7, 13-14), OC / IC for the arm (Fig. 9).
std::string legend(const std::string& kind, const std::string& vehicle, const std::string& arm) {
  if (kind == "contact" || kind == "approach") return arm == "impedance" ? "IC" : "OC";
  return vehicle == "adaptive" ? "AC" : "BC";
}

struct SimulateOpts {
  std::string spec, scenario, vehicle = "basic", arm = "pid", out, controller;
  double duration = 0.0;
  std::string plant = "nonlinear";
  bool json = false;
  CLI::Option* duration_opt = nullptr;
};

void add_simulate_options(CLI::App* sub, SimulateOpts& o) {
  sub->add_option("SPEC", o.spec, "design spec")->required();
  sub->add_option("--scenario", o.scenario, "a scenario of design/scenarios/ (e.g. hover-swing) or a .yaml path")
      ->required();
  sub->add_option("--vehicle", o.vehicle, "platform controller")
      ->check(CLI::IsMember(vehicle_controller_names()))
      ->capture_default_str();
  sub->add_option("--arm", o.arm, "arm controller (joint = the PID on the joint references)")
      ->check(CLI::IsMember(arm_controller_names()))
      ->capture_default_str();
  o.duration_opt = sub->add_option("--duration", o.duration, "simulated time in s (default: the scenario's)");
  sub->add_option("--out", o.out, "output folder (default out/<spec>/<scenario>)");
  sub->add_option("--plant", o.plant, "vehicle model: nonlinear (eqs. (1)-(3) coupled to the arm) or identified (eq. (4))")
      ->check(CLI::IsMember({"nonlinear", "identified"}));
  sub->add_option("--controller", o.controller,
                  "a generated package (amcgen generate; amcgen build --for host): fly its host build, loaded "
                  "through its C ABI, in place of the reference controllers (--vehicle basic|adaptive and "
                  "--arm pid|impedance choose its modes)");
  sub->add_flag("--json", o.json,
                "print JSON: rmse, max_abs_dev, contact, diverged, diverged_why, wall_time_s, sim_time_s, "
                "realtime_factor, plant_rate_hz, csv, plots");
}

// The figures of a finished run.
struct RunMetrics {
  ErrorMetrics m;
  EndEffectorMetrics ee, ee_contact;  // ee_contact: while in contact (rows = 0 if never)
  double t_touch = -1.0;              // first contact, s (< 0: none)
  double sim_time = 0.0, rtf = 0.0;   // simulated time (s) and real-time factor
};

RunMetrics run_metrics(const Scenario& sc, const SimulationResult& res) {
  RunMetrics r;
  r.m = error_metrics(res.log);
  r.ee = end_effector_metrics(res.log);
  // While in contact: from the first touch until the wall vanishes (or the run ends).
  r.t_touch = first_contact_time(res.log);
  const double t_gone = sc.wall ? sc.wall->vanish_at : std::numeric_limits<double>::infinity();
  r.ee_contact = r.t_touch >= 0.0 ? end_effector_metrics(res.log, r.t_touch, t_gone) : EndEffectorMetrics{};
  r.sim_time = res.plant_rate_hz > 0 ? static_cast<double>(res.plant_steps) / res.plant_rate_hz : 0.0;
  r.rtf = res.wall_time_s > 0 ? r.sim_time / res.wall_time_s : 0.0;
  return r;
}

struct RunFiles {
  std::string csv;
  std::vector<std::string> plots, warnings;
};

// DIR: --out, or out/<spec>/<scenario>.
std::filesystem::path out_dir(const SimulateOpts& o, const Spec& spec, const Scenario& sc) {
  namespace fs = std::filesystem;
  return o.out.empty() ? fs::path("out") / file_token(fs::path(spec.file).stem().string()) / file_token(sc.name)
                       : fs::path(o.out);
}

// Writes DIR/<scenario>_<vehicle>_<arm>.csv and its plots.
RunFiles write_run(const SimulateOpts& o, const Spec& spec, const Scenario& sc, const SimulationResult& res) {
  namespace fs = std::filesystem;
  RunFiles f;
  const std::string scen = file_token(sc.name);
  const fs::path dir = out_dir(o, spec, sc);
  fs::create_directories(dir);
  const std::string stem = fmt::format("{}_{}_{}", scen, o.vehicle, o.arm);
  f.csv = (dir / (stem + ".csv")).string();
  write_csv(f.csv, res.log, spec.arm.dof());
  bool has_diag = false;
  for (const LogRow& r : res.log) has_diag = has_diag || r.diagnostics.size() > 0;
  for (const std::string& kind : plot_kinds_for(sc, has_diag)) {
    const std::string png = (dir / (stem + "_" + kind + ".png")).string();
    const std::string w = plot(kind, {{legend(kind, o.vehicle, o.arm), f.csv}}, png);
    if (w.empty())
      f.plots.push_back(png);
    else
      f.warnings.push_back(w);
  }
  return f;
}

nlohmann::json run_json(const SimulateOpts& o, const Spec& spec, const Scenario& sc, const SimulationOptions& opts,
                        const SimulationResult& res, const RunMetrics& r, const RunFiles& f) {
  auto xyz = [](const std::array<double, 3>& a) { return nlohmann::json{{"x_e", a[0]}, {"y_e", a[1]}, {"z_e", a[2]}}; };
  return nlohmann::json{{"spec", spec.file},
                        {"scenario", sc.name},
                        {"vehicle", o.vehicle},
                        {"arm", o.arm},
                        {"duration_s", opts.duration},
                        {"plant", o.plant},
                        {"rate_hz", opts.rate_hz},
                        {"plant_rate_hz", res.plant_rate_hz},
                        {"rmse", channels(r.m.rmse)},
                        {"max_abs_dev", channels(r.m.max_abs_dev)},
                        {"units", {{"x_b", "m"}, {"y_b", "m"}, {"z_b", "m"}, {"phi", "deg"}, {"theta", "deg"}, {"psi", "deg"}}},
                        {"contact",
                         {{"first_impact_N", res.contact.first_impact_N},
                          {"max_force_N", res.contact.max_force_N},
                          {"impacts", res.contact.impacts},
                          {"peaks_N", res.contact.peaks_N},
                          {"first_contact_s", r.t_touch}}},
                        {"end_effector",
                         {{"rmse", xyz(r.ee.rmse)},
                          {"max_abs_dev", xyz(r.ee.max_abs_dev)},
                          {"final_error_m", r.ee.final_error_m},
                          {"in_contact", {{"rows", r.ee_contact.rows}, {"max_abs_dev", xyz(r.ee_contact.max_abs_dev)}}}}},
                        {"approach_done_s", res.approach_done_s},
                        {"planner_refusals", res.planner_refusals},
                        {"diverged", res.diverged},
                        {"diverged_why", res.diverged_why},
                        {"wall_time_s", res.wall_time_s},
                        {"sim_time_s", r.sim_time},
                        {"realtime_factor", r.rtf},
                        {"rows", res.log.size()},
                        {"csv", f.csv},
                        {"plots", f.plots},
                        {"plot_warnings", f.warnings}};
}

void print_run(const SimulateOpts& o, const Scenario& sc, const SimulationResult& res, const RunMetrics& r,
               const RunFiles& f) {
  std::cout << fmt::format("{}: vehicle {}, arm {}: {:.3f} s simulated in {:.3f} s ({:.1f}x real time), plant {} Hz\n",
                           sc.name, o.vehicle, o.arm, r.sim_time, res.wall_time_s, r.rtf, res.plant_rate_hz);
  std::string rm = "  RMSE     ", mx = "  max |e|  ";
  for (std::size_t i = 0; i < 6; ++i) {
    const char* unit = i < 3 ? "m" : "deg";
    rm += fmt::format(" {} {:.4f} {}", kErrorChannels[i], r.m.rmse[i], unit);
    mx += fmt::format(" {} {:.4f} {}", kErrorChannels[i], r.m.max_abs_dev[i], unit);
  }
  std::cout << rm << "\n" << mx << "\n";
  if (sc.wall)
    std::cout << fmt::format("  contact: first impact {:.2f} N, max {:.2f} N, {} impact(s)\n",
                             res.contact.first_impact_N, res.contact.max_force_N, res.contact.impacts);
  std::cout << fmt::format("  end effector: final |p_e - p_e,d| {:.4f} m", r.ee.final_error_m);
  if (r.ee_contact.rows > 0)
    std::cout << fmt::format(", in contact max |x_e - x_e,d| {:.4f} m, |z_e - z_e,d| {:.4f} m",
                             r.ee_contact.max_abs_dev[0], r.ee_contact.max_abs_dev[2]);
  std::cout << "\n";
  if (res.planner_refusals > 0)
    std::cout << fmt::format("  planner: {} period(s) with the arm reference out of reach (held)\n",
                             res.planner_refusals);
  if (res.diverged) std::cout << "  DIVERGED: " << res.diverged_why << "\n";
  std::cout << "  wrote " << f.csv << "\n";
  for (const auto& p : f.plots) std::cout << "  wrote " << p << "\n";
  for (const auto& w : f.warnings) std::cout << "  warning: " << w << "\n";
}

// The run's log is held in memory (one LogRow per control period, plus the command queue and the
// diagnostics vector: ~256 bytes besides the row) until it is written. 1 GiB holds ~1.3 million
// periods, about an hour at 400 Hz; the shipped scenarios need 10-40 s.
constexpr double kLogMemoryBudgetBytes = 1024.0 * 1024.0 * 1024.0;
constexpr double kLogBytesPerPeriod = sizeof(LogRow) + 256.0;

// Bad command-line values are refused before anything runs (exit 2, nothing written).
[[noreturn]] void refuse(const std::string& option, const std::string& why) {
  throw InputError("<command line>", 0, option, why);
}

void check_duration(const SimulationOptions& opts) {
  const double periods = opts.duration * opts.rate_hz;
  const double bytes = periods * kLogBytesPerPeriod;
  if (bytes > kLogMemoryBudgetBytes)
    refuse("--duration",
           fmt::format("{:g} s at {:g} Hz is {:.3g} control periods, whose log (~{:.3g} GB) exceeds the "
                       "{:g} GiB memory budget of a run: at most {:.0f} s",
                       opts.duration, opts.rate_hz, periods, bytes / 1e9, kLogMemoryBudgetBytes / (1 << 30),
                       std::floor(kLogMemoryBudgetBytes / kLogBytesPerPeriod / opts.rate_hz)));
}

// The output folder must be a folder or creatable as one (its nearest existing ancestor a folder):
// checked before the run, not after it.
void check_out(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (fs::path p = out; !p.empty(); p = p.parent_path()) {
    if (fs::exists(p, ec)) {
      if (!fs::is_directory(p, ec))
        refuse("--out", fmt::format("'{}' exists and is not a folder{}", p.string(),
                                    p == out ? "" : fmt::format(" (so '{}' cannot be created)", out.string())));
      return;
    }
    if (p == p.parent_path()) return;
  }
}

// --controller PKG: the package must come from this very spec (its design.json keeps the spec's text),
// and its host build must exist.
std::unique_ptr<codegen::LoadedController> loaded_controller(const SimulateOpts& o, const Spec& spec) {
  namespace fs = std::filesystem;
  const fs::path design = fs::path(o.controller) / "design.json";
  if (!fs::is_regular_file(design))
    refuse("--controller", o.controller + " is not a generated package (no design.json): run amcgen generate");
  const codegen::DesignData d = codegen::read_design(design.string());
  if (d.spec_text != self_contained_spec_text(spec))
    refuse("--controller", o.controller + " was generated from another spec than " + o.spec +
                               " (its design.json spec.text differs): regenerate it from this spec");
  if (o.arm == "joint") refuse("--controller", "a generated package flies --arm pid or impedance, not joint");
  try {
    return std::make_unique<codegen::LoadedController>(o.controller, o.vehicle == "adaptive", o.arm == "impedance");
  } catch (const std::runtime_error& e) {
    refuse("--controller", e.what());
  }
}

int run_simulate(const SimulateOpts& o) {
  if (o.duration_opt->count() > 0 && !(std::isfinite(o.duration) && o.duration > 0.0))
    refuse("--duration", fmt::format("must be a positive number of seconds, got {}", o.duration));
  const Spec spec = load_spec(o.spec);
  const Scenario sc = load_scenario(o.scenario, o.spec);
  check_scenario_arm(sc, spec.arm);
  check_out(out_dir(o, spec, sc));
  SimulationOptions opts = simulation_options(spec, sc);
  if (o.duration_opt->count() > 0) opts.duration = o.duration;
  check_duration(opts);
  opts.plant = o.plant == "identified" ? PlantModel::identified : PlantModel::nonlinear;

  std::unique_ptr<VehicleController> vehicle;
  std::unique_ptr<ArmController> arm;
  std::unique_ptr<codegen::LoadedController> generated;
  try {
    if (!o.controller.empty()) {
      generated = loaded_controller(o, spec);
    } else {
      vehicle = make_vehicle_controller(o.vehicle, spec, opts);
      arm = make_arm_controller(o.arm, spec, opts);
    }
  } catch (const std::domain_error& e) {
    std::cerr << "amcgen simulate: " << e.what() << "\n";
    return 1;
  }

  const Plant plant = make_plant(spec, sc.q0);
  SimulationResult res;
  try {
    if (o.controller.empty()) {
      res = simulate(plant, sc, *vehicle, *arm, opts);
    } else {
      MotionPlanner planner(spec.arm, planner_config(sc, spec.arm));
      res = simulate(plant, sc, planner, *generated, opts);
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "amcgen simulate: " << e.what() << "\n";  // e.g. an unreachable end-effector target
    return 2;
  }
  const RunMetrics r = run_metrics(sc, res);
  // Only now, with a finished run, touch the file system.
  const RunFiles f = write_run(o, spec, sc, res);
  if (o.json)
    std::cout << run_json(o, spec, sc, opts, res, r, f).dump(2) << "\n";
  else
    print_run(o, sc, res, r, f);
  return res.diverged ? 1 : 0;
}

}  // namespace

Runner add_simulate(CLI::App& app) {
  auto o = std::make_shared<SimulateOpts>();
  auto* sub = app.add_subcommand("simulate", "Run the closed-loop simulation of a spec through a scenario");
  add_simulate_options(sub, *o);
  return [o]() -> int { return run_simulate(*o); };
}

}  // namespace amcgen::cli
