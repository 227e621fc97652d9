#pragma once
// `amcgen build PKG --for host|target`: the package's own CMake build, with its build trees inside the
// package (PKG/build/host, PKG/build/target), and the figures of the compiled step recorded in
// manifest.json's "measured": code size (`size`) and stack use (-fstack-usage) per function.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace amcgen::codegen {

enum class BuildFor { host, target };

struct PackageBuild {
  std::string dir;                   ///< the build tree
  std::string runner;                ///< amc_equiv_runner
  std::string module;                ///< host only: the dlopen-able controller (C ABI)
  std::vector<std::string> emulator; ///< what runs the runner (empty: natively)
  nlohmann::json measured;           ///< {text, data, bss, stack_bytes: {function: bytes}}
};

/// Configures and builds; `jobs` parallel compiles. Throws std::runtime_error with the compiler's
/// output when a step fails (the generated code must compile warning-free: -Werror).
PackageBuild build_package(const std::string& pkg, BuildFor f, int jobs = 2);

/// The build of an earlier build_package (for `amcgen equiv`): throws std::runtime_error telling the
/// user to run `amcgen build` when it is missing.
PackageBuild existing_build(const std::string& pkg, BuildFor f);

}  // namespace amcgen::codegen
