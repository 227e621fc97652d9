// The on-board mission (templates/runtime/mission.*): the mission file's phases, its errors by line, and
// the sequencing hover -> approach -> extend -> contact -> retract with the references each period: the
// cubics' ends and middles, the approach's wait for the arrival, the earth-frame end-effector target, and
// no jump from one period to the next; the sweep phase's keys, refusals and chirp (design/amcgen/sim/sweep.h's
// formula, evaluated here on its own and by integrating its frequency law).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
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

// A sweep phase's chirp by design/amcgen/sim/sweep.h's closed form, written out here from its comment:
// two periods at lo, then omega = lo k^s, s = (tau - T_lead) / T_log, k = hi / lo.
double chirp_closed_form(double a, double lo, double hi, double T, double tau) {
  if (tau < 0.0 || tau > T) return 0.0;
  const double T_lead = 4.0 * M_PI / lo, T_log = T - T_lead, k = hi / lo;
  if (tau <= T_lead) return a * std::sin(lo * tau);
  return a * std::sin(lo * T_lead + lo * T_log * (std::pow(k, (tau - T_lead) / T_log) - 1.0) / std::log(k));
}

// The same chirp from the definition of its phase, phi(0) = 0 and phi' = omega(tau) (lo, then lo k^s), the
// rise integrated by composite Simpson with steps under 2 ms: the error is below
// T_log h^4 max|omega^(4)| / 180 = 15 * 1.6e-11 * 15 (ln 30 / 14.9)^4 / 180 < 1e-13 rad for the sweep
// below, and the sum's rounding below n eps phi = 7500 * 2.2e-16 * 80 = 1.4e-10 rad.
double chirp_integrated(double a, double lo, double hi, double T, double tau) {
  const double T_lead = 4.0 * M_PI / lo, T_log = T - T_lead;
  auto omega = [&](double x) { return x <= T_lead ? lo : lo * std::pow(hi / lo, (x - T_lead) / T_log); };
  double phi = lo * std::min(tau, T_lead);  // the lead: at lo exactly
  if (tau > T_lead) {
    const int n = 2 * static_cast<int>(std::ceil((tau - T_lead) / 4e-3));
    const double h = (tau - T_lead) / n;
    double sum = omega(T_lead) + omega(tau);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * omega(T_lead + i * h);
    phi += sum * h / 3.0;
  }
  return a * std::sin(phi);
}

constexpr const char* kSweepText = R"(hover 1
sweep 40 ch=rol a=0.2 omega=0.5,15   # T_lead = 8 pi = 25.13 s, then 14.87 s of rise
hover 0
)";

TEST(MissionSweep, ParsesTheSweepPhase) {
  Mission m;
  char why[160] = "";
  ASSERT_TRUE(m.parse(kSweepText, why, sizeof why)) << why;
  ASSERT_EQ(m.phases(), 3);
  const Phase& ph = m.at(1);
  EXPECT_EQ(ph.kind, PhaseKind::sweep);
  EXPECT_STREQ(phase_kind_name(ph.kind), "sweep");
  EXPECT_EQ(ph.duration, 40.0);
  EXPECT_EQ(ph.channel, 1);
  EXPECT_EQ(ph.amplitude, 0.2);
  EXPECT_EQ(ph.omega_lo, 0.5);
  EXPECT_EQ(ph.omega_hi, 15.0);
  const char* names[4] = {"alt", "rol", "pit", "yaw"};
  for (int c = 0; c < 4; ++c) {
    const std::string line = std::string("sweep 30 omega=1,10 a=1 ch=") + names[c] + "\n";  // any key order
    ASSERT_TRUE(m.parse(line.c_str(), why, sizeof why)) << line << why;
    EXPECT_EQ(m.at(0).channel, c);
  }
}

TEST(MissionSweep, BadSweepsAreRefusedWithTheirLine) {
  Mission m;
  char why[160];
  const char* bad[] = {
      "sweep 40 a=0.1 omega=0.5,15",                  // no channel
      "sweep 40 ch=alt omega=0.5,15",                 // no amplitude
      "sweep 40 ch=alt a=0.1",                        // no frequencies
      "sweep 40 ch=thrust a=0.1 omega=0.5,15",        // not a channel of u_b
      "sweep 40 ch=alt a=0 omega=0.5,15",             // amplitude not positive
      "sweep 40 ch=alt a=1.5 omega=0.5,15",           // beyond u_b's range
      "sweep 40 ch=alt a=nan omega=0.5,15",           // not a number
      "sweep 40 ch=alt a=0.1x omega=0.5,15",          // trailing characters
      "sweep 40 ch=alt a=0.1 omega=15,0.5",           // lo > hi
      "sweep 40 ch=alt a=0.1 omega=0.5,0.5",          // lo = hi
      "sweep 40 ch=alt a=0.1 omega=0,15",             // lo = 0
      "sweep 40 ch=alt a=0.1 omega=0.5",              // one frequency
      "sweep 40 ch=alt a=0.1 omega=0.5,15,20",        // three
      "sweep 40 ch=alt a=0.1 omega=0.5,inf",          // not finite
      "sweep 25 ch=alt a=0.1 omega=0.5,15",           // 25 s < 4 pi / 0.5 = 25.13 s: not even the lead periods
      "sweep 40 ch=alt a=0.1 omega=0.5,15 p=0,0,-1",  // holds where it began: no p
      "sweep 40 ch=alt a=0.1 omega=0.5,15 psi=0",     // nor psi
      "sweep ch=alt a=0.1 omega=0.5,15",              // no duration
  };
  for (const char* b : bad) {
    const std::string text = std::string("hover 1\n") + b + "\n";
    EXPECT_FALSE(m.parse(text.c_str(), why, sizeof why)) << b;
    EXPECT_NE(std::strstr(why, "line 2"), nullptr) << b << ": " << why;
  }
  EXPECT_FALSE(m.parse("sweep 12.5 ch=yaw a=0.1 omega=1,15\n", why, sizeof why));  // 4 pi = 12.566 s
  EXPECT_NE(std::strstr(why, "12.57"), nullptr) << why;
  EXPECT_TRUE(m.parse("sweep 12.6 ch=yaw a=0.1 omega=1,15\n", why, sizeof why)) << why;
}

