// amcgen design SPEC --out DIR     designs and verifies; writes DIR/design.json and DIR/design.md
//                                  (with the "## Plots" section: DIR/*.png, data in DIR/plots/)
// amcgen verify SPEC --json        the same checks, printed, nothing written
// Exit status: 0 pass, 1 fail (report written), 2 invalid input.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "amcgen/model/spec.h"
#include "amcgen/sim/contact_confirmation.h"
#include "amcgen/sim/controller_factory.h"
#include "amcgen/sim/sim_output.h"
#include "amcgen/synthesis/adaptive_design.h"
#include "amcgen/synthesis/design_plots.h"
#include "amcgen/synthesis/impedance_design.h"
#include "commands.h"

namespace amcgen::cli {
namespace {

void print_checks(const std::vector<Condition>& checks, bool pass) {
  for (const auto& c : checks)
    std::cout << fmt::format("  [{}] {} ({}): {}\n", c.holds ? "ok" : "FAIL", c.name, c.channel, c.why);
  std::cout << fmt::format("verdict: {}\n", pass ? "pass" : "fail");
}

// The arm's half of the design (Sec. 3.3): gains, checks at the contact pose, and the contact
// scenario flown with them. The platform flies the adaptive controller when its design passed, the
// basic one otherwise; when neither can be built the confirmation is reported as not run.
ImpedanceDesign arm_design(const Spec& spec, const AdaptiveDesign& vehicle_design) {
  ImpedanceDesign imp = design_impedance(spec);
  if (!imp.pass) return imp;  // a loop that fails its checks is not flown
  const bool adaptive = vehicle_design.pass && vehicle_design.law;
  const std::string name = adaptive ? "adaptive" : "basic";
  std::unique_ptr<VehicleController> vehicle;
  try {
    // The adaptive controller of the design just made, not a second design_adaptive run.
    if (adaptive)
      vehicle = std::make_unique<AdaptiveVehicleController>(*vehicle_design.law);
    else
      vehicle = make_vehicle_controller(name, spec, SimulationOptions{});
  } catch (const std::domain_error& e) {
    Condition c;
    c.name = "confirmed in the contact simulation";
    c.channel = "all";
    c.why = fmt::format("not run: no platform controller to fly ({})", e.what());
    imp.checks.push_back(c);
    imp.pass = false;
    return imp;
  }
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

Runner add_design(CLI::App& app) {
  struct Opts {
    std::string spec, out;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("design", "Design and verify the adaptive flight controller and the arm's impedance "
                                          "controller; write design.json and design.md");
  sub->add_option("SPEC", o->spec, "design spec (YAML)")->required();
  sub->add_option("--out", o->out, "output folder (default out/<spec name>)");
  return [o]() -> int {
    const Spec spec = load_spec(o->spec);
    const AdaptiveDesign d = design_adaptive(spec);
    const ImpedanceDesign imp = arm_design(spec, d);
    const bool pass = d.pass && imp.pass;
    std::string what;
    std::optional<AdaptiveDesign> proposal;
    if (!d.pass) proposal = propose_fix(spec, &what);
    nlohmann::json j = design_json(d);
    if (!d.pass) {
      j["proposal"] = proposal ? design_json(*proposal) : nlohmann::json();
      j["proposal_what"] = proposal ? what : "no passing output choice and filter found";
    }
    merge(j, d, imp);
    const std::string dir = o->out.empty() ? "out/" + std::filesystem::path(o->spec).stem().string() : o->out;
    std::filesystem::create_directories(dir);
    // The report is written either way (its verdict says which); the generator refuses a failed
    // design.json, so code generated from an earlier passing design is never replaced by it.
    const std::string stem = "design";
    write_file_atomic(dir + "/" + stem + ".json", j.dump(2) + "\n");
    std::string md = design_markdown(d, proposal, what) + impedance_markdown(imp);
    md += fmt::format("\nOverall verdict (adaptive flight controller and impedance arm controller): {}\n",
                      pass ? "pass" : "fail");
    write_file_atomic(dir + "/" + stem + ".md", md);
    // The plots come after the report so that a report exists whatever happens to them; they never
    // change the verdict or the exit status (a failing design needs them most).
    std::vector<std::string> plot_warnings;
    try {
      md += write_design_plots(d, dir, "gnuplot", &plot_warnings);
    } catch (const std::exception& e) {
      plot_warnings.push_back(e.what());
      md += fmt::format("\n## Plots\n\nNot written: {}\n", e.what());
    }
    write_file_atomic(dir + "/" + stem + ".md", md);
    for (const auto& w : plot_warnings) std::cerr << "warning: " << w << "\n";
    std::cout << fmt::format("{}: wrote {}/{}.json and {}/{}.md (plots: {}/*.png, data in {}/plots)\n", o->spec, dir,
                             stem, dir, stem, dir, dir);
    print_checks(all_checks(d, imp), pass);
    if (!d.pass) std::cout << "proposal: " << (proposal ? what : "none found") << "\n";
    return pass ? 0 : 1;
  };
}

Runner add_verify(CLI::App& app) {
  struct Opts {
    std::string spec;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("verify", "Check the design's conditions (flight and arm) without writing files");
  sub->add_option("SPEC", o->spec, "design spec (YAML)")->required();
  sub->add_flag("--json", o->json, "print the conditions as JSON");
  return [o]() -> int {
    const Spec spec = load_spec(o->spec);
    const AdaptiveDesign d = design_adaptive(spec);
    const ImpedanceDesign imp = arm_design(spec, d);
    const bool pass = d.pass && imp.pass;
    if (o->json) {
      nlohmann::json j = design_json(d);
      merge(j, d, imp);
      std::cout << nlohmann::json{{"conditions", j["conditions"]}, {"discrete", j["discrete"]},
                                  {"K_des_why", j["K_des_why"]}, {"impedance", j["impedance"]},
                                  {"verdict", j["verdict"]}}
                       .dump(2)
                << "\n";
    } else {
      print_checks(all_checks(d, imp), pass);
    }
    return pass ? 0 : 1;
  };
}

}  // namespace amcgen::cli
