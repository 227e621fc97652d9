#pragma once
// The last step of the arm's design (synthesis/impedance_design.h, step 5): the `contact` scenario
// flown with the designed gains. It lives in sim/ because it runs the simulator.
#include <string>

#include "amcgen/control/controllers.h"
#include "amcgen/model/spec.h"
#include "amcgen/synthesis/impedance_design.h"

namespace amcgen {

/// Flies the spec's `contact` scenario (design/scenarios/contact.yaml, the wall at the spec's
/// k_wall) with `vehicle` for the platform and ImpedanceController(gains) for the arm, and judges
/// it against F_max (see ContactConfirmation).
ContactConfirmation confirm_contact(const Spec& spec, const ImpedanceGains& gains, VehicleController& vehicle,
                                    const std::string& vehicle_name, double F_max);

/// Runs confirm_contact with the design's gains and limit, stores it in d.confirmation, appends
/// its verdict to d.checks and folds it into d.pass.
void add_contact_confirmation(ImpedanceDesign& d, const Spec& spec, VehicleController& vehicle,
                              const std::string& vehicle_name);

}  // namespace amcgen
