// `amcgen log2csv`'s reader (codegen/flight_log.h) on logs written byte by byte to the layout that
// templates/runtime/log.hpp documents.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

#include "amcgen/model/error.h"
#include "codegen/flight_log.h"

namespace amcgen::codegen {
namespace {

namespace fs = std::filesystem;

std::string log_bytes(const std::string& names, std::uint32_t n, const std::vector<double>& values) {
  std::string b("AMCLOG1\0", 8);
  const std::uint32_t len = static_cast<std::uint32_t>(names.size());
  b.append(reinterpret_cast<const char*>(&n), 4);
  b.append(reinterpret_cast<const char*>(&len), 4);
  b += names;
  b.append(reinterpret_cast<const char*>(values.data()), 8 * values.size());
  return b;
}

fs::path write(const std::string& bytes, const std::string& tag) {
  const fs::path p = fs::temp_directory_path() / ("amcgen_flight_log_" + tag + "_" + std::to_string(getpid()) + ".bin");
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

TEST(FlightLog, RecordsAreReadInTheNamesOrder) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const fs::path p = write(log_bytes("t_s,safety,u_b_0", 3, {0.0, 0.0, 0.1, 0.0025, 4.0, nan}), "ok");
  long partial = -1;
  const FlightLogTable t = read_flight_log(p.string(), &partial);
  fs::remove(p);
  EXPECT_EQ(partial, 0);
  ASSERT_EQ(t.columns, (std::vector<std::string>{"t_s", "safety", "u_b_0"}));
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1][0], 0.0025);
  EXPECT_EQ(t.rows[1][1], 4.0);
  EXPECT_TRUE(std::isnan(t.rows[1][2]));
  EXPECT_EQ(flight_log_csv(t), "t_s,safety,u_b_0\n0,0,0.1\n0.0025,4,nan\n");
}

TEST(FlightLog, APartialLastRecordIsDroppedAndCounted) {
  std::string b = log_bytes("a,b", 2, {1.0, 2.0, 3.0});  // one and a half records
  const fs::path p = write(b, "partial");
  long partial = 0;
  const FlightLogTable t = read_flight_log(p.string(), &partial);
  fs::remove(p);
  EXPECT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(partial, 8);
}

TEST(FlightLog, ABadMagicOrHeaderIsBadInput) {
  std::string b = log_bytes("a,b", 2, {1.0, 2.0});
  b[3] = 'X';
  fs::path p = write(b, "magic");
  EXPECT_THROW(read_flight_log(p.string()), InputError);
  fs::remove(p);
  p = write(log_bytes("a,b,c", 2, {1.0, 2.0}), "names");
  EXPECT_THROW(read_flight_log(p.string()), InputError);
  fs::remove(p);
  EXPECT_THROW(read_flight_log("/nonexistent/log.bin"), InputError);
}

}  // namespace
}  // namespace amcgen::codegen
