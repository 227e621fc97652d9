#include "amcgen/synthesis/adaptive_design.h"
#include "amcgen/sim/controller_factory.h"

#include <fmt/format.h>

#include <algorithm>

#include "amcgen/control/basic_controller.h"
#include "amcgen/control/impedance.h"
#include "amcgen/control/joint_pid.h"
#include "amcgen/synthesis/impedance_design.h"
#include "amcgen/synthesis/inner_loop.h"

namespace amcgen {
namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

void check_known(const std::string& what, const std::string& name, const std::vector<std::string>& known) {
  if (std::find(known.begin(), known.end(), name) == known.end())
    throw std::invalid_argument(fmt::format("unknown {} controller '{}' (known: {})", what, name, joined(known)));
}

}  // namespace

std::vector<std::string> vehicle_controller_names() { return {"basic", "adaptive"}; }
std::vector<std::string> arm_controller_names() { return {"pid", "joint", "impedance"}; }

std::unique_ptr<VehicleController> make_vehicle_controller(const std::string& name, const Spec& spec,
                                                           const SimulationOptions& /*opts*/) {
  check_known("vehicle", name, vehicle_controller_names());
  if (name == "adaptive") {
    // The sampled adaptive controller of the verified design, at the spec's rate.
    const AdaptiveDesign d = design_adaptive(spec);
    if (!d.pass || !d.law) {
      std::string failed;
      for (const auto& c : d.checks)
        if (!c.holds) failed += fmt::format("\n  {} ({}): {}", c.name, c.channel, c.why);
      throw std::domain_error(fmt::format("{}: the adaptive design fails its checks; run `amcgen design` for the "
                                          "report and a proposal:{}", spec.file, failed));
    }
    return std::make_unique<AdaptiveVehicleController>(*d.law);
  }
  const InnerClosedLoop loop = inner_closed_loop(spec);
  const DesiredGain kd = desired_gain(loop.closed, spec.hover_model.outputs);
  if (!kd.K_des)
    throw std::domain_error(fmt::format("{}: the basic controller needs K_des = -(C_b A_bc^-1 B_bc)^-1 of eq. (22): {}",
                                        spec.file, kd.why));
  return std::make_unique<BasicVehicleController>(loop.K, *kd.K_des, spec.hover_model.outputs);
}

std::unique_ptr<ArmController> make_arm_controller(const std::string& name, const Spec& spec,
                                                   const SimulationOptions& opts) {
  check_known("arm", name, arm_controller_names());
  if (!(opts.rate_hz > 0.0))
    throw std::invalid_argument(fmt::format("make_arm_controller: rate_hz must be > 0, got {}", opts.rate_hz));
  if (name == "impedance") return std::make_unique<ImpedanceController>(spec.arm, impedance_gains(spec), spec.frames.gravity);
  const int dof = spec.arm.dof();
  return std::make_unique<JointPid>(default_joint_pid_gains(dof), dof, 1.0 / opts.rate_hz);
}


}  // namespace amcgen
