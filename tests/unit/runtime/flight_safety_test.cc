// The flight application's watchdog (templates/runtime/flight.*) on a fake hardware back-end: a stale
// state, a NaN from the controller and a deadline overrun each put the safe state on the outputs in the
// very period in which they happen (the write of that period), and say why.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include <time.h>

#include "amc/runtime/clock.hpp"
#include "amc/runtime/flight.hpp"
#include "amc/runtime/mixer.hpp"

namespace amc::rt {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class FakeHal : public Hal {
 public:
  FakeHal() {
    rc.valid = rc.armed = true;
    state.p_n[2] = -1.0;
    state.valid = true;
    joints.valid = true;
    for (int j = 0; j < kNumJoints; ++j) joints.q[j] = kHoldPose[j];
  }
  bool start() override { return true; }
  bool wait(int64_t&, int64_t&) override { return true; }
  void read_state(PlatformState& s) override { s = state; }
  bool read_joints(JointState& j) override {
    j = joints;
    return joints.valid;
  }
  RcState read_rc() override { return rc; }
  void read_reference(int64_t, double* in) override {
    for (int i = 0; i < AMC_N_INPUTS; ++i) in[i] = 0.0;
    in[in::p_d_2] = -1.0;
    for (int j = 0; j < kNumJoints; ++j) in[in::q_d_0 + j] = kHoldPose[j];
    if (nan_reference) in[in::p_d_0] = kNaN;
  }
  bool write(const ActuatorCommand& c) override {
    writes.push_back(c);
    return true;
  }
  void stop() override {}

