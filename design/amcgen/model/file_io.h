#pragma once
// Whole-file output that never leaves a half-written file behind.
#include <string>

namespace amcgen {

/// Writes `text` to path + ".tmp" and renames it to path. Throws std::runtime_error naming the path.
void write_file_atomic(const std::string& path, const std::string& text);

}  // namespace amcgen
