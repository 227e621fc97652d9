#include "amcgen/synthesis/analysis.h"

#include <cmath>
#include <exception>

#include "amcgen/model/json_eigen.h"
#include "amcgen/numerics/disk_margin.h"
#include "amcgen/numerics/hinf_norm.h"
#include "amcgen/numerics/l1_norm.h"
#include "amcgen/numerics/structure.h"

namespace amcgen {
namespace {

nlohmann::json disk_json(const DiskMargin& d) {
  return {{"alpha", to_json_number(d.alpha)},
          {"gain_db", to_json_number(d.gain_db)},
          {"gain_db_low", to_json_number(d.gain_db_low)},
          {"phase_deg", to_json_number(d.phase_deg)},
          {"omega", to_json_number(d.omega)}};
}

// Runs one part of the report; a failure becomes null plus "<key>_why", never an abort.
template <class F>
void part(nlohmann::json& out, const char* key, F&& f) {
  try {
    out[key] = f();
  } catch (const std::exception& e) {
    out[key] = nullptr;
    out[std::string(key) + "_why"] = e.what();
  }
}

}  // namespace

nlohmann::json analyze_system(const StateSpace& sys, const std::optional<MarginLoop>& loop) {
  check_state_space(sys, "analyze");
  nlohmann::json out;
  out["states"] = sys.states();
  out["inputs"] = sys.inputs();
  out["outputs"] = sys.outputs();
  out["sample_time"] = sys.Ts;
  out["poles"] = to_json(poles(sys));
  const bool stable = is_stable(sys);
  out["stable"] = stable;
  out["spectral_abscissa"] = to_json_number(spectral_abscissa(sys.A));
  if (stable) {
    part(out, "hinf", [&] {
      const HinfNorm h = hinf_norm(sys);
      return nlohmann::json{{"value", h.value}, {"omega", to_json_number(h.omega)},
                            {"lower", h.lower}, {"upper", h.upper}};
    });
    part(out, "l1", [&] {
      const L1Bracket b = l1_norm(sys);
      return nlohmann::json{{"lower", b.lower}, {"upper", b.upper},
                            {"row_lower", b.row_lower}, {"row_upper", b.row_upper}};
    });
  } else {
    out["hinf"] = nullptr;
    out["hinf_why"] = "unstable: the H-infinity norm is infinite";
    out["l1"] = nullptr;
    out["l1_why"] = "unstable: the L1 norm is infinite";
  }
  part(out, "relative_degree", [&] { return nlohmann::json(relative_degrees(sys)); });
  part(out, "zeros", [&] { return to_json(transmission_zeros(sys)); });
  part(out, "minimum_phase", [&] { return nlohmann::json(is_minimum_phase(sys)); });
  if (loop) {
    part(out, "disk_margin", [&] {
      const DiskMarginReport r = disk_margins(loop->plant, loop->K);
      nlohmann::json lat = nlohmann::json::array();
      for (const auto& d : r.loop_at_a_time) lat.push_back(disk_json(d));
      return nlohmann::json{{"sigma", r.sigma}, {"loop_at_a_time", lat}, {"multiloop", disk_json(r.multiloop)}};
    });
  }
  return out;
}

}  // namespace amcgen
