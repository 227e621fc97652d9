// The flight code's first rule: no heap in the per-period path. A counting malloc (glibc's
// __libc_* entry points underneath; operator new and Eigen both allocate through malloc) counts the
// allocations of MotionPlanner::plan + CompositeController::step over 10^4 periods of every
// controller combination, on each kind of mission, after a warm-up, and requires none.
#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "amcgen/control/adaptive_controller.h"
#include "amcgen/control/basic_controller.h"
#include "amcgen/control/composite_controller.h"
#include "amcgen/control/impedance.h"
#include "amcgen/control/joint_pid.h"
#include "amcgen/control/planner.h"
#include "amcgen/model/spec.h"
#include "amcgen/sim/controller_factory.h"
#include "amcgen/sim/scenario.h"
#include "default_spec.h"

#if defined(__SANITIZE_ADDRESS__)
#define AMCGEN_COUNT_MALLOC 0  // the sanitizer owns malloc
#else
#define AMCGEN_COUNT_MALLOC 1
#endif

namespace {
bool g_counting = false;
long g_allocations = 0;
inline void note() {
  if (g_counting) ++g_allocations;
}
}  // namespace

#if AMCGEN_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  note();
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t a, std::size_t n) {
  note();
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) {
  note();
  return __libc_memalign(a, n);
}
int posix_memalign(void** p, std::size_t a, std::size_t n) {
  note();
  *p = __libc_memalign(a, n);
  return *p ? 0 : ENOMEM;
}
}
#endif

namespace amcgen {
namespace {

using test::spec;  // design/specs/ducted_fan_am.yaml

// Each controller is designed once (the adaptive design and the impedance tuning take a while) and
// copied for every run.
template <class T, class Base>
const T& designed(std::unique_ptr<Base> (*make)(const std::string&, const Spec&, const SimulationOptions&),
                  const char* name) {
  static const std::unique_ptr<Base> c = make(name, spec(), SimulationOptions{});
  return dynamic_cast<const T&>(*c);
}

std::unique_ptr<VehicleController> vehicle(const std::string& name) {
  if (name == "adaptive")
    return std::make_unique<AdaptiveVehicleController>(
        designed<AdaptiveVehicleController>(&make_vehicle_controller, "adaptive"));
  return std::make_unique<BasicVehicleController>(designed<BasicVehicleController>(&make_vehicle_controller, "basic"));
}

std::unique_ptr<ArmController> arm_controller(const std::string& name) {
  if (name == "impedance")
    return std::make_unique<ImpedanceController>(designed<ImpedanceController>(&make_arm_controller, "impedance"));
  return std::make_unique<JointPid>(designed<JointPid>(&make_arm_controller, "pid"));
}

// Measurements near the reference with a small wobble, the arm at its joint references; every
// `jump` periods the platform is 1 m off (the arm reference out of reach: the planner's bounded
// descent fails and holds the last reference).
Sensors sensors(long k, const PeriodReference& last, long jump) {
  Sensors s;
  const double t = static_cast<double>(k) / 400.0;
  s.t = t;
  s.p_n = last.vehicle.p_d + Eigen::Vector3d(0.003 * std::sin(3 * t), 0.004 * std::cos(2 * t), 0.002 * std::sin(t));
  if (jump > 0 && k % jump == 0) s.p_n.y() -= 1.0;
  s.Phi = Eigen::Vector3d(0.01 * std::sin(2 * t), -0.01 * std::cos(3 * t), last.vehicle.psi_d + 0.005 * std::sin(t));
  s.v_b = Eigen::Vector3d(0.003 * std::cos(3 * t), -0.002, 0.001 * std::sin(5 * t));
  s.w_b = Eigen::Vector3d(0.01 * std::cos(2 * t), 0.01 * std::sin(3 * t), 0.0);
  for (std::size_t i = 0; i < 3; ++i) {
    s.q[i] = last.q_d[i] + 0.002 * std::sin(t + static_cast<double>(i));
    s.qd[i] = 0.01 * std::cos(t + static_cast<double>(i));
  }
  return s;
}

struct Counts {
  long allocations = 0, held = 0, damped = 0, earth = 0;
};

Counts fly(const std::string& scenario, const std::string& veh, const std::string& arm_name, long jump) {
  const Scenario sc = load_scenario(scenario);
  MotionPlanner planner(spec().arm, planner_config(sc, spec().arm));
  std::unique_ptr<VehicleController> v = vehicle(veh);
  std::unique_ptr<ArmController> a = arm_controller(arm_name);
  CompositeController c(spec().arm, *v, *a);
  PeriodReference last = planner.plan(sensors(0, PeriodReference{}, 0));
  Counts n;
  const long warm_up = 100, periods = 10000;
  for (long k = 1; k <= warm_up + periods; ++k) {
    const Sensors s = sensors(k, last, jump);
    g_counting = k > warm_up;
    const PeriodReference r = planner.plan(s);
    const ControlOutput out = c.step(s, r);
    g_counting = false;
    if (!r.held) last = r;
    n.held += r.held;
    n.earth += r.frame == ArmTargetFrame::earth;
    n.damped += (out.status & kStatusArmDamped) != 0;
  }
  n.allocations = g_allocations;
  g_allocations = 0;
  return n;
}

TEST(Allocation, CounterSeesHeapAllocations) {
  if (!AMCGEN_COUNT_MALLOC) GTEST_SKIP() << "the sanitizer owns malloc";
  g_allocations = 0;
  g_counting = true;
  { const Eigen::VectorXd v = Eigen::VectorXd::Ones(100); EXPECT_EQ(v.size(), 100); }
  { const auto p = std::make_unique<double>(1.0); EXPECT_EQ(*p, 1.0); }
  g_counting = false;
  EXPECT_EQ(g_allocations, 2);  // Eigen's malloc and operator new are both seen
  g_allocations = 0;
}

// Joint motion (eq. (42)), the end-effector ramp against the wall, and the approach (hanging arm at the
// straight-elbow singularity, then the extension), each with periods out of reach.
TEST(Allocation, NoHeapInAnyPeriodOfAnyControllerCombination) {
  if (!AMCGEN_COUNT_MALLOC) GTEST_SKIP() << "the sanitizer owns malloc";
  for (const char* scenario : {"hover-swing", "contact", "approach-contact"})
    for (const char* veh : {"basic", "adaptive"})
      for (const char* arm : {"pid", "joint", "impedance"}) {
        const Counts n = fly(scenario, veh, arm, 997);
        EXPECT_EQ(n.allocations, 0) << scenario << " " << veh << " " << arm;
        // The runs went where the test claims: task-space references, held ones, and (impedance) the damped inverse.
        if (std::string(scenario) != "hover-swing") {
          EXPECT_GT(n.earth, 1000) << scenario;
          EXPECT_GT(n.held, 5) << scenario;
        }
        if (std::string(scenario) == "approach-contact" && std::string(arm) == "impedance") {
          EXPECT_GT(n.damped, 100);
        }
      }
}

}  // namespace
}  // namespace amcgen
