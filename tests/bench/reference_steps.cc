// The reference controller (control/, through codegen::ReferenceStepper) stepped over a package's test
// vector file, as the package's own test/equiv_runner steps amc_step over it: the other half of the
// instruction count of step_instructions.sh (callgrind, --toggle-collect on CompositeController::step).
//   reference_steps PKG VECTORS
#include <cstdio>
#include <filesystem>
#include <string>

#include "codegen/package.h"
#include "codegen/controller_program.h"
#include "codegen/design_data.h"
#include "codegen/reference.h"
#include "codegen/render.h"
#include "codegen/target.h"
#include "codegen/vectors.h"

int main(int argc, char** argv) {
  using namespace amcgen::codegen;
  if (argc != 3) {
    std::fprintf(stderr, "usage: reference_steps PKG VECTORS\n");
    return 2;
  }
  const DesignData d = read_design((std::filesystem::path(argv[1]) / "design.json").string());
  const Program p = prune_program(controller_program(d, load_target("navio2").ranges));
  ReferenceStepper ref(d, p);
  const VectorSet v = decode_vectors(amcgen::read_file_bytes(argv[2]), argv[2]);
  long steps = 0;
  double sink = 0.0;
  for (const VectorRecord& r : v.records) {
    if (r.kind == 'R') ref.reset();
    if (r.kind != 'I') continue;
    std::uint32_t status = 0;
    sink += ref.step(r.values, status)[0];
    ++steps;
  }
  std::printf("%ld steps (%g)\n", steps, sink);
  return 0;
}
