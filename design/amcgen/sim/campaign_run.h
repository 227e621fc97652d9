#pragma once
// One run of the robustness campaign (issue 12 item 6): the plant of draw_sample flown through the
// campaign's legs by each controller, and judged (campaign_verdict.h), as one JSON object.
//
// Legs (the paper's scenarios that exercise the perturbations):
//   hover    design/scenarios/hover-random.yaml (Sec. 4.2, scenario 1): hover at 1 m under seeded random
//            joint motion, the arm on its joint PID: payload, link masses, hover model, delay, noise and
//            the joint-motion amplitude all act on the platform through mu_m of eq. (4);
//   contact  design/scenarios/contact.yaml (Sec. 3.4.2, Fig. 9): the arm extends into the wall, impedance
//            arm: the wall stiffness and the same plant.
// Each controller is designed once on the nominal spec (the planner and the controllers know only the
// nominal arm); each leg starts it afresh. The actuators' delay is the spec's input_delay_s plus the
// sample's.
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "amcgen/control/composite_controller.h"
#include "amcgen/model/spec.h"
#include "amcgen/sim/campaign_sample.h"
#include "amcgen/sim/campaign_verdict.h"
#include "amcgen/sim/scenario.h"

namespace amcgen {

struct CampaignLeg {
  std::string name;        ///< hover | contact
  Scenario scenario;       ///< as loaded, with the leg's duration
  bool impedance = false;  ///< the arm's impedance mode (else the joint PID)
};

/// The legs above, loaded as `amcgen simulate` loads them (load_scenario with the spec's file) and checked
/// against the spec's arm, each leg's duration min(the scenario's, duration_s). Throws what load_scenario and
/// check_scenario_arm throw, and InputError for duration_s not positive.
std::vector<CampaignLeg> campaign_legs(const Spec& spec, double duration_s);

/// A controller under test: `make(impedance)` returns it in its initial state, from one design.
struct CampaignController {
  std::string name;  ///< reference | generated
  std::function<std::unique_ptr<PeriodController>(bool impedance)> make;
};

/// The reference controllers of control/: the adaptive vehicle controller of design_adaptive(spec) (eqs.
/// (16)-(23)) with the joint PID (default_joint_pid_gains) or the impedance arm (impedance_gains(spec)),
/// designed here once. Throws std::domain_error when the adaptive design fails its checks, and what
/// impedance_gains throws.
CampaignController reference_controller(const Spec& spec);

/// The sample as JSON: payload_kg, link_mass_factor, hover_factor ({"A[w,u]": f, "B[p,rol]": f, ...},
/// the perturbed entries by state and input names), input_delay_s, noise_scale, noise_seed, k_wall_N_m,
/// joint_amplitude, joint_seed.
nlohmann::json sample_json(const Spec& spec, const CampaignSample& s);

/// Run s flown by every controller through every leg: {run, seed, sample, controllers: {name: {pass, score,
/// legs: {leg: verdict_json}}}}. A controller passes a run when it passes every leg; its score is the legs'
/// largest (null when a leg diverged). Deterministic: equal inputs give equal JSON (no wall-clock time in it).
nlohmann::json fly_run(const Spec& spec, const std::vector<CampaignLeg>& legs,
                       const std::vector<CampaignController>& controllers, const CampaignSample& s,
                       const CampaignCriteria& c);

}  // namespace amcgen
