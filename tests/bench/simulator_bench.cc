// Simulation speed of the full coupled model (platform + 3-link arm, RK4 at 1200 Hz, controller at
// 400 Hz) in simulated seconds per wall second, side by side with its baseline: the same scenario with
// the arm's multibody dynamics replaced by the platform alone (the cost of the arm coupling).
// Issue goal: >= 1000x real time on one core with the basic controller.
#include <benchmark/benchmark.h>

#include "amcgen/control/basic_controller.h"
#include "amcgen/control/joint_pid.h"
#include "amcgen/model/spec.h"
#include "amcgen/sim/simulator.h"
#include "amcgen/synthesis/inner_loop.h"

namespace {

using namespace amcgen;

void run(benchmark::State& state, bool with_arm) {
  Spec spec = load_spec(std::string(AMCGEN_SOURCE_DIR) + "/design/specs/ducted_fan_am.yaml");
  Scenario sc = load_scenario("hover-swing");
  sc.duration = 10.0;
  if (!with_arm) {  // the scenario's arm pose goes with the arm (check_scenario_arm refuses 3 angles for 0 joints)
    spec.arm.links.clear();
    sc.q0 = {};
    sc.q0_line = 0;
    sc.q0_lines.clear();
  }
  const InnerClosedLoop loop = inner_closed_loop(spec);
  const DesiredGain kd = desired_gain(loop.closed, spec.hover_model.outputs);
  const Plant plant = make_plant(spec, sc.q0);
  const SimulationOptions opt = simulation_options(spec, sc);
  double simulated = 0.0;
  for (auto _ : state) {
    BasicVehicleController veh(loop.K, *kd.K_des, spec.hover_model.outputs);
    JointPid pid(default_joint_pid_gains(spec.arm.dof()), spec.arm.dof(), 1.0 / opt.rate_hz);
    const SimulationResult r = simulate(plant, sc, veh, pid, opt);
    benchmark::ClobberMemory();  // DoNotOptimize on doubles misreads with Debian's libbenchmark 1.7.1 (GCC PR 92597)
    if (r.log.empty()) state.SkipWithError("no log");
    simulated += sc.duration;
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}

void BM_CoupledPlatformArm(benchmark::State& s) { run(s, true); }
void BM_PlatformOnly(benchmark::State& s) { run(s, false); }
BENCHMARK(BM_CoupledPlatformArm)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PlatformOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
