#include "amcgen/sim/campaign_verdict.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace amcgen {
namespace {

// The fraction of the logged periods from the first touch (t_touch >= 0) until the wall vanishes with
// contact force, and the first period without it (-1: none).
std::pair<double, double> contact_kept(const std::vector<LogRow>& log, double t_touch, double t_gone) {
  long in = 0, all = 0;
  double t_lost = -1.0;
  for (const LogRow& r : log) {
    if (r.t < t_touch || r.t >= t_gone) continue;
    ++all;
    if (r.f_ext_n.norm() > 0.0)
      ++in;
    else if (t_lost < 0.0)
      t_lost = r.t;
  }
  return {all > 0 ? static_cast<double>(in) / static_cast<double>(all) : 0.0, t_lost};
}

}  // namespace

CampaignCriteria campaign_criteria(const Spec& spec) {
  CampaignCriteria c;
  if (spec.impedance.tune && spec.impedance.tune->F_max) c.F_max_N = *spec.impedance.tune->F_max;
  return c;
}

LegVerdict judge_leg(const Scenario& sc, const SimulationResult& res, const CampaignCriteria& c) {
  LegVerdict v;
  const bool contact = sc.wall.has_value();
  // A leg that diverged before the settling time is judged on all of it (its figures say how far it went).
  const ErrorMetrics m = error_metrics(res.log, contact || res.diverged ? 0.0 : c.hover_settle_s);
  const double e_p = std::max({m.max_abs_dev[0], m.max_abs_dev[1], m.max_abs_dev[2]});
  const double e_Phi = std::max({m.max_abs_dev[3], m.max_abs_dev[4], m.max_abs_dev[5]});
  const double p_max = contact ? c.contact_position_max_m : c.hover_position_max_m;
  const double Phi_max = contact ? c.contact_attitude_max_deg : c.hover_attitude_max_deg;
  v.figures = {{"max_position_error_m", e_p},
               {"max_attitude_error_deg", e_Phi},
               {"diverged", res.diverged},
               {"diverged_why", res.diverged_why}};
  double score = std::max(e_p / p_max, e_Phi / Phi_max);
  if (res.diverged) v.failed.push_back("diverged");
  if (e_p > p_max) v.failed.push_back("position");
  if (e_Phi > Phi_max) v.failed.push_back("attitude");
  if (contact) {
    const double t_touch = first_contact_time(res.log);
    const auto [kept, t_lost] =
        t_touch >= 0.0 ? contact_kept(res.log, t_touch, sc.wall->vanish_at) : std::pair<double, double>(0.0, -1.0);
    v.figures["first_contact_s"] = t_touch;
    v.figures["contact_kept_fraction"] = kept;
    v.figures["contact_lost_s"] = t_lost;
    v.figures["impacts"] = res.contact.impacts;
    v.figures["first_impact_N"] = res.contact.first_impact_N;
    v.figures["max_force_N"] = res.contact.max_force_N;
    score = std::max({score, res.contact.max_force_N / c.F_max_N, (1.0 - kept) / (1.0 - c.contact_kept_min)});
    if (t_touch < 0.0) v.failed.push_back("contact_made");
    if (t_touch >= 0.0 && kept < c.contact_kept_min) v.failed.push_back("contact_kept");
    if (res.contact.max_force_N > c.F_max_N) v.failed.push_back("force");
  }
  v.score = res.diverged ? std::numeric_limits<double>::infinity() : score;
  v.pass = v.failed.empty();
  return v;
}

nlohmann::json verdict_json(const LegVerdict& v) {
  nlohmann::json j = v.figures;
  j["pass"] = v.pass;
  j["failed"] = v.failed;
  j["score"] = std::isfinite(v.score) ? nlohmann::json(v.score) : nlohmann::json(nullptr);
  return j;
}

}  // namespace amcgen
