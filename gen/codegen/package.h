#pragma once
// Writing a generated package atomically: the whole folder appears at once or not at all, and a
// package that would come out byte-identical is left untouched (its build trees stay valid).
#include <map>
#include <string>

#include "amcgen/model/file_io.h"  // read_file_bytes, which the package code reads its files with

namespace amcgen::codegen {

struct WriteOutcome {
  bool changed = false;  ///< false: the folder already held exactly these files
};

/// Writes `files` (relative path -> bytes) as the folder `dir`. The files go into a temporary folder
/// beside it (".<name>.tmp-<pid>"), which then replaces `dir` by rename; the old folder's `build/`
/// (the build trees of `amcgen build`) moves into the new one, and everything else of the old folder
/// is removed. When `dir` exists and each of `files` already has exactly these bytes there, nothing is
/// written. Paths must be relative and stay inside `dir` (no "..", no absolute path). Throws
/// std::runtime_error naming the path on any failure, leaving the old folder as it was.
WriteOutcome write_package(const std::string& dir, const std::map<std::string, std::string>& files);

/// Writes the file whole or not at all: into "<path>.tmp-<pid>" beside it, then renamed over `path`.
/// Throws std::runtime_error naming the path on failure, leaving any old file as it was.
void write_file_atomically(const std::string& path, const std::string& bytes);

}  // namespace amcgen::codegen
