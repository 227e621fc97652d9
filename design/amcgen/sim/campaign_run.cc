#include "amcgen/sim/campaign_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "amcgen/control/adaptive_controller.h"
#include "amcgen/control/impedance.h"
#include "amcgen/control/joint_pid.h"
#include "amcgen/control/planner.h"
#include "amcgen/model/error.h"
#include "amcgen/synthesis/adaptive_design.h"
#include "amcgen/synthesis/impedance_design.h"

namespace amcgen {
namespace {

// The composite controller owning its two controllers, so that a leg gets one object.
class OwnedComposite : public PeriodController {
 public:
  OwnedComposite(const ArmModel& arm, std::unique_ptr<VehicleController> v, std::unique_ptr<ArmController> a)
      : vehicle_(std::move(v)), arm_(std::move(a)), composite_(arm, *vehicle_, *arm_) {}
  ControlOutput step(const Sensors& s, const PeriodReference& r) override { return composite_.step(s, r); }
  Diagnostics diagnostics() const override { return composite_.diagnostics(); }

 private:
  std::unique_ptr<VehicleController> vehicle_;
  std::unique_ptr<ArmController> arm_;
  CompositeController composite_;
};

nlohmann::json score_json(double score) {
  return std::isfinite(score) ? nlohmann::json(score) : nlohmann::json(nullptr);
}

}  // namespace

std::vector<CampaignLeg> campaign_legs(const Spec& spec, double duration_s) {
  if (!(std::isfinite(duration_s) && duration_s > 0.0))
    throw InputError("<command line>", 0, "--duration",
                     fmt::format("must be a positive number of seconds, got {}", duration_s));
  std::vector<CampaignLeg> legs = {{"hover", load_scenario("hover-random", spec.file), false},
                                   {"contact", load_scenario("contact", spec.file), true}};
  for (CampaignLeg& l : legs) {
    check_scenario_arm(l.scenario, spec.arm);
    l.scenario.duration = std::min(l.scenario.duration, duration_s);
  }
  return legs;
}

CampaignController reference_controller(const Spec& spec) {
  const AdaptiveDesign d = design_adaptive(spec);
  if (!d.pass || !d.law)
    throw std::domain_error(
        fmt::format("{}: the adaptive design fails its checks; run `amcgen design` for the report", spec.file));
  const AdaptiveLaw law = *d.law;
  const ImpedanceGains gains = impedance_gains(spec);
  const JointPidGains pid = default_joint_pid_gains(spec.arm.dof());
  const ArmModel arm = spec.arm;
  const double g = spec.frames.gravity, T = 1.0 / spec.implementation.rate_hz;
  return {"reference", [=](bool impedance) -> std::unique_ptr<PeriodController> {
            std::unique_ptr<ArmController> a;
            if (impedance)
              a = std::make_unique<ImpedanceController>(arm, gains, g);
            else
              a = std::make_unique<JointPid>(pid, arm.dof(), T);
            return std::make_unique<OwnedComposite>(arm, std::make_unique<AdaptiveVehicleController>(law),
                                                    std::move(a));
          }};
}

nlohmann::json sample_json(const Spec& spec, const CampaignSample& s) {
  const HoverModel& h = spec.hover_model;
  nlohmann::json hover = nlohmann::json::object();
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 9; ++j)
      if (s.A_factor(i, j) != 1.0) hover[fmt::format("A[{},{}]", h.states[i], h.states[j])] = s.A_factor(i, j);
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 4; ++j)
      if (s.B_factor(i, j) != 1.0) hover[fmt::format("B[{},{}]", h.states[i], h.inputs[j])] = s.B_factor(i, j);
  std::vector<double> links(s.link_mass_factor.begin(), s.link_mass_factor.begin() + spec.arm.dof());
  return {{"payload_kg", s.payload_kg},   {"link_mass_factor", links},
          {"hover_factor", hover},        {"input_delay_s", s.input_delay_s},
          {"noise_scale", s.noise_scale}, {"noise_seed", s.noise_seed},
          {"k_wall_N_m", s.k_wall},       {"joint_amplitude", s.joint_amplitude},
          {"joint_seed", s.joint_seed}};
}

nlohmann::json fly_run(const Spec& spec, const std::vector<CampaignLeg>& legs,
                       const std::vector<CampaignController>& controllers, const CampaignSample& s,
                       const CampaignCriteria& c) {
  nlohmann::json by_controller = nlohmann::json::object();
  std::vector<Plant> plants;
  std::vector<Scenario> scenarios;
  for (const CampaignLeg& l : legs) {
    plants.push_back(perturbed_plant(spec, l.scenario.q0, s));
    scenarios.push_back(perturbed_scenario(l.scenario, s));
  }
  for (const CampaignController& ctrl : controllers) {
    nlohmann::json leg_json = nlohmann::json::object();
    bool pass = true;
    double score = 0.0;
    for (std::size_t i = 0; i < legs.size(); ++i) {
      SimulationOptions opts = simulation_options(spec, scenarios[i]);
      opts.input_delay_s += s.input_delay_s;
      MotionPlanner planner(spec.arm, planner_config(scenarios[i], spec.arm));  // the nominal arm: flight software
      const std::unique_ptr<PeriodController> controller = ctrl.make(legs[i].impedance);
      const LegVerdict v = judge_leg(scenarios[i], simulate(plants[i], scenarios[i], planner, *controller, opts), c);
      leg_json[legs[i].name] = verdict_json(v);
      pass = pass && v.pass;
      score = std::max(score, v.score);
    }
    by_controller[ctrl.name] = {{"pass", pass}, {"score", score_json(score)}, {"legs", leg_json}};
  }
  return {{"run", s.run}, {"seed", s.seed}, {"sample", sample_json(spec, s)}, {"controllers", by_controller}};
}

}  // namespace amcgen
