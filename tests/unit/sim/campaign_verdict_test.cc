// The robustness campaign's pass criteria (campaign_verdict.h) on hand-made logs: each criterion fails
// exactly when its bound is crossed, and the score is the worst ratio to a bound.
#include "amcgen/sim/campaign_verdict.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace amcgen {
namespace {

// A hovering log at its reference, 1 s at 100 Hz, force f(t) on the end effector.
SimulationResult hover_log(double (*f)(double)) {
  SimulationResult res;
  for (int k = 0; k < 100; ++k) {
    LogRow r;
    r.t = 0.01 * k;
    r.p = r.p_d = Eigen::Vector3d(0, 0, -1);
    r.Phi = r.v_b = r.w_b = r.p_e_n = r.p_e_b = r.p_e_d_b = Eigen::Vector3d::Zero();
    r.u_b.setZero();
    r.mu_m.setZero();
    r.f_ext_n = Eigen::Vector3d(0, -f(r.t), 0);
    res.log.push_back(r);
  }
  return res;
}

double no_force(double) { return 0.0; }
double pressing(double t) { return t >= 0.2 ? 1.0 : 0.0; }
double bouncing(double t) { return t >= 0.2 && std::abs(t - 0.5) > 0.025 ? 1.0 : 0.0; }  // off 0.48-0.52 s

bool failed(const LegVerdict& v, const std::string& what) {
  return std::find(v.failed.begin(), v.failed.end(), what) != v.failed.end();
}

Scenario with_wall() {
  Scenario sc;
  sc.wall = WallSpec{};
  return sc;
}

TEST(CampaignVerdict, AHoveringPlatformBeyondThePositionOrAttitudeBoundAfterSettlingFails) {
  CampaignCriteria c;
  c.hover_settle_s = 0.5;
  SimulationResult res = hover_log(no_force);
  EXPECT_TRUE(judge_leg(Scenario{}, res, c).pass);
  res.log[20].p.z() = 0.0;  // 1 m off at 0.2 s, before the settling time: not judged
  res.log[20].Phi(0) = 1.0;
  EXPECT_TRUE(judge_leg(Scenario{}, res, c).pass);
  res.log[60].p.z() = -1.0 + 0.297;
  LegVerdict v = judge_leg(Scenario{}, res, c);
  EXPECT_TRUE(v.pass);
  EXPECT_NEAR(v.score, 0.99, 1e-12);
  res.log[60].p.z() = -1.0 + 0.33;
  v = judge_leg(Scenario{}, res, c);
  EXPECT_FALSE(v.pass);
  EXPECT_TRUE(failed(v, "position"));
  EXPECT_NEAR(v.score, 1.1, 1e-12);
  res = hover_log(no_force);
  res.log[70].Phi(0) = 5.5 * M_PI / 180.0;
  v = judge_leg(Scenario{}, res, c);
  EXPECT_TRUE(failed(v, "attitude"));
  EXPECT_NEAR(v.score, 1.1, 1e-12);
}

TEST(CampaignVerdict, ContactMustBeMadeKeptAndBelowFmax) {
  const CampaignCriteria c;
  SimulationResult res = hover_log(pressing);
  res.contact.max_force_N = 4.0;
  EXPECT_TRUE(judge_leg(with_wall(), res, c).pass);
  EXPECT_TRUE(failed(judge_leg(with_wall(), hover_log(no_force), c), "contact_made"));
  SimulationResult lost = hover_log(bouncing);
  const LegVerdict v = judge_leg(with_wall(), lost, c);
  EXPECT_TRUE(failed(v, "contact_kept"));
  EXPECT_NEAR(v.figures["contact_lost_s"].get<double>(), 0.48, 1e-9);
  const double kept = v.figures["contact_kept_fraction"].get<double>();  // 75 of the 80 periods from 0.2 s
  EXPECT_NEAR(kept, 75.0 / 80.0, 1e-12);
  EXPECT_NEAR(v.score, (1.0 - kept) / (1.0 - c.contact_kept_min), 1e-12);
  // A contact off for 1 period of 80 is kept (chatter, not a bounce).
  SimulationResult chatter = hover_log(pressing);
  chatter.log[50].f_ext_n.setZero();
  EXPECT_TRUE(judge_leg(with_wall(), chatter, c).pass);
  res.log[30].p.y() = 0.11;  // the platform 0.11 m towards the wall
  EXPECT_TRUE(failed(judge_leg(with_wall(), res, c), "position"));
  res.log[30].p.y() = 0.0;
  res.contact.max_force_N = 6.0;
  const LegVerdict hard = judge_leg(with_wall(), res, c);
  EXPECT_TRUE(failed(hard, "force"));
  EXPECT_NEAR(hard.score, 6.0 / 5.0, 1e-12);
  // The wall vanishing ends the window in which contact must be kept.
  Scenario gone = with_wall();
  gone.wall->vanish_at = 0.4;
  EXPECT_FALSE(failed(judge_leg(gone, lost, c), "contact_kept"));
}

TEST(CampaignVerdict, ADivergedLegFailsWithAnInfiniteScoreWrittenAsNull) {
  SimulationResult res = hover_log(no_force);
  res.diverged = true;
  const LegVerdict v = judge_leg(Scenario{}, res, CampaignCriteria{});
  EXPECT_FALSE(v.pass);
  EXPECT_TRUE(failed(v, "diverged"));
  EXPECT_TRUE(std::isinf(v.score));
  EXPECT_TRUE(verdict_json(v)["score"].is_null());
}

}  // namespace
}  // namespace amcgen
