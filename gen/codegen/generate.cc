#include "codegen/generate.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "codegen/controller_program.h"
#include "codegen/package.h"
#include "codegen/sha256.h"

namespace amcgen::codegen {

std::string generator_version() { return std::string("amcgen ") + AMCGEN_VERSION; }

namespace {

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
  j["measured"] = nlohmann::json::object();
  return j.dump(2) + "\n";
}

}  // namespace

GeneratedPackage generate_package(const DesignData& d, const Target& t, Numeric n) {
  GeneratedPackage pkg;
  pkg.name = t.name + "-" + numeric_name(n);
  pkg.program = prune_program(controller_program(d, t.ranges));
  RenderContext ctx;
  ctx.program = &pkg.program;
  ctx.design = &d;
  ctx.numeric = n;
  ctx.target = t.name;
  ctx.generator = generator_version();
  ctx.toolchain = t.toolchain.empty() ? "# (the host: no cross toolchain)\n" : t.toolchain;
  pkg.files = render_package(ctx);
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
