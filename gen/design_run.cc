#include "design_run.h"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "amcgen/ident/hover_model_yaml.h"
#include "amcgen/model/file_io.h"
#include "amcgen/sim/contact_confirmation.h"
#include "amcgen/sim/contact_stability.h"
#include "amcgen/sim/controller_factory.h"
#include "amcgen/synthesis/design_plots.h"
#include "amcgen/synthesis/flight_parameters.h"
#include "codegen/package.h"

namespace amcgen::cli {
namespace {


// The arm's half of the design (Sec. 3.3): gains, checks at the contact pose, and the contact
// scenario flown with them. The platform flies the adaptive controller when its design passed, the
// basic one otherwise; when neither can be built the confirmation is reported as not run.
ImpedanceDesign arm_design(const Spec& spec, const AdaptiveDesign& vehicle_design) {
  ImpedanceDesign imp = design_impedance(spec);
  if (!imp.pass) return imp;  // a loop that fails its checks is not flown
  const bool adaptive = vehicle_design.pass && vehicle_design.law;
  const std::string name = adaptive ? "adaptive" : "basic";
  // A new platform controller: the adaptive one of the design just made (not a second design_adaptive run).
  auto fresh = [&]() -> std::unique_ptr<VehicleController> {
    if (adaptive) return std::make_unique<AdaptiveVehicleController>(*vehicle_design.law);
    return make_vehicle_controller(name, spec, SimulationOptions{});
  };
  std::unique_ptr<VehicleController> vehicle;
  try {
    vehicle = fresh();
  } catch (const std::domain_error& e) {
    Condition c;
    c.name = "confirmed in the contact simulation";
    c.channel = "all";
    c.why = fmt::format("not run: no platform controller to fly ({})", e.what());
    imp.checks.push_back(c);
    imp.pass = false;
    return imp;
  }
  // The linearised checks run each on a controller of their own: they leave it at their contact point.
  add_contact_stability(imp, spec, *fresh(), name);
  add_paper_geometry(imp, spec, *fresh(), name);  // scenario 3 at the paper's geometry, reported beside it
  add_contact_confirmation(imp, spec, *vehicle, name);
  return imp;
}

// design.json's conditions, verdict and impedance object for both halves of the design.
void merge(nlohmann::json& j, const AdaptiveDesign& d, const ImpedanceDesign& imp) {
  j["impedance"] = impedance_json(imp);
  for (const Condition& c : imp.checks)
    j["conditions"].push_back({{"name", c.name}, {"channel", c.channel}, {"holds", c.holds}, {"why", c.why}});
  j["adaptive_verdict"] = d.pass ? "pass" : "fail";
  j["verdict"] = d.pass && imp.pass ? "pass" : "fail";
}

std::vector<Condition> all_checks(const AdaptiveDesign& d, const ImpedanceDesign& imp) {
  std::vector<Condition> c = d.checks;
  c.insert(c.end(), imp.checks.begin(), imp.checks.end());
  return c;
}

}  // namespace

void print_checks(const std::vector<Condition>& checks, bool pass) {
  for (const auto& c : checks)
    std::cout << fmt::format("  [{}] {} ({}): {}\n", c.holds ? "ok" : "FAIL", c.name, c.channel, c.why);
  std::cout << fmt::format("verdict: {}\n", pass ? "pass" : "fail");
}

std::vector<Condition> DesignRun::checks() const { return all_checks(adaptive, impedance); }

DesignRun run_design(const Spec& spec) {
  DesignRun r;
  r.adaptive = design_adaptive(spec);
  r.impedance = arm_design(spec, r.adaptive);
  r.pass = r.adaptive.pass && r.impedance.pass;
  if (!r.adaptive.pass) r.proposal = propose_fix(spec, &r.proposal_what);
  r.json = design_json(r.adaptive);
  if (!r.adaptive.pass) {
    r.json["proposal"] = r.proposal ? design_json(*r.proposal) : nlohmann::json();
    r.json["proposal_what"] = r.proposal ? r.proposal_what : "no passing output choice and filter found";
  }
  merge(r.json, r.adaptive, r.impedance);
  // What the code generator needs besides the gains (the arm, the impedance law's constants, the PID).
  // The spec itself, so that design.json alone regenerates and re-checks a package (its test vectors
  // fly the spec's plant).
  r.json["spec"]["text"] = self_contained_spec_text(spec);
  const nlohmann::json flight = flight_parameters_json(spec);
  for (const auto& item : flight.items()) r.json[item.key()] = item.value();
  return r;
}

std::vector<std::string> write_design(const DesignRun& r, const std::string& dir) {
  std::filesystem::create_directories(dir);
  // The report is written either way (its verdict says which); the generator refuses a failed
  // design.json, so code generated from an earlier passing design is never replaced by it.
  const std::string stem = "design";
  write_file_atomic(dir + "/" + stem + ".json", r.json.dump(2) + "\n");
  std::string md = design_markdown(r.adaptive, r.proposal, r.proposal_what) + impedance_markdown(r.impedance);
  md += fmt::format("\nOverall verdict (adaptive flight controller and impedance arm controller): {}\n",
                    r.pass ? "pass" : "fail");
  write_file_atomic(dir + "/" + stem + ".md", md);
  // The plots come after the report so that a report exists whatever happens to them; they never
  // change the verdict or the exit status (a failing design needs them most).
  std::vector<std::string> plot_warnings;
  try {
    md += write_design_plots(r.adaptive, dir, "gnuplot", &plot_warnings);
  } catch (const std::exception& e) {
    plot_warnings.push_back(e.what());
    md += fmt::format("\n## Plots\n\nNot written: {}\n", e.what());
  }
  write_file_atomic(dir + "/" + stem + ".md", md);
  return plot_warnings;
}

}  // namespace amcgen::cli
