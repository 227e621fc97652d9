// amcgen design SPEC --out DIR     designs and verifies; writes DIR/design.json and DIR/design.md
//                                  (with the "## Plots" section: DIR/*.png, data in DIR/plots/)
// amcgen verify SPEC --json        the same checks, printed, nothing written
// Exit status: 0 pass, 1 fail (report written), 2 invalid input.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "amcgen/model/spec.h"
#include "commands.h"
#include "design_run.h"

namespace amcgen::cli {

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
    const DesignRun r = run_design(spec);
    const std::string dir = o->out.empty() ? "out/" + std::filesystem::path(o->spec).stem().string() : o->out;
    for (const auto& w : write_design(r, dir)) std::cerr << "warning: " << w << "\n";
    std::cout << fmt::format("{}: wrote {}/design.json and {}/design.md (plots: {}/*.png, data in {}/plots)\n", o->spec,
                             dir, dir, dir, dir);
    print_checks(r.checks(), r.pass);
    if (!r.adaptive.pass) std::cout << "proposal: " << (r.proposal ? r.proposal_what : "none found") << "\n";
    return r.pass ? 0 : 1;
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
    const DesignRun r = run_design(spec);
    if (o->json) {
      const nlohmann::json& j = r.json;
      std::cout << nlohmann::json{{"conditions", j["conditions"]}, {"discrete", j["discrete"]},
                                  {"K_des_why", j["K_des_why"]}, {"impedance", j["impedance"]},
                                  {"verdict", j["verdict"]}}
                       .dump(2)
                << "\n";
    } else {
      print_checks(r.checks(), r.pass);
    }
    return r.pass ? 0 : 1;
  };
}

}  // namespace amcgen::cli
