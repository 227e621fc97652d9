#pragma once
// `amcgen generate`: a passing design.json to the package DIR/<target>-<numeric>/ (render.h for the
// sources, manifest.json with the per-file digests, the operation count and the tolerances).
#include <map>
#include <string>

#include "codegen/design_data.h"
#include "codegen/program.h"
#include "codegen/render.h"
#include "codegen/target.h"

namespace amcgen::codegen {

struct GeneratedPackage {
  std::string name;                          ///< <target>-<numeric>
  Program program;                           ///< pruned, with formats for fixed32
  std::map<std::string, std::string> files;  ///< relative path -> bytes, manifest.json included
};

/// The generator's version string, as in every banner ("amcgen X.Y.Z").
std::string generator_version();

/// Builds the package in memory. Deterministic: the same design, target and numeric type give the
/// same bytes. Throws std::invalid_argument when the design does not fit the generator's shape.
GeneratedPackage generate_package(const DesignData& d, const Target& t, Numeric n);

/// Writes it as DIR/<name>, atomically (package.h); a package whose files (manifest.json apart from its
/// "measured" figures, which `amcgen build` records) are already there byte for byte is left untouched.
/// Returns whether anything changed.
bool write_generated(const std::string& dir, const GeneratedPackage& pkg);

}  // namespace amcgen::codegen
