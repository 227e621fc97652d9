#include "codegen/flight_log.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "amcgen/model/error.h"
#include "codegen/package.h"

namespace amcgen::codegen {

bool is_flight_log(const std::string& path) {
  char magic[8] = {};
  std::ifstream in(path, std::ios::binary);
  return in.read(magic, sizeof magic) && std::memcmp(magic, "AMCLOG1\0", 8) == 0;
}

FlightLogTable read_flight_log(const std::string& path, long* partial_bytes) {
  std::string bytes;
  try {
    bytes = read_file_bytes(path);
  } catch (const std::exception& e) {
    throw InputError(path, 0, "<file>", e.what());
  }
  if (bytes.size() < 16 || std::memcmp(bytes.data(), "AMCLOG1\0", 8) != 0)
    throw InputError(path, 0, "<header>", "not a flight log (no AMCLOG1 magic)");
  std::uint32_t n = 0, b = 0;
  std::memcpy(&n, bytes.data() + 8, 4);
  std::memcpy(&b, bytes.data() + 12, 4);
  if (n == 0 || 16 + static_cast<std::size_t>(b) > bytes.size())
    throw InputError(path, 0, "<header>", "truncated header");
  FlightLogTable t;
  std::stringstream names(bytes.substr(16, b));
  for (std::string s; std::getline(names, s, ',');) t.columns.push_back(s);
  if (t.columns.size() != n)
    throw InputError(path, 0, "<header>",
                     fmt::format("the header announces {} columns and names {}", n, t.columns.size()));
  const std::size_t record = 8 * static_cast<std::size_t>(n), body = bytes.size() - 16 - b;
  if (partial_bytes) *partial_bytes = static_cast<long>(body % record);
  const char* p = bytes.data() + 16 + b;
  for (std::size_t r = 0; r < body / record; ++r) {
    std::vector<double> row(n);
    std::memcpy(row.data(), p + r * record, record);
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string flight_log_csv(const FlightLogTable& t) {
  std::string out;
  for (std::size_t i = 0; i < t.columns.size(); ++i) out += (i ? "," : "") + t.columns[i];
  out += "\n";
  for (const auto& row : t.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) out += ",";
      out += std::isnan(row[i]) ? std::string("nan") : fmt::format("{}", row[i]);
    }
    out += "\n";
  }
  return out;
}

}  // namespace amcgen::codegen
