// A sweep phase in flight (templates/runtime/flight.cpp, mission.*): its chirp is added to the
// controller's u_b after the step, on the phase's channel only, the sum saturated to [-1, 1]; the mixer,
// the command and the log (u_b_*, read back by log.hpp's layout) all carry that commanded u_b, the input
// `amcgen identify` reads. Without a sweep the controller's u_b goes out untouched.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "amc/runtime/flight.hpp"
#include "amc/runtime/log.hpp"
#include "amc/runtime/mission.hpp"
#include "amc/runtime/mixer.hpp"
#include "hovering_hal.h"

namespace amc::rt {
namespace {

namespace fs = std::filesystem;

// The Navio2 back-end's use of the mission (read_reference, read_excitation) on a hovering platform.
class MissionHal : public test::HoveringHal {
 public:
  explicit MissionHal(const char* text) {
    char why[160];
    parsed = mission.parse(text, why, sizeof why);
  }
  RcState read_rc() override { return {true, true, false}; }
  void read_reference(int64_t now_ns, double* in) override {
    PlatformState s;
    read_state(s);
    mission.reference(now_ns, s, in);
  }
  bool read_excitation(double d[4]) override { return mission.excitation(d); }
  bool write(const ActuatorCommand& c) override {
    writes.push_back(c);
    return true;
  }
  Mission mission;
  bool parsed = false;
  std::vector<ActuatorCommand> writes;
};

// A controller that always commands the same u_b (pit near its top), so the sum with the chirp saturates.
constexpr double kU[4] = {0.1, -0.2, 0.7, 0.05};
void fixed_step(amc_state*, const double*, double* out, uint32_t* status) {
  for (int i = 0; i < AMC_N_OUTPUTS; ++i) out[i] = 0.0;
  for (int k = 0; k < 4; ++k) out[out::u_b_0 + k] = kU[k];
  *status = 0;
}

// The log's records as doubles, by log.hpp's layout.
std::vector<std::vector<double>> read_log(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint32_t cols = 0, names = 0;
  std::memcpy(&cols, bytes.data() + 8, 4);
  std::memcpy(&names, bytes.data() + 12, 4);
  std::vector<std::vector<double>> rows((bytes.size() - 16 - names) / (8 * cols), std::vector<double>(cols));
  for (std::size_t r = 0; r < rows.size(); ++r)
    std::memcpy(rows[r].data(), bytes.data() + 16 + names + r * cols * 8, cols * 8);
  return rows;
}

TEST(FlightSweep, TheChirpIsAddedToTheControllersUbSaturatedAndIsWhatIsCommandedAndLogged) {
  // 0.5 sin(tau) during the lead (omega = lo = 1 rad/s, T_lead = 4 pi s): over the first 2.5 s the sum on
  // pit, 0.7 + 0.5 sin(tau), passes 1 (from tau = asin(0.6) = 0.64 s to pi - 0.64 s).
  MissionHal hal("sweep 20 ch=pit a=0.5 omega=1,15\n");
  ASSERT_TRUE(hal.parsed);
  const fs::path path = fs::temp_directory_path() / ("amc_sweep_test_" + std::to_string(getpid()) + ".bin");
  static FlightLog log;
  ASSERT_TRUE(log.open(path.c_str()));
  Flight f(hal, &log, true, fixed_step);
  const int n = 1000;
  for (int k = 0; k < n; ++k) {
    hal.t_ns = k * kPeriodNs;
    ASSERT_EQ(f.tick(k * kPeriodNs, 0), 0u);
  }
  log.close();
  const std::vector<std::vector<double>> rows = read_log(path);
  fs::remove(path);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(n));
  ASSERT_EQ(hal.writes.size(), static_cast<std::size_t>(n));
  int saturated = 0;
  for (int k = 0; k < n; ++k) {
    const double tau = static_cast<double>(k * kPeriodNs) * 1e-9;
    const double sum = kU[2] + 0.5 * std::sin(tau);
    const double pit = sum > 1.0 ? 1.0 : sum;
    saturated += sum > 1.0;
    const ActuatorCommand& c = hal.writes[static_cast<std::size_t>(k)];
    const double want[4] = {kU[0], kU[1], pit, kU[3]};
    for (int j = 0; j < 4; ++j) {
      if (j == 2) ASSERT_DOUBLE_EQ(c.u_b[j], want[j]) << "period " << k;  // sin of the same tau: within 4 ulp
      else ASSERT_EQ(c.u_b[j], want[j]) << "period " << k << " channel " << j;
      ASSERT_EQ(rows[static_cast<std::size_t>(k)][7 + AMC_N_INPUTS + out::u_b_0 + j], c.u_b[j]) << "period " << k;
    }
    double cmd[kNumOutputs];
    mix(c.u_b, cmd);
    for (int i = 0; i < kNumOutputs; ++i) ASSERT_EQ(c.pwm_us[i], pulse_us(i, cmd[i])) << kMixer[i].name;
  }
  EXPECT_GT(saturated, 100);  // the saturation was exercised (about 1.8 s of the 2.5 s)
}

TEST(FlightSweep, WithoutASweepTheControllersUbGoesOutUntouched) {
  MissionHal hal("hover 1\nsweep 20 ch=alt a=0.5 omega=1,15\n");
  ASSERT_TRUE(hal.parsed);
  Flight f(hal, nullptr, true, fixed_step);
  for (int k = 0; k < 300; ++k) {  // the hover's 0.75 s
    hal.t_ns = k * kPeriodNs;
    f.tick(k * kPeriodNs, 0);
    for (int j = 0; j < 4; ++j) ASSERT_EQ(f.command().u_b[j], kU[j]) << "period " << k;
  }
  hal.t_ns = 401 * kPeriodNs;  // 2.5 ms into the sweep: alt moves, by 0.5 sin(0.0025)
  f.tick(401 * kPeriodNs, 0);
  EXPECT_NEAR(f.command().u_b[0], kU[0] + 0.5 * std::sin(0.0025), 1e-15);
}

}  // namespace
}  // namespace amc::rt
