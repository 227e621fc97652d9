#pragma once
// `amcgen generate`: a passing design.json to the package DIR/<target>-<numeric>/:
//   include/amc/controller.hpp, include/amc/numeric.hpp, src/controller.cpp   (render.h)
//   CMakeLists.txt, cmake/toolchain.cmake, test/equiv_runner.cpp            the standalone build
//   test/vectors/<set>.bin                                                   (test_vectors.h)
//   design.json                                                              the design it came from
//   manifest.json   design hash, generator, numeric type, per-file sha256, the tolerances (error_bound.h),
//                   the operation counts, and "measured" (written by `amcgen build`)
#include <map>
#include <stdexcept>
#include <string>

#include "amcgen/model/spec.h"
#include "codegen/design_data.h"
#include "codegen/error_bound.h"
#include "codegen/program.h"
#include "codegen/render.h"
#include "codegen/target.h"
#include "codegen/vectors.h"

namespace amcgen::codegen {

struct GeneratedPackage {
  std::string name;                          ///< <target>-<numeric>
  Program program;                           ///< pruned, with ranges and (fixed32) formats
  std::map<std::string, std::string> files;  ///< relative path -> bytes
  std::vector<VectorSet> vectors;            ///< the test vectors (fixed32: they inform the formats)
  ErrorBound bound;                          ///< generate_package only
};

/// A derived rounding bound beyond what the target's actuators resolve: the generation fails.
class BoundTooLoose : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The generator's version string, as in every banner ("amcgen X.Y.Z").
std::string generator_version();

/// The program, its test vectors and the rendered sources (no manifest): what `amcgen equiv` compares a
/// package's files with. fixed32 formats come from the analytic ranges narrowed to the vectors'
/// (simulated_ranges.h).
GeneratedPackage generate_sources(const DesignData& d, const Target& t, Numeric n);

/// The whole package in memory. Deterministic: the same design, target and numeric type give the
/// same bytes. Throws std::invalid_argument when the design does not fit the generator's shape, and
/// BoundTooLoose when a tolerance exceeds the target's resolution.
GeneratedPackage generate_package(const DesignData& d, const Target& t, Numeric n);

/// The spec a design was made from (design.json's copy of it).
Spec design_spec(const DesignData& d);

/// Writes it as DIR/<name>, atomically (package.h); a package whose files (manifest.json apart from its
/// "measured" figures, which `amcgen build` records) are already there byte for byte is left untouched.
/// Returns whether anything changed.
bool write_generated(const std::string& dir, const GeneratedPackage& pkg);

}  // namespace amcgen::codegen
