// amcgen equiv PKG [--for host|target|both]
// Back-to-back equivalence of a built package against the bit-accurate model and the double-precision
// reference (codegen/equiv.h); writes PKG/equivalence.json. Exit status: 0 every check passes, 1 one
// fails, 2 bad input.
#include <fmt/format.h>

#include <iostream>

#include "codegen/equiv.h"
#include "commands.h"

namespace amcgen::cli {

Runner add_equiv(CLI::App& app) {
  struct Opts {
    std::string pkg, for_ = "both";
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("equiv", "Check a built package against the bit-accurate model and the reference");
  sub->add_option("PKG", o->pkg, "a package built with `amcgen build`")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--for", o->for_, "host | target | both")->check(CLI::IsMember({"host", "target", "both"}));
  return [o]() -> int {
    std::vector<codegen::BuildFor> builds;
    if (o->for_ != "target") builds.push_back(codegen::BuildFor::host);
    if (o->for_ != "host") builds.push_back(codegen::BuildFor::target);
    const codegen::EquivalenceReport r = codegen::check_equivalence(o->pkg, builds);
    for (const auto& b : r.builds) {
      std::cout << fmt::format("{}: {} steps, {}{}\n", b.build, b.steps, b.pass ? "pass" : "FAIL",
                               b.model_mismatches == 0 ? ", bit-identical to the model" : "");
      for (const auto& s : b.signals)
        std::cout << fmt::format("  {:<6} max |error| {:.3e}  tolerance {:.3e}\n", s.name, s.max_abs_error, s.tolerance);
      for (const auto& w : b.why) std::cout << "  " << w << "\n";
    }
    if (r.builds.size() > 1)
      std::cout << (r.host_target_identical ? "host and armhf: bit-identical\n" : "host and armhf: DIFFER (a portability bug)\n");
    for (const auto& c : r.closed_loop) {
      std::cout << fmt::format("closed loop, {}: {}{}\n", c.scenario, c.pass ? "pass" : "FAIL",
                               c.package_diverged ? " (the package diverged)" : "");
      for (const auto& f : c.figures)
        std::cout << fmt::format("  {:<16} reference {:.6g}  package {:.6g}{}\n", f.name, f.reference, f.package,
                                 f.pass ? "" : "  beyond 1 %");
    }
    std::cout << fmt::format("{}/equivalence.json: {}\n", o->pkg, r.pass ? "pass" : "fail");
    return r.pass ? 0 : 1;
  };
}

}  // namespace amcgen::cli
