// The on-board mission (templates/runtime/mission.*): the mission file's phases, its errors by line, and
// the sequencing hover -> approach -> extend -> contact -> retract with the references each period: the
// cubics' ends and middles, the approach's wait for the arrival, the earth-frame end-effector target, and
// no jump from one period to the next.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "amc/runtime/mission.hpp"

namespace amc::rt {
namespace {

constexpr const char* kText = R"(# scenario 3 on board
arm hang_b=0,0,0.39
hover 1
approach 2 p=1,0,-1 psi=90   # a quarter turn
extend 2 pe_b=0,0.155,0.2
contact 1
retract 2
hover 0
)";

PlatformState at(double x, double y, double z) {
  PlatformState s;
  s.p_n[0] = x;
  s.p_n[1] = y;
  s.p_n[2] = z;
  s.valid = true;
  return s;
}

TEST(Mission, ParsesThePhasesInSIUnits) {
  Mission m;
  char why[128] = "";
  ASSERT_TRUE(m.parse(kText, why, sizeof why)) << why;
  ASSERT_EQ(m.phases(), 6);
  EXPECT_EQ(m.at(1).kind, PhaseKind::approach);
  EXPECT_EQ(m.at(1).duration, 2.0);
  EXPECT_EQ(m.at(1).p[0], 1.0);
  EXPECT_NEAR(m.at(1).psi, M_PI / 2, 1e-15);
  EXPECT_EQ(m.at(2).pe_b[1], 0.155);
  EXPECT_EQ(m.hang_b()[2], 0.39);
  EXPECT_STREQ(phase_kind_name(m.at(4).kind), "retract");
}

TEST(Mission, ABadLineIsRefusedByNumber) {
  Mission m;
  char why[128];
  EXPECT_FALSE(m.parse("hover 1\nfly 2\n", why, sizeof why));
  EXPECT_NE(std::strstr(why, "line 2"), nullptr) << why;
  EXPECT_FALSE(m.parse("approach 2\n", why, sizeof why));
  EXPECT_NE(std::strstr(why, "needs p="), nullptr) << why;
  EXPECT_FALSE(m.parse("hover\n", why, sizeof why));
  EXPECT_NE(std::strstr(why, "duration"), nullptr) << why;
  EXPECT_FALSE(m.parse("hover 1 p=1,2\n", why, sizeof why));
  EXPECT_FALSE(m.parse("extend 1 p=0,0,0\n", why, sizeof why));
  EXPECT_FALSE(m.parse("# nothing\n", why, sizeof why));
  std::string many;
  for (int i = 0; i <= Mission::kMaxPhases; ++i) many += "hover 1\n";
  EXPECT_FALSE(m.parse(many.c_str(), why, sizeof why));
}

TEST(Mission, SequencesThePhasesWithTheirReferences) {
  Mission m;
  char why[128];
  ASSERT_TRUE(m.parse(kText, why, sizeof why)) << why;
  double in[AMC_N_INPUTS] = {};
  const int64_t ms = 1000000;
  PlatformState s = at(0, 0, -1);
  m.reference(0, s, in);  // starts here
  EXPECT_EQ(m.phase(), 0);
  EXPECT_EQ(in[in::p_d_0], 0.0);
  EXPECT_EQ(in[in::impedance], 1.0);
  EXPECT_EQ(in[in::arm_earth], 0.0);
  EXPECT_EQ(in[in::p_e_d_2], 0.39);  // the hanging arm, body frame
  m.reference(2000 * ms, s, in);     // 1 s into the approach: half way (s(1/2) = 1/2), at its peak speed
  EXPECT_EQ(m.phase(), 1);
  EXPECT_NEAR(in[in::p_d_0], 0.5, 1e-12);
  EXPECT_NEAR(in[in::v_d_0], 0.75, 1e-12);  // 1.5 * distance / T
  EXPECT_NEAR(in[in::psi_d], M_PI / 2, 1e-15);
  m.reference(4000 * ms, s, in);  // the approach's time is up but the platform is 1 m short: it waits
  EXPECT_EQ(m.phase(), 1);
  EXPECT_EQ(in[in::p_d_0], 1.0);
  EXPECT_EQ(in[in::v_d_0], 0.0);
  s = at(1.005, 0, -1);           // arrived (within 2 cm, at rest)
  m.reference(5000 * ms, s, in);  // the extension begins now
  EXPECT_EQ(m.phase(), 2);
  EXPECT_EQ(in[in::arm_earth], 1.0);
  // At its start the earth-frame target is the hanging end effector under the reference: p_d + R_z(90 deg) hang_b.
  EXPECT_NEAR(in[in::p_e_d_0], 1.0, 1e-12);
  EXPECT_NEAR(in[in::p_e_d_2], -1.0 + 0.39, 1e-12);
  m.reference(7000 * ms, s, in);  // extended: into contact
  EXPECT_EQ(m.phase(), 3);
  // R_z(90 deg) [0, 0.155, 0.2] = [-0.155, 0, 0.2]
  EXPECT_NEAR(in[in::p_e_d_0], 1.0 - 0.155, 1e-12);
  EXPECT_NEAR(in[in::p_e_d_1], 0.0, 1e-12);
  EXPECT_NEAR(in[in::p_e_d_2], -1.0 + 0.2, 1e-12);
  EXPECT_EQ(in[in::pd_e_d_0], 0.0);
  m.reference(9000 * ms, s, in);  // retract done at 10 s; at 9 s half way back
  EXPECT_EQ(m.phase(), 4);
  EXPECT_NEAR(in[in::p_e_d_0], 1.0 - 0.155 / 2, 1e-12);
  m.reference(20000 * ms, s, in);  // the last hover holds for good
  EXPECT_EQ(m.phase(), 5);
  EXPECT_EQ(in[in::arm_earth], 0.0);
  EXPECT_EQ(in[in::p_e_d_2], 0.39);
  EXPECT_EQ(in[in::p_d_0], 1.0);
}

TEST(Mission, ReferencesMoveSmoothlyFromPeriodToPeriod) {
  Mission m;
  char why[128];
  ASSERT_TRUE(m.parse(kText, why, sizeof why)) << why;
  double in[AMC_N_INPUTS] = {}, last[6] = {};
  const int64_t period = kPeriodNs;
  for (int64_t k = 0; k < static_cast<int64_t>(12.0 * kRateHz); ++k) {
    // The platform follows its reference exactly, so the approach ends on time.
    PlatformState s = at(in[in::p_d_0], in[in::p_d_1], k == 0 ? -1.0 : in[in::p_d_2]);
    m.reference(k * period, s, in);
    // The end effector's reference in the earth frame: as given (arm_earth), or the body-frame one placed at
    // the platform's reference, p_d + R_z(psi_d) p_e_d.
    double now[6] = {in[in::p_d_0], in[in::p_d_1], in[in::p_d_2], in[in::p_e_d_0], in[in::p_e_d_1], in[in::p_e_d_2]};
    if (in[in::arm_earth] == 0.0) {
      const double c = std::cos(in[in::psi_d]), sn = std::sin(in[in::psi_d]);
      now[3] = in[in::p_d_0] + c * in[in::p_e_d_0] - sn * in[in::p_e_d_1];
      now[4] = in[in::p_d_1] + sn * in[in::p_e_d_0] + c * in[in::p_e_d_1];
      now[5] = in[in::p_d_2] + in[in::p_e_d_2];
    }
    if (k > 0) {
      // The fastest motion: the approach's 0.75 m/s peak, the extension's 1.5 * 0.244 m / 2 s: both under
      // 1 m/s, i.e. 2.5 mm per period; a phase change (and a change of frame) must not jump.
      for (int c = 0; c < 6; ++c)
        ASSERT_LT(std::fabs(now[c] - last[c]), 1.0 / kRateHz) << "period " << k << " value " << c;
    }
    std::memcpy(last, now, sizeof now);
  }
  EXPECT_EQ(m.phase(), 5);
}

}  // namespace
}  // namespace amc::rt
