#pragma once
// The report of `amcgen analyze`: poles, stability, H-infinity norm, certified L1 norm,
// relative degrees, transmission zeros and (with a feedback gain) disk margins.
#include <nlohmann/json.hpp>
#include <optional>

#include "amcgen/numerics/state_space.h"

namespace amcgen {

/// A static loop u = -K y closed around plant, whose disk margins at the plant input are reported.
struct MarginLoop {
  StateSpace plant;
  Eigen::MatrixXd K;
};

/// Analyses sys. Keys (a contract for other tools): states, inputs, outputs, poles ([re, im]),
/// stable, spectral_abscissa, hinf {value, omega} (null when unstable; omega null at infinity),
/// l1 {lower, upper} (null when unstable), relative_degree, zeros, minimum_phase, and with a
/// loop: disk_margin {loop_at_a_time: [{alpha, gain_db, phase_deg}], multiloop: {...}}.
/// A part that cannot be computed is null with a "<key>_why" string next to it.
nlohmann::json analyze_system(const StateSpace& sys, const std::optional<MarginLoop>& loop = std::nullopt);

}  // namespace amcgen
