#pragma once
// The robustness campaign's pass criteria (issue 12 item 6), judged on one flown leg.
//
//   every leg   not diverged (the simulator's own checks: finite state, platform within 20 m of its
//               reference, |phi|, |theta| < 80 deg);
//   hover       from hover_settle_s on (a diverged leg: from 0), the platform within hover_position_max_m of its
//   reference on each
//               axis and within hover_attitude_max_deg in phi, theta and psi (error_metrics);
//   contact     over the whole leg, the platform within contact_position_max_m and contact_attitude_max_deg;
//               the end effector touches the wall (contact made), is on it in at least contact_kept_min of
//               the logged periods from the first touch until the wall vanishes or the leg ends (contact
//               kept), and the contact force never exceeds F_max_N (first impact and any later one).
// Why these bounds. Hover: the scenario steps the joint reference at t = 0 from q0 to the random motion's
// start, a transient the nominal plant has too (8.8-14 deg of roll, 0.24-0.43 m of y in its first 2 s at
// joint amplitudes 0.2-0.8), which the slow position loop takes ~4 s to recover: the leg is judged after it.
// After 4 s the nominal adaptive loop's worst deviations are 0.148 m and 2.3 deg (amplitude 0.8, 10 s): the
// bounds, 0.30 m and 5 deg, allow a perturbed plant twice the nominal worst. Contact: 0.10 m is two thirds of
// the 0.15 m between the platform and the wall (design/scenarios/contact.yaml), so the platform neither hits
// the wall nor pulls the arm off it (nominal: 0.077 m); 10 deg, twice the nominal 4.6 deg, moves the arm's
// reach along the wall by 0.39 m sin(10 deg) = 6.8 cm; contact kept 95 % of the time tolerates chatter of
// a few periods but not a bounce; F_max is the impedance design's limit (spec impedance.tune.F_max, the
// paper's "less than 5 N" of Sec. 3.4.2; 5 N without it).
//
// score: the largest ratio of a figure to its bound (position, attitude, and in contact f_max / F_max_N and
// the lost fraction / (1 - contact_kept_min)); a leg with score > 1 fails. Diverged legs have score infinity
// (written as JSON null).
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "amcgen/model/spec.h"
#include "amcgen/sim/scenario.h"
#include "amcgen/sim/simulator.h"

namespace amcgen {

struct CampaignCriteria {
  double hover_settle_s = 4.0;
  double hover_position_max_m = 0.30;
  double hover_attitude_max_deg = 5.0;
  double contact_position_max_m = 0.10;
  double contact_attitude_max_deg = 10.0;
  double contact_kept_min = 0.95;
  double F_max_N = 5.0;
};

/// The criteria for a spec: F_max_N from impedance.tune.F_max when the spec gives it.
CampaignCriteria campaign_criteria(const Spec& spec);

struct LegVerdict {
  bool pass = false;
  std::vector<std::string>
      failed;  ///< the criteria not met: diverged, position, attitude, contact_made, contact_kept, force
  double score = std::numeric_limits<double>::infinity();
  nlohmann::json figures;  ///< the figures the criteria read (m, deg, N, s)
};

/// Judges a finished leg of scenario sc by the criteria above (contact criteria when sc has a wall).
LegVerdict judge_leg(const Scenario& sc, const SimulationResult& res, const CampaignCriteria& c);

/// The JSON of a verdict: {pass, failed, score (null when infinite), figures...}.
nlohmann::json verdict_json(const LegVerdict& v);

}  // namespace amcgen
