#include "amcgen/sim/contact_confirmation.h"

#include <fmt/format.h>

#include "amcgen/control/impedance.h"
#include "amcgen/sim/scenario.h"
#include "amcgen/sim/simulator.h"

namespace amcgen {

ContactConfirmation confirm_contact(const Spec& spec, const ImpedanceGains& gains, VehicleController& vehicle,
                                    const std::string& vehicle_name, double F_max) {
  const Scenario sc = load_scenario("contact", spec.file);
  const SimulationOptions opt = simulation_options(spec, sc);
  const Plant plant = make_plant(spec, sc.q0);
  ImpedanceController arm(spec.arm, gains, spec.frames.gravity);
  const SimulationResult r = simulate(plant, sc, vehicle, arm, opt);
  ContactConfirmation c;
  c.vehicle = vehicle_name;
  c.first_impact_N = r.contact.first_impact_N;
  c.max_force_N = r.contact.max_force_N;
  c.peaks_N = r.contact.peaks_N;
  c.diverged = r.diverged;
  c.diverged_why = r.diverged_why;
  c.final_error_m = end_effector_metrics(r.log).final_error_m;
  // "The force decays": over the last second before the wall vanishes the mean contact force is
  // below half of the first impact (a steady push K_P delta of ~1 N is what should remain).
  const double t_gone = sc.wall ? sc.wall->vanish_at : opt.duration;
  double sum = 0.0;
  long rows = 0;
  for (const LogRow& row : r.log)
    if (row.t >= t_gone - 1.0 && row.t < t_gone) {
      sum += row.f_ext_n.norm();
      ++rows;
    }
  const double late = rows > 0 ? sum / static_cast<double>(rows) : 0.0;
  c.decays = c.first_impact_N > 0.0 && late < 0.5 * c.first_impact_N;
  c.settled = !r.diverged && c.final_error_m <= 0.01;
  const bool impact_ok = c.first_impact_N > 0.0 && c.first_impact_N <= F_max;
  c.pass = impact_ok && c.decays && c.settled && !r.diverged;
  c.why = fmt::format("first impact {:.2f} N (limit {} N{}), {} contact(s), mean force over the last second before "
                      "the wall vanishes {:.2f} N, final end-effector error {:.4f} m{}",
                      c.first_impact_N, F_max, c.first_impact_N > 0.0 ? "" : "; the arm never touched the wall",
                      c.peaks_N.size(), late, c.final_error_m, r.diverged ? "; DIVERGED: " + r.diverged_why : "");
  return c;
}

void add_contact_confirmation(ImpedanceDesign& d, const Spec& spec, VehicleController& vehicle,
                              const std::string& vehicle_name) {
  d.confirmation = confirm_contact(spec, d.gains, vehicle, vehicle_name, d.F_max);
  Condition c;
  c.name = "confirmed in the contact simulation";
  c.channel = "all";
  c.holds = d.confirmation->pass;
  c.why = d.confirmation->why;
  d.checks.push_back(c);
  d.pass = d.pass && d.confirmation->pass;
}

}  // namespace amcgen
