// The period time of the flight code's reference (MotionPlanner::plan + CompositeController::step)
// for every controller combination, in the situations that cost the most: an ordinary period of each
// mission kind, a period whose arm reference is out of reach (the planner's bounded descent runs its
// whole budget of MotionPlanner::kRunTimeIkIterations iterates and holds), and the damped inverse
// (the hanging arm at the straight-elbow singularity). Side by side with the baseline, one period of
// the basic loop with the joint PID on joint motion (Period/joint-motion/basic/pid). The counter
// of_2.5ms is each case's share of the 2.5 ms period at 400 Hz (printed with an SI prefix: 3.6m is
// 0.36 %); held = 1 confirms an out-of-reach case held its reference every period. The same period is
// repeated: an out-of-reach one stays out of reach, so every iteration spends the whole descent budget.
//   cmake --preset bench && cmake --build --preset bench -j2 --target control_bench
//   build/bench/tests/bench/control_bench
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "amcgen/control/adaptive_controller.h"
#include "amcgen/control/basic_controller.h"
#include "amcgen/control/composite_controller.h"
#include "amcgen/control/impedance.h"
#include "amcgen/control/joint_pid.h"
#include "amcgen/control/planner.h"
#include "amcgen/model/arm_kinematics.h"
#include "amcgen/model/spec.h"
#include "amcgen/sim/controller_factory.h"
#include "amcgen/sim/scenario.h"

