#include "codegen/package.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace amcgen::codegen {

namespace fs = std::filesystem;

void write_file_atomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    f << bytes;
    if (!f) throw std::runtime_error("cannot write " + tmp);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path);
  }
}

namespace {

void check_relative(const std::string& rel) {
  const fs::path p(rel);
  if (rel.empty() || p.is_absolute()) throw std::runtime_error("package path '" + rel + "' is not relative");
  for (const auto& part : p)
    if (part == "..") throw std::runtime_error("package path '" + rel + "' leaves the package folder");
}

bool unchanged(const fs::path& dir, const std::map<std::string, std::string>& files) {
  if (!fs::is_directory(dir)) return false;
  for (const auto& [rel, bytes] : files) {
    const fs::path f = dir / rel;
    std::error_code ec;
    if (!fs::is_regular_file(f, ec) || fs::file_size(f, ec) != bytes.size()) return false;
    if (read_file_bytes(f.string()) != bytes) return false;
  }
  return true;
}

void write_all(const fs::path& root, const std::map<std::string, std::string>& files) {
  for (const auto& [rel, bytes] : files) {
    const fs::path f = root / rel;
    fs::create_directories(f.parent_path());
    std::ofstream out(f, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw std::runtime_error("cannot write " + f.string());
  }
}

}  // namespace

WriteOutcome write_package(const std::string& dir_s, const std::map<std::string, std::string>& files) {
  for (const auto& kv : files) check_relative(kv.first);
  const fs::path dir = fs::absolute(fs::path(dir_s)).lexically_normal();
  if (unchanged(dir, files)) return WriteOutcome{false};
  const std::string tag = std::to_string(static_cast<long>(::getpid()));
  const fs::path tmp = dir.parent_path() / ("." + dir.filename().string() + ".tmp-" + tag);
  const fs::path old = dir.parent_path() / ("." + dir.filename().string() + ".old-" + tag);
  fs::create_directories(dir.parent_path());
  fs::remove_all(tmp);
  try {
    write_all(tmp, files);
    if (fs::is_directory(dir / "build")) fs::rename(dir / "build", tmp / "build");
  } catch (...) {
    std::error_code ec;
    if (fs::is_directory(tmp / "build") && !fs::exists(dir / "build")) fs::rename(tmp / "build", dir / "build", ec);
    fs::remove_all(tmp, ec);
    throw;
  }
  std::error_code ec;
  const bool had_old = fs::exists(dir);
  if (had_old) fs::rename(dir, old);
  fs::rename(tmp, dir, ec);
  if (ec) {
    if (had_old) fs::rename(old, dir);
    throw std::runtime_error("cannot move " + tmp.string() + " to " + dir.string() + ": " + ec.message());
  }
  if (had_old) fs::remove_all(old, ec);
  return WriteOutcome{true};
}

}  // namespace amcgen::codegen
