#include "codegen/generate.h"

#include <atomic>
#include <filesystem>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include "amcgen/model/file_io.h"
#include "codegen/controller_program.h"
#include "codegen/package.h"
#include "codegen/sha256.h"
#include "codegen/simulated_ranges.h"
#include "codegen/test_vectors.h"
#include "codegen/vectors.h"

namespace amcgen::codegen {

std::string generator_version() { return std::string("amcgen ") + AMCGEN_VERSION; }

namespace {

}  // namespace

GeneratedPackage generate_sources(const DesignData& d, const Target& t, Numeric n) {
  GeneratedPackage pkg;
  pkg.name = t.name + "-" + numeric_name(n);
  // With its ranges and Q formats (controller_program: ranges.h, formats.h), kept by the pruning.
  pkg.program = prune_program(controller_program(d, t.ranges));
  pkg.vectors = make_test_vectors(design_spec(d), d, pkg.program, VectorOptions{});
  if (n == Numeric::fixed32) narrow_to_simulated(pkg.program, pkg.vectors);
  RenderContext ctx;
  ctx.program = &pkg.program;
  ctx.design = &d;
  ctx.numeric = n;
  ctx.target = t.name;
  ctx.generator = generator_version();
  ctx.toolchain = t.toolchain.empty() ? "# (the host: no cross toolchain)\n" : t.toolchain;
  pkg.files = render_package(ctx);
  pkg.files["design.json"] = d.text;
  return pkg;
}

Spec design_spec(const DesignData& d) {
  namespace fs = std::filesystem;
  // One name per call: the packages of `amcgen all` load the same design's spec in concurrent threads.
  static std::atomic<unsigned> calls{0};
  const fs::path f = fs::temp_directory_path() / ("amcgen-spec-" + d.sha256.substr(0, 16) + "-" +
                                                  std::to_string(static_cast<long>(::getpid())) + "-" +
                                                  std::to_string(calls++) + ".yaml");
  write_file_atomic(f.string(), d.spec_text);
  try {
    Spec s = load_spec(f.string());
    fs::remove(f);
    s.file = d.file + " (spec.text)";
    return s;
  } catch (...) {
    fs::remove(f);
    throw;
  }
}

namespace {

void check_resolution(const ErrorBound& b, const Program& p, const Target& t, Numeric n) {
  for (std::size_t o = 0; o < p.outputs.size(); ++o) {
    const std::string& name = p[p.outputs[o]].name;
    const double need = name.rfind("u_b", 0) == 0 ? t.resolution_u_b : t.resolution_tau;
    if (!(b.tolerance[o] <= need))
      throw BoundTooLoose(numeric_name(n) + ": the derived rounding bound of " + name + " is " +
                          std::to_string(b.tolerance[o]) + ", beyond the " + t.name + " actuators' resolution " +
                          std::to_string(need) + " (targets/" + t.name + "/target.yaml resolution): choose a " +
                          "wider numeric type or narrower input ranges");
  }
}

nlohmann::json tolerances_json(const ErrorBound& b, const Program& p) {
  nlohmann::json out = nlohmann::json::object(), one = nlohmann::json::object();
  for (std::size_t o = 0; o < p.outputs.size(); ++o) {
    out[p[p.outputs[o]].name] = b.tolerance[o];
    one[p[p.outputs[o]].name] = b.one_step[o];
  }
  return {{"outputs", out}, {"one_step", one}, {"window_steps", b.window},
          {"method", "first-order rounding bound along the reference's trajectory through the test vectors, "
                     "accumulated between re-synchronisations (at most window_steps) by reverse sweeps "
                     "through the steps (gen/codegen/error_bound.h)"}};
}

nlohmann::json names(const Program& p, const std::vector<int>& sigs) {
  nlohmann::json a = nlohmann::json::array();
  for (int s : sigs) a.push_back(p[s].name);
  return a;
}

std::string manifest(const GeneratedPackage& pkg, const DesignData& d, const Target& t, Numeric n) {
  const Program& p = pkg.program;
  nlohmann::json j;
  j["_generated"] = "by " + generator_version() + "; do not edit (\"measured\" is written by `amcgen build`)";
  j["generator"] = generator_version();
  j["design_sha256"] = d.sha256;
  j["design_name"] = d.name;
  j["target"] = t.name;
  j["numeric"] = numeric_name(n);
  j["rate_hz"] = d.rate_hz;
  nlohmann::json files = nlohmann::json::object();
  for (const auto& [path, bytes] : pkg.files) files[path] = sha256_hex(bytes);
  j["files"] = files;
  nlohmann::json status = nlohmann::json::object();
  for (const auto& b : p.status) status[b.name] = b.bit;
  j["interface"] = {{"inputs", names(p, p.inputs)}, {"outputs", names(p, p.outputs)},
                    {"states", names(p, p.states)}, {"status_bits", status}};
  const OpCount c = count_ops(p);
  j["operations"] = {{"multiply_adds", c.multiply_adds}, {"divisions", c.divisions},
                     {"square_roots", c.square_roots}, {"trigonometric", c.trigonometric},
                     {"comparisons_and_selects", c.comparisons}, {"total", static_cast<long>(p.ops.size())}};
  j["tolerances"] = tolerances_json(pkg.bound, p);
  j["measured"] = nlohmann::json::object();
  return j.dump(2) + "\n";
}


}  // namespace

GeneratedPackage generate_package(const DesignData& d, const Target& t, Numeric n) {
  GeneratedPackage pkg = generate_sources(d, t, n);
  const std::vector<VectorSet>& vectors = pkg.vectors;
  pkg.bound = derive_error_bound(pkg.program, n, vectors);
  check_resolution(pkg.bound, pkg.program, t, n);
  const std::string banner = "Generated by " + generator_version() + " (test vectors), design sha256 " + d.sha256 +
                             ". Do not edit.";
  for (const VectorSet& v : vectors)
    pkg.files["test/vectors/" + v.name + ".bin"] =
        encode_vectors(v, static_cast<int>(pkg.program.inputs.size()), static_cast<int>(pkg.program.states.size()), banner);
  pkg.files["manifest.json"] = manifest(pkg, d, t, n);
  return pkg;
}

bool write_generated(const std::string& dir, const GeneratedPackage& pkg) {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(dir) / pkg.name;
  // A package that `amcgen build` has measured differs from a fresh one only in "measured": compare
  // the rest, and keep the folder (and its build trees) when nothing else changed.
  std::map<std::string, std::string> files = pkg.files;
  const fs::path old_manifest = root / "manifest.json";
  if (fs::is_regular_file(old_manifest)) {
    try {
      nlohmann::json old = nlohmann::json::parse(read_file_bytes(old_manifest.string()));
      old["measured"] = nlohmann::json::object();
      if (old.dump(2) + "\n" == files.at("manifest.json")) files.erase("manifest.json");
    } catch (const nlohmann::json::exception&) {
    }
  }
  if (!files.count("manifest.json")) {
    // Everything but the manifest must match for the package to stay; otherwise write it whole.
    bool same = true;
    for (const auto& [rel, bytes] : files) {
      const fs::path f = root / rel;
      std::error_code ec;
      if (!fs::is_regular_file(f, ec) || read_file_bytes(f.string()) != bytes) {
        same = false;
        break;
      }
    }
    if (same) return false;
  }
  return write_package((root).string(), pkg.files).changed;
}

}  // namespace amcgen::codegen
