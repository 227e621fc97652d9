// amcgen build PKG --for host|target
// Builds a generated package with its own CMake (the build trees inside PKG) and records the code size
// and stack use of the step in PKG/manifest.json. Exit status: 0 built, 1 the build failed, 2 bad input.
#include <fmt/format.h>

#include <iostream>

#include "codegen/build.h"
#include "commands.h"

namespace amcgen::cli {

Runner add_build(CLI::App& app) {
  struct Opts {
    std::string pkg, for_ = "host";
    int jobs = 2;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("build", "Build a generated package for the host or the target");
  sub->add_option("PKG", o->pkg, "a package folder written by `amcgen generate`")->required()->check(CLI::ExistingDirectory);
  sub->add_option("--for", o->for_, "host | target")->check(CLI::IsMember({"host", "target"}));
  sub->add_option("-j,--jobs", o->jobs, "parallel compiles")->check(CLI::PositiveNumber);
  return [o]() -> int {
    const codegen::BuildFor f = o->for_ == "host" ? codegen::BuildFor::host : codegen::BuildFor::target;
    const codegen::PackageBuild b = codegen::build_package(o->pkg, f, o->jobs);
    const auto& st = b.measured["stack"];
    const long step_stack = st.contains("amc_step") ? st["amc_step"]["bytes"].get<long>() : -1;
    std::cout << fmt::format("{}: built for {} in {} (step: text {} B, stack {} B{})\n", o->pkg, o->for_, b.dir,
                             b.measured["text"].get<long>(), step_stack,
                             b.measured.contains("amc_flight")
                                 ? fmt::format("; amc_flight: text {} B", b.measured["amc_flight"]["text"].get<long>())
                                 : "");
    return 0;
  };
}

}  // namespace amcgen::cli
