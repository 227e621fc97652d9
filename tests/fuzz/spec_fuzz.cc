// libFuzzer target over the spec loader (issue 12 item 5): load_spec on arbitrary bytes. The loader's
// contract (model/spec.h): it returns a spec whose every number is finite and whose masses and rates are
// positive, or it throws InputError naming the file ("FILE:LINE: KEY: ..."); any other exception, a
// crash or a sanitizer report is a bug. Built by tests/cli/fuzz.sh with clang and
// -fsanitize=fuzzer,address,undefined, seeded with design/specs/ and tests/data/bad_specs/.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "amcgen/model/error.h"
#include "amcgen/model/spec.h"

namespace {

// load_spec reads a file: the input goes to one of this process's own.
const std::string& input_path() {
  static const std::string p = "spec_fuzz_input_" + std::to_string(::getpid()) + ".yaml";
  return p;
}

[[noreturn]] void bug(const char* what, const std::string& detail) {
  std::fprintf(stderr, "spec_fuzz: %s: %s\n", what, detail.c_str());
  std::abort();
}

template <class M>
void require_finite(const M& m, const char* name) {
  if (!m.allFinite()) bug("a loaded spec holds a non-finite number", name);
}

// What a returned spec promises, checked independently of the loader's own code paths.
void check_spec(const amcgen::Spec& s) {
  require_finite(s.hover_model.A, "hover_model.A");
  require_finite(s.hover_model.B, "hover_model.B");
  if (s.hover_model.A.rows() != s.hover_model.A.cols() || s.hover_model.B.rows() != s.hover_model.A.rows())
    bug("hover_model dimensions disagree", std::to_string(s.hover_model.A.rows()));
  if (s.arm.links.empty()) bug("an arm without links", s.file);
  for (const auto& l : s.arm.links) {
    if (!(l.mass > 0.0) || !std::isfinite(l.mass)) bug("a link mass not positive", std::to_string(l.mass));
    if (!(l.q_min < l.q_max)) bug("a joint range inverted", std::to_string(l.q_min));
  }
  if (!(s.vehicle.m_b > 0.0 && s.vehicle.m_b < s.vehicle.m_total)) bug("vehicle masses", std::to_string(s.vehicle.m_b));
  if (!(s.implementation.rate_hz > 0.0) || !std::isfinite(s.implementation.rate_hz))
    bug("implementation.rate_hz", std::to_string(s.implementation.rate_hz));
  // yaml_safe_name's rule: ASCII letters, digits, '_', '-', '.', not starting with '.' or '-'.
  for (const char c : s.name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.'))
      bug("an unsafe name", s.name);
  if (!s.name.empty() && (s.name[0] == '.' || s.name[0] == '-')) bug("an unsafe name", s.name);
  require_finite(s.vehicle.I_b, "vehicle.I_b");
  for (const auto& l : s.arm.links) require_finite(l.inertia, "arm.links.inertia");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = input_path();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) bug("cannot write the input file", path);
  if (size > 0 && std::fwrite(data, 1, size, f) != size) bug("cannot write the input file", path);
  std::fclose(f);
  try {
    check_spec(amcgen::load_spec(path));
  } catch (const amcgen::InputError& e) {
    if (std::string(e.what()).rfind(path + ":", 0) != 0) bug("an InputError that does not name the file", e.what());
  } catch (const std::exception& e) {
    bug("an exception other than InputError", e.what());
  }
  return 0;
}
