// amcgen generate SPEC|DESIGN_JSON [--target navio2] [--numeric double|float32|fixed32] [--out DIR]
// writes the package DIR/<target>-<numeric>/ (codegen/generate.h). From a SPEC it designs first and
// writes DIR/design.json and design.md; a design that fails its checks writes only that report
// (exit 1) and never touches a package generated before. Exit status: 0 written (or already up to
// date), 1 the design fails, 2 invalid input (nothing written).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <optional>

#include "amcgen/model/spec.h"
#include "codegen/generate.h"
#include "commands.h"
#include "design_run.h"

namespace amcgen::cli {

namespace fs = std::filesystem;

namespace {

bool is_json(const std::string& path) { return fs::path(path).extension() == ".json"; }

}  // namespace

Runner add_generate(CLI::App& app) {
  struct Opts {
    std::string input, target = "navio2", numeric, out;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("generate", "Generate the flight controller's C++ package from a passing design");
  sub->add_option("INPUT", o->input, "a design spec (YAML: designed first) or a design.json")->required();
  sub->add_option("--target", o->target, "target (targets/<name>/target.yaml)");
  sub->add_option("--numeric", o->numeric, "double | float32 | fixed32 (default: the target's)")
      ->check(CLI::IsMember({"double", "float32", "fixed32"}));
  sub->add_option("--out", o->out, "output folder (default out/<spec name>)");
  return [o]() -> int {
    const codegen::Target target = codegen::load_target(o->target);
    const codegen::Numeric numeric = codegen::numeric_from_name(o->numeric.empty() ? target.default_numeric : o->numeric);
    std::string design_file = o->input;
    std::string dir = o->out;
    std::optional<Spec> spec;
    if (!is_json(o->input)) {
      spec = load_spec(o->input);
      if (dir.empty()) dir = "out/" + fs::path(o->input).stem().string();
      std::cerr << "amcgen generate: designing " << o->input << "\n";
      const DesignRun r = run_design(*spec);
      for (const auto& w : write_design(r, dir)) std::cerr << "warning: " << w << "\n";
      if (!r.pass) {
        print_checks(r.checks(), r.pass);
        std::cerr << "amcgen generate: the design fails its checks (" << dir << "/design.md): no code generated\n";
        return 1;
      }
      design_file = dir + "/design.json";
    } else if (dir.empty()) {
      dir = fs::path(o->input).parent_path().string();
      if (dir.empty()) dir = ".";
    }
    codegen::DesignData d;
    try {
      d = codegen::read_design(design_file);
    } catch (const codegen::DesignFailed& e) {
      std::cerr << "amcgen generate: " << e.what() << "\n";
      return 1;
    }
    std::cerr << "amcgen generate: " << codegen::numeric_name(numeric) << " for " << target.name
              << " (test vectors fly the reference through the scenarios)\n";
    codegen::GeneratedPackage pkg;
    try {
      pkg = codegen::generate_package(d, target, numeric);
    } catch (const codegen::BoundTooLoose& e) {
      std::cerr << "amcgen generate: " << e.what() << "\n";
      return 1;
    }
    const bool changed = codegen::write_generated(dir, pkg);
    std::cout << fmt::format("{}/{}: {} ({} files, {} operations per step)\n", dir, pkg.name,
                             changed ? "written" : "unchanged", pkg.files.size(), pkg.program.ops.size());
    return 0;
  };
}

}  // namespace amcgen::cli
