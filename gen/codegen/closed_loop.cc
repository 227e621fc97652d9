#include "codegen/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "amcgen/control/planner.h"
#include "amcgen/sim/scenario.h"
#include "amcgen/sim/simulator.h"
#include "codegen/generate.h"
#include "codegen/loaded_controller.h"
#include "codegen/reference.h"

namespace amcgen::codegen {
namespace {

SimulationResult fly(const Spec& spec, const Scenario& sc, PeriodController& c) {
  const Plant plant = make_plant(spec, sc.q0);
  MotionPlanner planner(spec.arm, planner_config(sc, spec.arm));
  return simulate(plant, sc, planner, c, simulation_options(spec, sc));
}

// One group of figures in one unit (the three position RMSEs, the three attitude RMSEs, the two forces,
// the impact count), compared normwise: |pkg_i - ref_i| <= kClosedLoopRelTol * max_j |ref_j| (or the
// floor). A componentwise relative test would judge a channel the scenario barely excites (x_b along the
// wall in contact: a few micrometres of RMSE, all of it the package's own rounding fed back) by its own
// tiny size; normwise, every channel is held to 1 % of what the scenario resolves in that unit.
void add_group(ClosedLoopResult& r, const std::vector<std::string>& names, const std::vector<double>& ref,
               const std::vector<double>& pkg) {
  double scale = 0.0;
  for (double x : ref) scale = std::max(scale, std::fabs(x));
  const double allowed = std::max(kClosedLoopRelTol * scale, kClosedLoopAbsFloor);
  for (std::size_t i = 0; i < names.size(); ++i)
    r.figures.push_back({names[i], ref[i], pkg[i], std::fabs(pkg[i] - ref[i]) <= allowed});
}

}  // namespace

ClosedLoopResult fly_closed_loop(const std::string& pkg, const DesignData& d, const Program& p, const std::string& scenario) {
  const Spec spec = design_spec(d);
  const Scenario sc = load_scenario(scenario);
  ReferenceStepper ref(d, p);
  LoadedController gen(pkg, true, true);
  const SimulationResult a = fly(spec, sc, ref.controller(true, true));
  const SimulationResult b = fly(spec, sc, gen);
  ClosedLoopResult r;
  r.scenario = scenario;
  r.reference_diverged = a.diverged;
  r.package_diverged = b.diverged;
  const ErrorMetrics ma = error_metrics(a.log), mb = error_metrics(b.log);
  for (std::size_t g = 0; g < 2; ++g) {  // positions (m), then attitudes (deg)
    std::vector<std::string> names;
    std::vector<double> x, y;
    for (std::size_t i = 3 * g; i < 3 * g + 3; ++i) {
      names.push_back(std::string("rmse_") + kErrorChannels[i]);
      x.push_back(ma.rmse[i]);
      y.push_back(mb.rmse[i]);
    }
    add_group(r, names, x, y);
  }
  if (a.contact.impacts > 0 || b.contact.impacts > 0) {
    add_group(r, {"first_impact_N", "max_force_N"}, {a.contact.first_impact_N, a.contact.max_force_N},
              {b.contact.first_impact_N, b.contact.max_force_N});
    add_group(r, {"impacts"}, {static_cast<double>(a.contact.impacts)}, {static_cast<double>(b.contact.impacts)});
  }
  r.pass = !a.diverged && !b.diverged;
  for (const ClosedLoopFigure& f : r.figures) r.pass = r.pass && f.pass;
  return r;
}

}  // namespace amcgen::codegen
