#pragma once
// Target descriptions (targets/<name>/target.yaml and its toolchain file), compiled into the binary.
#include <map>
#include <string>
#include <vector>

#include "amcgen/model/yaml_read.h"
#include "codegen/controller_program.h"

namespace amcgen::codegen {

struct Target {
  std::string name, cpu, abi;
  double cpu_hz = 0.0;               ///< for the share of the period a step takes (0: unknown)
  double control_rate_hz = 0.0;
  std::string default_numeric;       ///< double | float32 | fixed32
  std::vector<std::string> emulator; ///< e.g. qemu-arm -L /usr/arm-linux-gnueabihf; empty: runs natively
  std::string toolchain;             ///< the CMake toolchain file's text; empty for the host
  InputRanges ranges;
  double resolution_u_b = 0.0, resolution_tau = 0.0;
};

/// targets/ by relative path (navio2/target.yaml, ...), as embedded at build time.
const std::map<std::string, std::string>& embedded_targets();
/// The embedded file `path` (a key of embedded_targets(), e.g. navio2/target.yaml) parsed, named
/// targets/<path> in errors. Throws InputError at the line of a YAML syntax error.
YamlField embedded_target_yaml(const std::string& path);
/// The names of the embedded targets (navio2, host).
std::vector<std::string> target_names();
/// Loads a target. Throws amcgen::InputError for an unknown name (listing the known ones) or a bad file.
Target load_target(const std::string& name);

}  // namespace amcgen::codegen
