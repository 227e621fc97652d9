#include "amcgen/sim/simulator.h"

#include <gtest/gtest.h>

#include "amcgen/control/basic_controller.h"
#include "amcgen/control/joint_pid.h"
#include "amcgen/synthesis/inner_loop.h"
#include "default_spec.h"

namespace amcgen {
namespace {

using test::spec;  // design/specs/ducted_fan_am.yaml

SimulationResult run(const std::string& scenario, double duration, PlantModel model = PlantModel::nonlinear) {
  Scenario sc = load_scenario(scenario);
  sc.duration = duration;
  const InnerClosedLoop loop = inner_closed_loop(spec());
  const DesiredGain kd = desired_gain(loop.closed, spec().hover_model.outputs);
  BasicVehicleController veh(loop.K, *kd.K_des, spec().hover_model.outputs);
  SimulationOptions opt = simulation_options(spec(), sc);
  opt.plant = model;
  JointPid pid(default_joint_pid_gains(spec().arm.dof()), spec().arm.dof(), 1.0 / opt.rate_hz);
  return simulate(make_plant(spec(), sc.q0), sc, veh, pid, opt);
}

TEST(Wall, ForceLawOfEq14AndVanishing) {
  WallSpec w;
  w.y = 0.25;
  w.k = 0.0;  // the spec's stiffness
  w.vanish_at = 6.0;
  const Eigen::Vector3d v = Eigen::Vector3d::Zero();
  EXPECT_EQ(wall_force(w, 1e4, 1.0, Eigen::Vector3d(0, 0.24, 0), v).norm(), 0.0);  // not touching
  // The penetration 0.251 - 0.25 carries the round-off of the subtraction: 4 eps * 0.25 * k.
  const double tol = 4 * 2.2e-16 * 0.25 * 1e4;
  EXPECT_NEAR(wall_force(w, 1e4, 1.0, Eigen::Vector3d(0, 0.251, 0), v).y(), -1e4 * 0.001, tol);
  EXPECT_EQ(wall_force(w, 1e4, 6.0, Eigen::Vector3d(0, 0.3, 0), v).norm(), 0.0);  // gone at 6 s
  w.damping = 50.0;
  // Damping acts while in contact but never pulls the end effector back into the wall.
  EXPECT_NEAR(wall_force(w, 1e4, 1.0, Eigen::Vector3d(0, 0.251, 0), Eigen::Vector3d(0, 0.1, 0)).y(), -10.0 - 5.0, tol);
  EXPECT_EQ(wall_force(w, 1e4, 1.0, Eigen::Vector3d(0, 0.251, 0), Eigen::Vector3d(0, -1.0, 0)).y(), 0.0);
}

TEST(Simulator, RerunsAreBitIdentical) {
  const SimulationResult a = run("hover-random", 2.0), b = run("hover-random", 2.0);  // with seeded noise
  ASSERT_EQ(a.log.size(), b.log.size());
  for (std::size_t k = 0; k < a.log.size(); ++k) {
    ASSERT_EQ(a.log[k].p, b.log[k].p);
    ASSERT_EQ(a.log[k].u_b, b.log[k].u_b);
    ASSERT_EQ(a.log[k].q, b.log[k].q);
  }
}

TEST(Simulator, HoldsHoverWithTheArmAtRest) {
  // No joint motion, no noise: the trim holds the platform where it started.
  Scenario sc = load_scenario("hover-swing");
  const InnerClosedLoop loop = inner_closed_loop(spec());
  const DesiredGain kd = desired_gain(loop.closed, spec().hover_model.outputs);
  BasicVehicleController veh(loop.K, *kd.K_des, spec().hover_model.outputs);
  sc.joints = JointMotion::hold;
  sc.duration = 5.0;
  SimulationOptions opt = simulation_options(spec(), sc);
  JointPid pid(default_joint_pid_gains(3), 3, 1.0 / opt.rate_hz);
  const SimulationResult r = simulate(make_plant(spec(), sc.q0), sc, veh, pid, opt);
  ASSERT_FALSE(r.diverged);
  // The trim is exact at q0 and the arm's com is on Z_b: only round-off moves the platform.
  EXPECT_LE((r.log.back().p - sc.p0).norm(), 1e-9);
}

TEST(Simulator, IdentifiedModelIsTheLinearisationOfTheNonlinearOne) {
  // Without the arm, vehicle model (i) is eq. (4) and model (ii) its nonlinear origin: for a small
  // step (0.1 m in x and y) they must agree to second order in the excursion (attitudes stay < 1 deg).
  Spec s = spec();
  s.arm.links.clear();
  Scenario sc = load_scenario("flight");
  sc.q0_line = 0;  // the arm is removed, and the scenario's arm pose with it
  sc.q0_lines.clear();
  sc.duration = 15.0;
  sc.platform = {{0.0, sc.p0, 0.0}, {1.0, sc.p0 + Eigen::Vector3d(0.1, 0.1, 0.0), 0.0}};
  const InnerClosedLoop loop = inner_closed_loop(s);
  const DesiredGain kd = desired_gain(loop.closed, s.hover_model.outputs);
  std::vector<LogRow> logs[2];
  for (int k = 0; k < 2; ++k) {
    BasicVehicleController veh(loop.K, *kd.K_des, s.hover_model.outputs);
    SimulationOptions opt = simulation_options(s, sc);
    opt.plant = k == 0 ? PlantModel::nonlinear : PlantModel::identified;
    JointPid pid(default_joint_pid_gains(0), 0, 1.0 / opt.rate_hz);
    logs[k] = simulate(make_plant(s, sc.q0), sc, veh, pid, opt).log;
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < logs[0].size(); ++i) worst = std::max(worst, (logs[0][i].p - logs[1][i].p).norm());
  // Second-order terms (omega x v, gravity's sin/cos) over a 0.1 m manoeuvre: O((0.1 m)^2 / 1 m) = 1e-2 * 0.1 m.
  EXPECT_LT(worst, 1e-3) << "largest position difference " << worst << " m";
  EXPECT_GT((logs[0].back().p - sc.p0).norm(), 0.1);  // the step was actually flown
}

TEST(Simulator, ApproachThenExtendReachesTheWall) {
  // Scenario 3: the platform flies (a 16 s cubic, planner.h) until the hanging arm is 0.15 m short
  // of the target, then the arm extends.
  const SimulationResult r = run("approach-contact", 22.0);
  EXPECT_GT(r.approach_done_s, 0.0);
  EXPECT_LT(r.approach_done_s, 20.0);
  EXPECT_GE(r.contact.impacts, 1);
  // Nothing touches the wall before the extension starts.
  for (const LogRow& row : r.log) {
    if (row.t < r.approach_done_s) {
      ASSERT_EQ(row.f_ext_n.norm(), 0.0) << "at t = " << row.t;
    }
  }
}

TEST(Simulator, ContactStatisticsCountImpacts) {
  const SimulationResult r = run("contact", 6.0);  // the arm reaches the wall at ~4.5 s
  EXPECT_GE(r.contact.impacts, 1);
  EXPECT_GT(r.contact.first_impact_N, 0.0);
  EXPECT_GE(r.contact.max_force_N, r.contact.first_impact_N);
}

}  // namespace
}  // namespace amcgen
