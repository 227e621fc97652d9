// The mixer of the generated flight application (templates/runtime/mixer.*, the golden navio2 package):
// each channel of u_b moves the actuators the paper's Section 2.1 names, in the documented direction
// and nothing else; the pulses stay inside the endpoints; saturation clips and says so.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "amc/runtime/mixer.hpp"

namespace amc::rt {
namespace {

bool named(int i, const char* part) { return std::strstr(kMixer[i].name, part) != nullptr; }

// The commands for u_b = e_j * a, minus those at u_b = 0.
void delta(int j, double a, double d[kNumOutputs]) {
  double u0[4] = {0, 0, 0, 0}, u[4] = {0, 0, 0, 0}, c0[kNumOutputs], c[kNumOutputs];
  u[j] = a;
  mix(u0, c0);
  mix(u, c);
  for (int i = 0; i < kNumOutputs; ++i) d[i] = c[i] - c0[i];
}

TEST(Mixer, FourRotorsTwoRuddersAsInSection2_1) {
  int rotors = 0, rudders = 0;
  for (int i = 0; i < kNumOutputs; ++i) (kMixer[i].esc ? rotors : rudders)++;
  EXPECT_EQ(rotors, 4);
  EXPECT_EQ(rudders, 2);
}

TEST(Mixer, ZeroInputGivesTrim) {
  double u[4] = {0, 0, 0, 0}, c[kNumOutputs];
  EXPECT_FALSE(mix(u, c));
  for (int i = 0; i < kNumOutputs; ++i) EXPECT_EQ(c[i], kMixer[i].trim) << kMixer[i].name;
}

TEST(Mixer, AltitudeRaisesEveryRotorAndMovesNoRudder) {
  double d[kNumOutputs];
  delta(0, 0.5, d);
  for (int i = 0; i < kNumOutputs; ++i) {
    if (kMixer[i].esc) {
      EXPECT_GT(d[i], 0.0) << kMixer[i].name;
    } else {
      EXPECT_EQ(d[i], 0.0) << kMixer[i].name;
    }
  }
  // Collective: the same on all four, so it makes no pitch or yaw torque.
  for (int i = 1; i < 4; ++i) EXPECT_DOUBLE_EQ(d[i], d[0]);
}

TEST(Mixer, PitchSpeedsTheFrontRotorsAndSlowsTheRear) {
  double d[kNumOutputs];
  delta(2, 0.5, d);
  double front = 0.0, rear = 0.0;
  for (int i = 0; i < kNumOutputs; ++i) {
    if (!kMixer[i].esc) {
      EXPECT_EQ(d[i], 0.0) << kMixer[i].name;
    }
    if (kMixer[i].esc && named(i, "front")) {
      EXPECT_GT(d[i], 0.0) << kMixer[i].name;
      front += d[i];
    }
    if (kMixer[i].esc && named(i, "rear")) {
      EXPECT_LT(d[i], 0.0) << kMixer[i].name;
      rear += d[i];
    }
  }
  EXPECT_DOUBLE_EQ(front, -rear);  // no net collective
}

TEST(Mixer, YawSpeedsTheUpperRotorsAndSlowsTheLowerInEachDuct) {
  double d[kNumOutputs];
  delta(3, 0.5, d);
  for (const char* duct : {"front", "rear"}) {
    double upper = 0.0, lower = 0.0;
    for (int i = 0; i < kNumOutputs; ++i) {
      if (!kMixer[i].esc || !named(i, duct)) continue;
      if (named(i, "upper")) upper += d[i];
      if (named(i, "lower")) lower += d[i];
    }
    EXPECT_GT(upper, 0.0) << duct;
    EXPECT_DOUBLE_EQ(upper, -lower) << duct;  // each duct's thrust unchanged: no pitch, no collective
  }
}

TEST(Mixer, RollDeflectsBothRuddersTogetherAndNoRotor) {
  double d[kNumOutputs];
  delta(1, 0.5, d);
  for (int i = 0; i < kNumOutputs; ++i) {
    if (kMixer[i].esc) {
      EXPECT_EQ(d[i], 0.0) << kMixer[i].name;
    } else {
      EXPECT_GT(d[i], 0.0) << kMixer[i].name;
    }
  }
}

TEST(Mixer, PulsesStayWithinTheEndpointsForEveryInput) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-3.0, 3.0);
  for (int k = 0; k < 20000; ++k) {
    double u[4] = {U(rng), U(rng), U(rng), U(rng)}, c[kNumOutputs];
    mix(u, c);
    for (int i = 0; i < kNumOutputs; ++i) {
      ASSERT_GE(c[i], kMixer[i].min);
      ASSERT_LE(c[i], kMixer[i].max);
      const double p = pulse_us(i, c[i]);
      ASSERT_GE(p, kMixer[i].esc ? kEscMinUs : kServoMinUs);
      ASSERT_LE(p, kMixer[i].esc ? kEscMaxUs : kServoMaxUs);
    }
  }
}

