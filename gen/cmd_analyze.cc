// amcgen analyze FILE [--json]
// FILE is a system file (A, B, C, D[, K]) or a design spec; for a spec the analysed system is the
// inner closed loop of eq. (15), (A_bc, B_bc, C_b), and the disk margins are those of the inner
// loop u_b = -K eta_b at the plant input.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <iostream>

#include "amcgen/model/json_eigen.h"
#include "amcgen/model/spec.h"
#include "amcgen/model/system_file.h"
#include "amcgen/synthesis/analysis.h"
#include "amcgen/synthesis/inner_loop.h"
#include "commands.h"

namespace amcgen::cli {
namespace {

bool is_spec_file(const std::string& path) {
  try {
    const YAML::Node root = YAML::LoadFile(path);
    return root.IsMap() && root["hover_model"];
  } catch (const std::exception&) {
    return false;  // the system-file loader reports the error with its line
  }
}

std::string num(const nlohmann::json& j, const char* fmtstr = "{:.6g}") {
  return j.is_number() ? fmt::format(fmt::runtime(fmtstr), j.get<double>()) : std::string("n/a");
}

void print_text(const std::string& file, const nlohmann::json& r) {
  std::cout << fmt::format("{}: {} states, {} inputs, {} outputs, {}\n", file, r["states"].get<int>(),
                           r["inputs"].get<int>(), r["outputs"].get<int>(),
                           r["stable"].get<bool>() ? "stable" : "UNSTABLE");
  std::cout << fmt::format("  spectral abscissa {}\n", num(r["spectral_abscissa"]));
  if (!r["hinf"].is_null())
    std::cout << fmt::format("  H-infinity norm {} at {} rad/s\n", num(r["hinf"]["value"]),
                             num(r["hinf"]["omega"]));
  if (!r["l1"].is_null())
    std::cout << fmt::format("  L1 norm in [{}, {}]\n", num(r["l1"]["lower"], "{:.9g}"),
                             num(r["l1"]["upper"], "{:.9g}"));
  if (!r["relative_degree"].is_null()) std::cout << "  relative degrees " << r["relative_degree"].dump() << "\n";
  if (!r["minimum_phase"].is_null())
    std::cout << "  " << (r["minimum_phase"].get<bool>() ? "minimum phase" : "NON-minimum phase") << "\n";
  if (r.contains("disk_margin") && !r["disk_margin"].is_null()) {
    const auto& d = r["disk_margin"];
    int i = 0;
    for (const auto& l : d["loop_at_a_time"])
      std::cout << fmt::format("  disk margin loop {}: alpha {}, gain +/-{} dB, phase +/-{} deg\n", i++,
                               num(l["alpha"]), num(l["gain_db"]), num(l["phase_deg"]));
    std::cout << fmt::format("  disk margin multiloop: alpha {}, gain +/-{} dB, phase +/-{} deg\n",
                             num(d["multiloop"]["alpha"]), num(d["multiloop"]["gain_db"]),
                             num(d["multiloop"]["phase_deg"]));
  }
  for (auto it = r.begin(); it != r.end(); ++it)
    if (it.key().size() > 4 && it.key().substr(it.key().size() - 4) == "_why")
      std::cout << "  " << it.key() << ": " << it.value().get<std::string>() << "\n";
}

}  // namespace

Runner add_analyze(CLI::App& app) {
  struct Opts {
    std::string file;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("analyze", "Poles, norms, structure and margins of a system or of a spec's inner loop");
  sub->add_option("FILE", o->file, "system file (A, B, C, D[, K]) or design spec")->required();
  sub->add_flag("--json", o->json, "print the report as JSON");
  return [o]() -> int {
    nlohmann::json report;
    if (is_spec_file(o->file)) {
      const Spec spec = load_spec(o->file);
      const InnerClosedLoop loop = inner_closed_loop(spec);
      report = analyze_system(loop.closed, MarginLoop{loop.plant, loop.K});
      report["source"] = "spec";
      report["inner_loop"] = {{"method", to_string(spec.inner_loop.method)}, {"K", to_json(loop.K)}};
      report["output_names"] = spec.hover_model.outputs;
    } else {
      const SystemFile f = load_system_file(o->file);
      std::optional<MarginLoop> loop;
      if (f.K) loop = MarginLoop{f.sys, *f.K};
      report = analyze_system(f.sys, loop);
      report["source"] = "system";
    }
    report["file"] = o->file;
    if (o->json)
      std::cout << report.dump(2) << "\n";
    else
      print_text(o->file, report);
    return 0;
  };
}

}  // namespace amcgen::cli
