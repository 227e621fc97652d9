// The binary log of every control step (templates/runtime/log.*), read back by the layout that log.hpp
// documents (not by the writer's code): magic, counts, names, then one float64 record per period.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "amc/runtime/flight.hpp"
#include "hovering_hal.h"
#include "amc/runtime/log.hpp"

namespace amc::rt {
namespace {

namespace fs = std::filesystem;

class HoverHal : public test::HoveringHal {
 public:
  RcState read_rc() override { return {true, true, true}; }
  void read_reference(int64_t, double* in) override {
    for (int i = 0; i < AMC_N_INPUTS; ++i) in[i] = 0.0;
    in[in::p_d_2] = -0.9;
  }
};

TEST(FlightLog, EveryPeriodIsARecordInTheDocumentedLayout) {
  const fs::path path = fs::temp_directory_path() / ("amc_log_test_" + std::to_string(getpid()) + ".bin");
  HoverHal hal;
  static FlightLog log;  // static, as in the application (the ring is large)
  ASSERT_TRUE(log.open(path.c_str()));
  Flight f(hal, &log, true);
  const int n = 3000;  // more than the ring holds: the writer must keep up
  for (int k = 0; k < n; ++k) {
    hal.t_ns = k * kPeriodNs;
    f.tick(k * kPeriodNs, k == 7 ? kOverrunToleranceNs + 1000 : 0);
    if (k % 400 == 0) usleep(20000);  // the writer drains every 20 ms
  }
  log.close();
  EXPECT_EQ(log.dropped(), 0u);
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fs::remove(path);
  ASSERT_GE(bytes.size(), 16u);
  EXPECT_EQ(std::memcmp(bytes.data(), "AMCLOG1\0", 8), 0);
  std::uint32_t cols = 0, names = 0;
  std::memcpy(&cols, bytes.data() + 8, 4);
  std::memcpy(&names, bytes.data() + 12, 4);
  EXPECT_EQ(cols, static_cast<std::uint32_t>(7 + AMC_N_INPUTS + AMC_N_OUTPUTS + kNumOutputs + kNumJoints));
  std::vector<std::string> col;
  std::stringstream ss(bytes.substr(16, names));
  for (std::string s; std::getline(ss, s, ',');) col.push_back(s);
  ASSERT_EQ(col.size(), cols);
  EXPECT_EQ(col[0], "t_s");
  EXPECT_EQ(col[3], "safety");
  EXPECT_EQ(col[7], "p_n_0");
  EXPECT_EQ(col[7 + AMC_N_INPUTS], "u_b_0");
  EXPECT_EQ(col[7 + AMC_N_INPUTS + AMC_N_OUTPUTS], std::string(kMixer[0].name) + "_us");
  EXPECT_EQ(col.back(), "goal_current_" + std::to_string(kNumJoints - 1));
  const std::size_t body = bytes.size() - 16 - names;
  ASSERT_EQ(body, static_cast<std::size_t>(n) * cols * 8);
  auto at = [&](int row, int c) {
    double x;
    const std::size_t cell = static_cast<std::size_t>(row) * cols + static_cast<std::size_t>(c);
    std::memcpy(&x, bytes.data() + 16 + names + cell * 8, 8);
    return x;
  };
  for (int k = 0; k < n; ++k) {
    ASSERT_DOUBLE_EQ(at(k, 0), static_cast<double>(k * kPeriodNs) * 1e-9);
    ASSERT_EQ(at(k, 7 + in::p_d_2), -0.9);
    ASSERT_EQ(at(k, 6), 1.0);  // adaptive, from the RC switch
  }
  EXPECT_EQ(at(6, 3), 0.0);
  EXPECT_EQ(at(7, 3), static_cast<double>(kSafeOverrun));
  EXPECT_EQ(at(7, 2), 1.0);
  EXPECT_EQ(at(n - 1, 3), static_cast<double>(kSafeOverrun));  // latched (no disarm)
}

}  // namespace
}  // namespace amc::rt
