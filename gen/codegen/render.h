#pragma once
// Filling the templates (templates/*.mustache, embedded in the binary at build time) with a Program:
// the generator computes values (names, constants, formats, the nonzero terms), the templates lay out
// the code. Rendering is strict: a tag whose value is missing is an error, never an empty string.
#include <map>
#include <string>

#include "codegen/design_data.h"
#include "codegen/program.h"

namespace amcgen::codegen {

enum class Numeric { float64, float32, fixed32 };
/// "double", "float32", "fixed32"; and back (throws std::invalid_argument listing the names).
std::string numeric_name(Numeric n);
Numeric numeric_from_name(const std::string& s);

struct RenderContext {
  const Program* program = nullptr;  ///< pruned (prune_program)
  const DesignData* design = nullptr;
  Numeric numeric = Numeric::float32;
  std::string target;       ///< e.g. navio2
  std::string generator;    ///< "amcgen X.Y.Z"
  std::string toolchain;    ///< the target's toolchain file's text (copied into the package)
};

/// The package's text files by relative path (include/amc/controller.hpp, include/amc/numeric.hpp,
/// src/controller.cpp, CMakeLists.txt, cmake/toolchain.cmake, test/equiv_runner.cpp; for a target with a
/// runtime.yaml the flight application too: include/amc/runtime/*.hpp, src/runtime/*.cpp). Deterministic:
/// the same context gives the same bytes. Throws std::runtime_error naming the template and the tag
/// when a value is missing.
std::map<std::string, std::string> render_package(const RenderContext& ctx);

/// Renders one template text strictly with `data` (a kainjow::mustache::data built by the caller);
/// exposed for the tests of strictness.
std::string render_strict(const std::string& template_name, const std::string& text, const void* data);

/// The embedded template texts by name (controller.hpp.mustache, ...; partials/primitives.hpp).
const std::map<std::string, std::string>& embedded_templates();

/// Removes every operation whose result no output, status bit or state's next value needs.
Program prune_program(const Program& p);

}  // namespace amcgen::codegen
