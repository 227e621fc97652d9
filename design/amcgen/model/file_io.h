#pragma once
// Whole-file output that never leaves a half-written file behind.
#include <string>
#include <vector>

namespace amcgen {

/// Writes `text` to path + ".tmp" and renames it to path. Throws std::runtime_error naming the path.
void write_file_atomic(const std::string& path, const std::string& text);

/// The bytes of a file. Throws std::runtime_error naming the path when it cannot be read.
std::string read_file_bytes(const std::string& path);

/// A CSV line split at commas (amcgen's logs hold numbers and plain names: no quoting). "" gives one
/// empty cell.
std::vector<std::string> split_csv_line(const std::string& line);

}  // namespace amcgen
