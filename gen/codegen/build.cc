#include "codegen/build.h"

#include <filesystem>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "amcgen/model/file_io.h"
#include "amcgen/model/process.h"
#include "codegen/package.h"
#include "codegen/target.h"

namespace amcgen::codegen {

namespace fs = std::filesystem;

namespace {

std::string run(const std::vector<std::string>& args, const std::string& what) {
  std::string out;
  const int rc = run_process_output(args, out);
  if (rc != 0) throw std::runtime_error(what + " failed (exit status " + std::to_string(rc) + "):\n" + out);
  return out;
}

const char* tree(BuildFor f) { return f == BuildFor::host ? "host" : "target"; }

nlohmann::json read_manifest(const std::string& pkg) {
  return nlohmann::json::parse(read_file_bytes((fs::path(pkg) / "manifest.json").string()));
}

// `size` of the controller's object: text, data and bss in bytes.
nlohmann::json code_size(const std::string& size_tool, const fs::path& object) {
  const std::string out = run({size_tool, object.string()}, size_tool);
  std::istringstream in(out);
  std::string header;
  std::getline(in, header);
  long text = 0, data = 0, bss = 0;
  in >> text >> data >> bss;
  return {{"text", text}, {"data", data}, {"bss", bss}};
}

// -fstack-usage's file: "file:line:col:function<TAB>bytes<TAB>static|dynamic|bounded".
nlohmann::json stack_usage(const fs::path& su) {
  nlohmann::json j = nlohmann::json::object();
  std::istringstream in(read_file_bytes(su.string()));
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t t1 = line.find('\t'), t2 = line.find('\t', t1 + 1);
    if (t1 == std::string::npos || t2 == std::string::npos) continue;
    const std::string where = line.substr(0, t1);
    // Skip "file:line:col:": the first ':' followed by digits, ':', digits, ':'.
    std::size_t at = 0, start = std::string::npos;
    while ((at = where.find(':', at)) != std::string::npos) {
      const std::size_t c2 = where.find(':', at + 1), c3 = c2 == std::string::npos ? c2 : where.find(':', c2 + 1);
      auto digits = [&](std::size_t a, std::size_t b) {
        return b != std::string::npos && b > a + 1 &&
               where.find_first_not_of("0123456789", a + 1) == b;
      };
      if (digits(at, c2) && digits(c2, c3)) {
        start = c3 + 1;
        break;
      }
      ++at;
    }
    if (start == std::string::npos) continue;
    std::string fn = where.substr(start);
    fn = fn.substr(0, fn.find('('));
    if (fn.rfind(' ') != std::string::npos) fn = fn.substr(fn.rfind(' ') + 1);
    j[fn] = {{"bytes", std::stol(line.substr(t1 + 1, t2 - t1 - 1))}, {"kind", line.substr(t2 + 1)}};
  }
  return j;
}

PackageBuild describe(const std::string& pkg, BuildFor f) {
  const nlohmann::json m = read_manifest(pkg);
  const Target t = load_target(m.at("target").get<std::string>());
  PackageBuild b;
  b.dir = (fs::path(pkg) / "build" / tree(f)).string();
  b.runner = (fs::path(b.dir) / "amc_equiv_runner").string();
  if (f == BuildFor::host) b.module = (fs::path(b.dir) / "amc_controller.so").string();
  if (f == BuildFor::target) b.emulator = t.emulator;
  return b;
}

// A build tree records the absolute path it was configured at (CMakeCache.txt's CMAKE_CACHEFILE_DIR), and
// CMake refuses to reuse a tree that has moved since: one in a package that was copied, or made by
// `amcgen all` in its staging folder and then moved into place. Such a tree is removed, to be configured
// afresh where it now is.
void drop_moved_tree(const fs::path& dir) {
  const fs::path cache = dir / "CMakeCache.txt";
  if (!fs::is_regular_file(cache)) return;
  std::istringstream in(read_file_bytes(cache.string()));
  const std::string key = "CMAKE_CACHEFILE_DIR:INTERNAL=";
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key, 0) == 0) {
      std::error_code ec;
      if (!fs::equivalent(fs::path(line.substr(key.size())), dir, ec)) fs::remove_all(dir);
      return;
    }
}

}  // namespace

PackageBuild build_package(const std::string& pkg, BuildFor f, int jobs) {
  if (!fs::is_regular_file(fs::path(pkg) / "manifest.json"))
    throw std::runtime_error(pkg + " is not a generated package (no manifest.json)");
  PackageBuild b = describe(pkg, f);
  const nlohmann::json m = read_manifest(pkg);
  const Target t = load_target(m.at("target").get<std::string>());
  std::vector<std::string> configure = {"cmake", "-S", pkg, "-B", b.dir, "-DCMAKE_BUILD_TYPE=Release"};
  if (f == BuildFor::target) {
    if (t.toolchain.empty()) throw std::runtime_error("target " + t.name + " has no cross toolchain: use --for host");
    configure.push_back("-DCMAKE_TOOLCHAIN_FILE=" + fs::absolute(fs::path(pkg) / "cmake" / "toolchain.cmake").string());
  }
  drop_moved_tree(b.dir);
  run(configure, "cmake (configure " + std::string(tree(f)) + ")");
  run({"cmake", "--build", b.dir, "-j", std::to_string(jobs)}, "cmake --build " + b.dir);
  const fs::path obj = fs::path(b.dir) / "CMakeFiles" / "amc_controller.dir" / "src" / "controller.cpp.o";
  const std::string size_tool = f == BuildFor::target ? t.abi + "-size" : "size";
  b.measured = code_size(size_tool, obj);
  b.measured["stack"] = stack_usage(fs::path(b.dir) / "CMakeFiles" / "amc_controller.dir" / "src" / "controller.cpp.su");
  // The flight application of a target with a runtime (templates/runtime/), whole: libc and libstdc++ included.
  const fs::path app = fs::path(b.dir) / "amc_flight";
  if (fs::is_regular_file(app)) b.measured["amc_flight"] = code_size(size_tool, app);
  // Record the figures; "measured" is the one part of manifest.json that changes after generation. The
  // host and the target build of one package may run concurrently (amcgen all): each re-reads the
  // manifest under the lock and changes its own entry only.
  static std::mutex manifest_mutex;
  const std::lock_guard<std::mutex> lock(manifest_mutex);
  nlohmann::json man = read_manifest(pkg);
  man["measured"][f == BuildFor::host ? "host" : t.abi] = b.measured;
  write_file_atomic((fs::path(pkg) / "manifest.json").string(), man.dump(2) + "\n");
  return b;
}

PackageBuild existing_build(const std::string& pkg, BuildFor f) {
  PackageBuild b = describe(pkg, f);
  if (!fs::is_regular_file(b.runner))
    throw std::runtime_error(pkg + ": no " + tree(f) + " build; run `amcgen build " + pkg + " --for " + tree(f) + "`");
  return b;
}

}  // namespace amcgen::codegen
