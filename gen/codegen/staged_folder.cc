#include "codegen/staged_folder.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace amcgen::codegen {

namespace fs = std::filesystem;

namespace {

// An absolute path without a trailing separator ("out/x/" is the folder "out/x").
fs::path folder(const std::string& p) {
  fs::path f = fs::absolute(fs::path(p)).lexically_normal();
  if (!f.has_filename()) f = f.parent_path();
  return f;
}

// The staging folders of `dest` are ".<name>.staging-<pid>" beside it.
std::string staging_prefix(const fs::path& dest) { return "." + dest.filename().string() + ".staging-"; }

// A process that no longer exists (kill(pid, 0) fails with ESRCH) left its staging folder behind.
void remove_stale(const fs::path& dest) {
  const std::string prefix = staging_prefix(dest);
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dest.parent_path(), ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid = name.substr(prefix.size());
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (::kill(static_cast<pid_t>(std::stol(pid)), 0) == -1 && errno == ESRCH) fs::remove_all(e.path(), ec);
  }
}

}  // namespace

StagedFolder::StagedFolder(const std::string& dest_s) {
  const fs::path dest = folder(dest_s);
  std::error_code ec;
  fs::create_directories(dest.parent_path(), ec);
  remove_stale(dest);
  const fs::path p = dest.parent_path() / (staging_prefix(dest) + std::to_string(static_cast<long>(::getpid())));
  fs::remove_all(p, ec);
  if (!fs::create_directory(p, ec) || ec)
    throw std::runtime_error("cannot make the staging folder " + p.string() + ": " + ec.message());
  path_ = p.string();
}

StagedFolder::~StagedFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void StagedFolder::commit(const std::string& where_s) {
  const fs::path where = folder(where_s);
  std::error_code ec;
  fs::create_directories(where.parent_path(), ec);
  if (!fs::exists(where)) {
    fs::rename(path_, where, ec);
    if (ec) throw std::runtime_error("cannot move " + path_ + " to " + where.string() + ": " + ec.message());
    committed_ = true;
    return;
  }
  if (::renameat2(AT_FDCWD, path_.c_str(), AT_FDCWD, where.c_str(), RENAME_EXCHANGE) == 0) {
    fs::remove_all(path_, ec);  // now the old folder
    committed_ = true;
    return;
  }
  // No exchange on this file system: the old folder aside, the new one in, then the old one removed.
  const std::string why = std::strerror(errno);
  const fs::path old = where.parent_path() / ("." + where.filename().string() + ".old-" + std::to_string(::getpid()));
  fs::remove_all(old, ec);
  fs::rename(where, old, ec);
  if (ec) throw std::runtime_error("cannot replace " + where.string() + " (" + why + "): " + ec.message());
  fs::rename(path_, where, ec);
  if (ec) {
    std::error_code back;
    fs::rename(old, where, back);
    throw std::runtime_error("cannot move " + path_ + " to " + where.string() + ": " + ec.message());
  }
  fs::remove_all(old, ec);
  committed_ = true;
}

}  // namespace amcgen::codegen
