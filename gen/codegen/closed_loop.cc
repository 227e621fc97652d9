#include "codegen/closed_loop.h"

#include <cmath>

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

ClosedLoopFigure figure(const std::string& name, double ref, double pkg) {
  const double allowed = std::max(kClosedLoopRelTol * std::fabs(ref), kClosedLoopAbsFloor);
  return {name, ref, pkg, std::fabs(pkg - ref) <= allowed};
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
  for (std::size_t i = 0; i < kErrorChannels.size(); ++i)
    r.figures.push_back(figure(std::string("rmse_") + kErrorChannels[i], ma.rmse[i], mb.rmse[i]));
  if (a.contact.impacts > 0 || b.contact.impacts > 0) {
    r.figures.push_back(figure("first_impact_N", a.contact.first_impact_N, b.contact.first_impact_N));
    r.figures.push_back(figure("max_force_N", a.contact.max_force_N, b.contact.max_force_N));
    r.figures.push_back(figure("impacts", a.contact.impacts, b.contact.impacts));
  }
  r.pass = !a.diverged && !b.diverged;
  for (const ClosedLoopFigure& f : r.figures) r.pass = r.pass && f.pass;
  return r;
}

}  // namespace amcgen::codegen