  RcState rc;
  PlatformState state;
  JointState joints;
  bool nan_reference = false;
  std::vector<ActuatorCommand> writes;
};

// The safe state as flight.hpp documents it, computed here from the constants.
void expect_safe(const ActuatorCommand& c, bool armed, const JointState& j) {
  for (int i = 0; i < kNumOutputs; ++i) {
    if (kMixer[i].esc)
      EXPECT_EQ(c.pwm_us[i], armed ? kEscMinUs + kEscIdle * (kEscMaxUs - kEscMinUs) : kEscDisarmedUs) << kMixer[i].name;
    else
      EXPECT_EQ(c.pwm_us[i], 0.5 * (kServoMinUs + kServoMaxUs)) << kMixer[i].name;
  }
  for (int k = 0; k < 4; ++k) EXPECT_EQ(c.u_b[k], 0.0);
  for (int i = 0; i < kNumJoints; ++i) {
    const double tau = j.valid ? kHoldKp[i] * (kHoldPose[i] - j.q[i]) - kHoldKd[i] * j.qd[i] : 0.0;
    EXPECT_EQ(c.goal_current[i], goal_current(i, tau)) << "joint " << i;
  }
}

// The nominal command: the mixer's pulses of the controller's u_b.
void expect_flying(const ActuatorCommand& c) {
  EXPECT_EQ(c.safety, 0u);
  double cmd[kNumOutputs];
  mix(c.u_b, cmd);
  for (int i = 0; i < kNumOutputs; ++i) EXPECT_EQ(c.pwm_us[i], pulse_us(i, cmd[i])) << kMixer[i].name;
}

TEST(FlightSafety, AFreshStateFliesWithTheMixersPulses) {
  FakeHal hal;
  Flight f(hal, nullptr, true);
  for (int k = 0; k < 10; ++k) {
    hal.state.t_ns = k * kPeriodNs;
    EXPECT_EQ(f.tick(k * kPeriodNs, 0), 0u);
  }
  ASSERT_EQ(hal.writes.size(), 10u);
  for (const auto& c : hal.writes) expect_flying(c);
  EXPECT_EQ(f.safe_periods(), 0u);
}

TEST(FlightSafety, AStaleStateDrivesTheSafeStateInThePeriodItGoesStale) {
  FakeHal hal;
  Flight f(hal, nullptr, true);
  hal.state.t_ns = 0;  // the last packet, never renewed
  const int64_t first_stale = kStateTimeoutNs / kPeriodNs + 1;  // the first period with age > timeout
  for (int64_t k = 0; k <= first_stale; ++k) f.tick(k * kPeriodNs, 0);
  ASSERT_EQ(hal.writes.size(), static_cast<std::size_t>(first_stale + 1));
  for (int64_t k = 0; k < first_stale; ++k) expect_flying(hal.writes[static_cast<std::size_t>(k)]);
  const ActuatorCommand& c = hal.writes.back();
  EXPECT_EQ(c.safety, static_cast<uint32_t>(kSafeStaleState));
  expect_safe(c, true, hal.joints);
}

TEST(FlightSafety, NoStateAtAllIsStale) {
  FakeHal hal;
  hal.state.valid = false;
  Flight f(hal, nullptr, true);
  EXPECT_EQ(f.tick(0, 0), static_cast<uint32_t>(kSafeStaleState));
  expect_safe(hal.writes.back(), true, hal.joints);
}

int g_nan_at = -1, g_calls = 0;
void step_with_nan(amc_state* s, const double* in, double* out, uint32_t* status) {
  amc_step_f64(s, in, out, status);
  if (g_calls++ == g_nan_at) out[out::u_b_2] = kNaN;
}

TEST(FlightSafety, ANaNFromTheControllerDrivesTheSafeStateInThatPeriod) {
  FakeHal hal;
  g_nan_at = 5;
  g_calls = 0;
  Flight f(hal, nullptr, true, step_with_nan);
  for (int k = 0; k < 7; ++k) {
    hal.state.t_ns = k * kPeriodNs;
    f.tick(k * kPeriodNs, 0);
  }
  for (int k = 0; k < 5; ++k) expect_flying(hal.writes[static_cast<std::size_t>(k)]);
  EXPECT_EQ(hal.writes[5].safety, static_cast<uint32_t>(kSafeNonFinite));
  expect_safe(hal.writes[5], true, hal.joints);
  // Latched: the next period is still safe although the controller is fine again.
  EXPECT_EQ(hal.writes[6].safety, static_cast<uint32_t>(kSafeNonFinite));
  for (const auto& c : hal.writes)
    for (double p : c.pwm_us) EXPECT_TRUE(std::isfinite(p));
}

TEST(FlightSafety, ANonFiniteInputThatTheControllerFlagsIsSafeToo) {
  FakeHal hal;
  Flight f(hal, nullptr, true);
  hal.nan_reference = true;
  EXPECT_EQ(f.tick(0, 0), static_cast<uint32_t>(kSafeNonFinite));
  EXPECT_TRUE(hal.writes.back().status & AMC_STATUS_NON_FINITE_INPUT);
  expect_safe(hal.writes.back(), true, hal.joints);
}

TEST(FlightSafety, ADeadlineOverrunDrivesTheSafeStateInThatPeriodUntilDisarmed) {
  FakeHal hal;
  Flight f(hal, nullptr, true);
  EXPECT_EQ(f.tick(0, kOverrunToleranceNs), 0u);  // at the tolerance: on time
  EXPECT_EQ(f.tick(kPeriodNs, kOverrunToleranceNs + 1), static_cast<uint32_t>(kSafeOverrun));
  expect_safe(hal.writes.back(), true, hal.joints);
  EXPECT_EQ(f.overruns(), 1u);
  EXPECT_EQ(f.tick(2 * kPeriodNs, 0), static_cast<uint32_t>(kSafeOverrun));  // latched
  hal.rc.armed = false;
  EXPECT_EQ(f.tick(3 * kPeriodNs, 0), static_cast<uint32_t>(kSafeDisarmed));
  expect_safe(hal.writes.back(), false, hal.joints);
  hal.rc.armed = true;
  EXPECT_EQ(f.tick(4 * kPeriodNs, 0), 0u);  // re-armed: flying again
  expect_flying(hal.writes.back());
}

TEST(FlightSafety, LockStepIgnoresTheWallClock) {
  FakeHal hal;
  Flight f(hal, nullptr, false);
  EXPECT_EQ(f.tick(0, 10 * kPeriodNs), 0u);
  EXPECT_EQ(f.overruns(), 0u);
}

TEST(FlightSafety, DisarmedOrNoRcSignalGivesTheDisarmedPulse) {
  FakeHal hal;
  Flight f(hal, nullptr, true);
  hal.rc.armed = false;
  EXPECT_EQ(f.tick(0, 0), static_cast<uint32_t>(kSafeDisarmed));
  expect_safe(hal.writes.back(), false, hal.joints);
  hal.rc.valid = false;
  EXPECT_EQ(f.tick(kPeriodNs, 0), static_cast<uint32_t>(kSafeDisarmed | kSafeRcLost));
  expect_safe(hal.writes.back(), false, hal.joints);
}

TEST(FlightSafety, TheSafeStateHoldsTheArmByAPdOnItsLastReading) {
  FakeHal hal;
  hal.rc.armed = false;
  hal.joints.q[1] = kHoldPose[1] + 0.2;
  hal.joints.qd[0] = -0.5;
  Flight f(hal, nullptr, true);
  f.tick(0, 0);
  const ActuatorCommand& c = hal.writes.back();
  EXPECT_LT(c.goal_current[1], 0);  // pulled back toward the hold pose
  EXPECT_GT(c.goal_current[0], 0);  // damping the joint's motion
  expect_safe(c, false, hal.joints);
}

TEST(FlightSafety, SilentJointServosAreSafeWithZeroCurrent) {
  FakeHal hal;
  hal.joints.valid = false;
  Flight f(hal, nullptr, true);
  EXPECT_EQ(f.tick(0, 0), static_cast<uint32_t>(kSafeJoints));
  for (int i = 0; i < kNumJoints; ++i) EXPECT_EQ(hal.writes.back().goal_current[i], 0);
}

TEST(FlightSafety, ReasonsHaveNames) {
  char buf[96];
  safety_text(kSafeStaleState | kSafeOverrun, buf, sizeof buf);
  EXPECT_STREQ(buf, "stale-state+overrun");
  safety_text(0, buf, sizeof buf);
  EXPECT_STREQ(buf, "ok");
}


// The real clock: a period that overruns (here a 3-period stall) wakes the next one late, the watchdog
// puts the safe state on that very period's outputs, and the deadlines start again from now.
TEST(FlightSafety, AStallOnTheRealClockDrivesTheSafeStateInTheNextPeriod) {
  FakeHal hal;
  Flight f(hal, nullptr, true);
  DeadlineClock clock(kPeriodNs);
  clock.start();
  int64_t now = 0, late = 0;
  clock.wait(now, late);
  hal.state.t_ns = now;
  f.tick(now, late);
  const std::size_t before = hal.writes.size();
  // The first period may itself have come late on a loaded machine: count from here.
  const auto overruns_before = f.overruns();
  struct timespec stall = {0, static_cast<long>(3 * kPeriodNs)};
  nanosleep(&stall, nullptr);
  clock.wait(now, late);
  EXPECT_GE(late, 2 * kPeriodNs);
  hal.state.t_ns = now;
  EXPECT_TRUE(f.tick(now, late) & kSafeOverrun);
  ASSERT_EQ(hal.writes.size(), before + 1);
  expect_safe(hal.writes.back(), true, hal.joints);
  EXPECT_EQ(f.overruns(), overruns_before + 1);
  // Realigned: the next deadline is ahead of now, at most one period away.
  EXPECT_GT(clock.deadline_ns() + kPeriodNs, now);
  EXPECT_LE(clock.deadline_ns() + kPeriodNs - now, kPeriodNs);
}

}  // namespace
}  // namespace amc::rt