namespace {

using namespace amcgen;

const Spec& spec() {
  static const Spec s = load_spec(std::string(AMCGEN_SOURCE_DIR) + "/design/specs/ducted_fan_am.yaml");
  return s;
}

const VehicleController& designed_vehicle(const std::string& name) {
  static const std::unique_ptr<VehicleController> basic = make_vehicle_controller("basic", spec(), {});
  static const std::unique_ptr<VehicleController> adaptive = make_vehicle_controller("adaptive", spec(), {});
  return name == "adaptive" ? *adaptive : *basic;
}

const ArmController& designed_arm(const std::string& name) {
  static const std::unique_ptr<ArmController> pid = make_arm_controller("pid", spec(), {});
  static const std::unique_ptr<ArmController> impedance = make_arm_controller("impedance", spec(), {});
  return name == "impedance" ? *impedance : *pid;
}

std::unique_ptr<VehicleController> vehicle(const std::string& name) {
  const VehicleController& v = designed_vehicle(name);
  if (name == "adaptive") return std::make_unique<AdaptiveVehicleController>(dynamic_cast<const AdaptiveVehicleController&>(v));
  return std::make_unique<BasicVehicleController>(dynamic_cast<const BasicVehicleController&>(v));
}

std::unique_ptr<ArmController> arm(const std::string& name) {
  const ArmController& a = designed_arm(name);
  if (name == "impedance") return std::make_unique<ImpedanceController>(dynamic_cast<const ImpedanceController&>(a));
  return std::make_unique<JointPid>(dynamic_cast<const JointPid&>(a));
}

enum class Case { ordinary, out_of_reach, damped };

// The period at time t of the scenario, with the platform where the planner wants it (1 m off for an
// out-of-reach period) and the arm at its joint reference (at the hanging q0 for the damped case).
void period(benchmark::State& state, const std::string& scenario, double t, Case kind, const std::string& veh,
            const std::string& arm_name) {
  const Scenario sc = load_scenario(scenario);
  MotionPlanner planner(spec().arm, planner_config(sc, spec().arm));
  std::unique_ptr<VehicleController> v = vehicle(veh);
  std::unique_ptr<ArmController> a = arm(arm_name);
  CompositeController c(spec().arm, *v, *a);
  Sensors s;
  // Walk the planner to t at the reference (the approach arrives and extends on the way).
  PeriodReference r;
  for (long k = 0; k <= static_cast<long>(t * 400); ++k) {
    s.t = static_cast<double>(k) / 400.0;
    s.p_n = r.vehicle.p_d;
    if (k == 0) s.p_n = sc.p0;
    s.Phi = Eigen::Vector3d(0.0, 0.0, r.vehicle.psi_d);
    s.q = kind == Case::damped ? sc.q0 : r.q_d;
    r = planner.plan(s);
    c.step(s, r);
  }
  if (kind == Case::out_of_reach) s.p_n.y() -= 1.0;
  long held = 0, damped = 0;
  for (auto _ : state) {
    const PeriodReference ref = planner.plan(s);
    const ControlOutput out = c.step(s, ref);
    benchmark::ClobberMemory();
    held += ref.held;
    damped += (out.status & kStatusArmDamped) != 0;
  }
  const double n = static_cast<double>(state.iterations());
  if (kind == Case::out_of_reach && held != state.iterations()) state.SkipWithError("the period was not out of reach");
  if (kind == Case::damped && arm_name == "impedance" && damped != state.iterations())
    state.SkipWithError("the inverse was not damped");
  state.counters["held"] = static_cast<double>(held) / n;
  // The period's share of the 2.5 ms period at 400 Hz: time per iteration / 2.5 ms.
  state.counters["of_2.5ms"] =
      benchmark::Counter(n * 2.5e-3, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// One evaluation of the impedance law (eq. (38), impedance_torque with its checks) at the contact
// pose, undamped, and at the straight-elbow q0, damped (the SVD path); moved here from the unit
// test, where a timing cannot fail. impedance.h quotes ~0.55 us and ~0.7 us at -O2.
void impedance_law(benchmark::State& state, bool damped) {
  const ArmModel& a = spec().arm;
  const IkResult ik = inverse_kinematics(a, spec().impedance.contact_b, {0.0, 90.0 * M_PI / 180.0, 0.0});
  const Eigen::VectorXd q = damped ? Eigen::Vector3d(0.0, 90.0 * M_PI / 180.0, 0.0) : Eigen::Vector3d(ik.q[0], ik.q[1], ik.q[2]);
  const Eigen::VectorXd qd = Eigen::Vector3d(0.2, -0.1, 0.3);
  const Eigen::Vector3d g_b(0.0, 0.0, 9.81), pd(0.0, 0.05, 0.0), pdd(0.0, 0.1, 0.0);
  const Eigen::Vector3d p = arm_kinematics(a, q).p_e + Eigen::Vector3d(0.001, 0.002, 0.0);
  const ImpedanceGains K;
  for (auto _ : state) {
    Eigen::Vector3d tau = impedance_torque(a, K, {}, q, qd, g_b, p, pd, pdd);
    benchmark::DoNotOptimize(tau);
  }
}

void register_all() {
  benchmark::RegisterBenchmark("ImpedanceTorque/contact-pose", [](benchmark::State& st) { impedance_law(st, false); })
      ->Unit(benchmark::kNanosecond);
  benchmark::RegisterBenchmark("ImpedanceTorque/straight-elbow-damped", [](benchmark::State& st) { impedance_law(st, true); })
      ->Unit(benchmark::kNanosecond);
  struct Where {
    const char* scenario;
    double t;
    Case kind;
    const char* label;
  };
  const Where cases[] = {
      {"hover-swing", 5.0, Case::ordinary, "joint-motion"},
      {"contact", 2.0, Case::ordinary, "ramp"},
      {"approach-contact", 25.0, Case::ordinary, "approach-extended"},
      {"contact", 2.0, Case::out_of_reach, "ramp-out-of-reach"},
      {"approach-contact", 25.0, Case::out_of_reach, "approach-out-of-reach"},
      {"approach-contact", 5.0, Case::damped, "approach-hanging-damped"},
  };
  for (const Where& w : cases)
    for (const char* veh : {"basic", "adaptive"})
      for (const char* a : {"pid", "joint", "impedance"}) {
        const std::string name = std::string("Period/") + w.label + "/" + veh + "/" + a;
        benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& st) { period(st, w.scenario, w.t, w.kind, veh, a); })
            ->Unit(benchmark::kMicrosecond);
      }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