TEST(Mixer, EndpointsMapToTheConfiguredPulses) {
  for (int i = 0; i < kNumOutputs; ++i) {
    if (kMixer[i].esc) {
      EXPECT_EQ(pulse_us(i, 0.0), kEscMinUs);
      EXPECT_EQ(pulse_us(i, 1.0), kEscMaxUs);
      EXPECT_EQ(pulse_us(i, 0.5), 0.5 * (kEscMinUs + kEscMaxUs));
    } else {
      EXPECT_EQ(pulse_us(i, -1.0), kServoMinUs);
      EXPECT_EQ(pulse_us(i, 1.0), kServoMaxUs);
      EXPECT_EQ(pulse_us(i, 0.0), 0.5 * (kServoMinUs + kServoMaxUs));
    }
  }
}

TEST(Mixer, SaturationClipsToTheRangeAndIsReported) {
  // Full collective with full pitch and yaw asks the front upper rotor for more than 1.
  double u[4] = {1.0, 0.0, 1.0, 1.0}, c[kNumOutputs];
  EXPECT_TRUE(mix(u, c));
  for (int i = 0; i < kNumOutputs; ++i) {
    if (kMixer[i].esc && named(i, "front") && named(i, "upper")) {
      EXPECT_EQ(c[i], kMixer[i].max);
    }
  }
  // u_b beyond [-1, 1] is clipped first: 5 commands what 1 does.
  double u5[4] = {5.0, -5.0, 5.0, -5.0}, u1[4] = {1.0, -1.0, 1.0, -1.0}, c5[kNumOutputs], c1[kNumOutputs];
  mix(u5, c5);
  mix(u1, c1);
  for (int i = 0; i < kNumOutputs; ++i) EXPECT_EQ(c5[i], c1[i]);
  // A small input is not clipped.
  double us[4] = {0.1, 0.1, 0.1, 0.1};
  EXPECT_FALSE(mix(us, c));
}

TEST(Mixer, NonFiniteInputCountsAsZero) {
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  double u[4] = {nan, 0, inf, 0}, c[kNumOutputs];
  mix(u, c);
  for (int i = 0; i < kNumOutputs; ++i) EXPECT_EQ(c[i], kMixer[i].trim);
}

TEST(Mixer, GoalCurrentRoundsTorqueAndClipsToTheServoLimit) {
  const double unit = kDxlTorqueConstant * kDxlCurrentUnitA;  // N m per goal-current unit
  for (int j = 0; j < kNumJoints; ++j) {
    EXPECT_EQ(goal_current(j, 0.0), 0);
    EXPECT_EQ(goal_current(j, 10.4 * unit), 10);
    EXPECT_EQ(goal_current(j, -10.6 * unit), -11);
    EXPECT_EQ(goal_current(j, 1e6), kDxlCurrentLimit[j]);
    EXPECT_EQ(goal_current(j, -1e6), -kDxlCurrentLimit[j]);
    EXPECT_EQ(goal_current(j, std::numeric_limits<double>::quiet_NaN()), 0);
    EXPECT_NEAR(current_torque(j, goal_current(j, 0.3)), 0.3, 0.5 * unit);
  }
}

}  // namespace
}  // namespace amc::rt