TEST(MissionSweep, TheChirpIsSimSweepsFormulaOnItsChannelWhileThePlatformAndJointsHold) {
  Mission m;
  char why[160];
  ASSERT_TRUE(m.parse(kSweepText, why, sizeof why)) << why;
  const double a = 0.2, lo = 0.5, hi = 15.0, T = 40.0, T_lead = 4.0 * M_PI / lo;
  const PlatformState s = at(0.3, -0.2, -1.0);
  double in[AMC_N_INPUTS] = {}, d[4] = {9, 9, 9, 9};
  const int64_t ms = 1000000;
  m.reference(0, s, in);
  EXPECT_FALSE(m.excitation(d));  // hovering: nothing added, the arm in the impedance law
  for (double x : d) EXPECT_EQ(x, 0.0);
  EXPECT_EQ(in[in::impedance], 1.0);
  // tau into the sweep (it begins at 1 s): its start, the lead, both sides of the lead's end, the rise, the
  // last period before T (at T the next phase begins).
  const double taus[] = {0.0, 1.0, 12.3456, T_lead - 0.0025, T_lead, T_lead + 0.0025, 30.0, 37.5, 39.0, T - 0.0025};
  // |phi| < 80 rad: the two closed forms agree to a few rounding errors of phi, the integral to 1e-9 rad.
  const double tol_closed = a * 16 * std::numeric_limits<double>::epsilon() * 80.0, tol_int = a * 1e-9;
  for (double tau : taus) {
    const int64_t now = 1000 * ms + std::llround(tau * 1e9);
    m.reference(now, s, in);
    ASSERT_EQ(m.phase(), 1) << tau;
    ASSERT_TRUE(m.excitation(d)) << tau;
    const double t_phase = static_cast<double>(now - 1000 * ms) * 1e-9;  // tau as the mission sees it
    EXPECT_NEAR(d[1], chirp_closed_form(a, lo, hi, T, t_phase), tol_closed) << "tau " << tau;
    EXPECT_NEAR(d[1], chirp_integrated(a, lo, hi, T, t_phase), tol_int) << "tau " << tau;
    EXPECT_EQ(d[0], 0.0);
    EXPECT_EQ(d[2], 0.0);
    EXPECT_EQ(d[3], 0.0);
    // The platform holds where the phase began (here the mission's start).
    EXPECT_EQ(in[in::p_d_0], 0.3);
    EXPECT_EQ(in[in::p_d_1], -0.2);
    EXPECT_EQ(in[in::p_d_2], -1.0);
    EXPECT_EQ(in[in::v_d_0], 0.0);
    EXPECT_EQ(in[in::arm_earth], 0.0);
    EXPECT_EQ(in[in::impedance], 0.0);  // the joints held (the simulator's sweeps: --arm pid)
    EXPECT_EQ(in[in::q_d_1], kHoldPose[1]);
  }
  m.reference(1000 * ms + 40000 * ms, s, in);  // T: the final hover, nothing added
  EXPECT_EQ(m.phase(), 2);
  EXPECT_EQ(in[in::impedance], 1.0);
  EXPECT_FALSE(m.excitation(d));
  for (double x : d) EXPECT_EQ(x, 0.0);
}

TEST(MissionSweep, TheChirpMovesNoFasterThanItsFrequencyFromPeriodToPeriod) {
  // Phase continuity, across the lead's end too: |d(t) - d(t - h)| <= a omega(t) h, omega the sweep's
  // non-decreasing law; a jump of the phase or a faster rate would exceed it.
  Mission m;
  char why[160];
  ASSERT_TRUE(m.parse(kSweepText, why, sizeof why)) << why;
  const double a = 0.2, lo = 0.5, hi = 15.0, T = 40.0, T_lead = 4.0 * M_PI / lo, h = 1.0 / kRateHz;
  const PlatformState s = at(0, 0, -1);
  double in[AMC_N_INPUTS] = {}, d[4] = {}, last = 0.0, largest_step = 0.0;
  const int64_t first = static_cast<int64_t>(1.0 * kRateHz), end = static_cast<int64_t>(41.0 * kRateHz);
  for (int64_t k = 0; k < end; ++k) {
    m.reference(k * kPeriodNs, s, in);
    m.excitation(d);
    const double tau = static_cast<double>(k * kPeriodNs) * 1e-9 - 1.0;
    if (k > first) {
      const double omega = tau <= T_lead ? lo : lo * std::pow(hi / lo, (tau - T_lead) / (T - T_lead));
      ASSERT_LE(std::fabs(d[1] - last), a * omega * h * (1.0 + 1e-9)) << "tau " << tau;
      largest_step = std::max(largest_step, std::fabs(d[1] - last));
    }
    last = d[1];
  }
  // And it does move: near hi a step is a sizeable part of that bound (a sine at 15 rad/s sampled at 400 Hz).
  EXPECT_GT(largest_step, 0.5 * a * hi * h);
}

}  // namespace
}  // namespace amc::rt
