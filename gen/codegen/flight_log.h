#pragma once
// The flight application's binary log (templates/runtime/log.hpp documents the layout) read back, and
// written as CSV for `amcgen log2csv`.
#include <string>
#include <vector>

namespace amcgen::codegen {

struct FlightLogTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

/// Whether the file begins with the AMCLOG1 magic (false for a file that cannot be read).
bool is_flight_log(const std::string& path);

/// Reads an AMCLOG1 file: the magic "AMCLOG1\0", uint32 n, uint32 b, b bytes of comma-separated names
/// (exactly n of them), then records of n little-endian float64. A trailing partial record (the application
/// stopped mid-write) is dropped and counted in *partial_bytes (if given). Throws amcgen::InputError
/// naming the file for a missing file, a wrong magic or a header that does not match its names.
FlightLogTable read_flight_log(const std::string& path, long* partial_bytes = nullptr);

/// The CSV text: the names, then one line per record; numbers in the shortest form that reads back to
/// the same double (integers without a decimal point, NaN as "nan").
std::string flight_log_csv(const FlightLogTable& t);

}  // namespace amcgen::codegen
