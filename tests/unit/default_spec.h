#pragma once
// The default vehicle's spec, loaded once per test executable (shared by the files of a unity source).
#include <string>

#include "amcgen/model/spec.h"

namespace amcgen::test {

/// design/specs/ducted_fan_am.yaml.
inline const Spec& spec() {
  static const Spec s = load_spec(std::string(AMCGEN_SOURCE_DIR) + "/design/specs/ducted_fan_am.yaml");
  return s;
}

}  // namespace amcgen::test
