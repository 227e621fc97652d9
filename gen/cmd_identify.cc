// amcgen identify SPEC --log FILE [--log FILE ...] --out DIR [--omega-min W] [--omega-max W] [--json]
// Re-identifies the spec's hover model (paper eq. (5), Sec. 2.2) from closed-loop frequency sweeps
// (design/scenarios/sweep.yaml; amcgen/ident/): frequency responses of every state to every measured
// input by composite Welch windows, the structured fit of the spec's model to them, the parameters'
// Cramer-Rao bounds and a time-domain check. A log is the simulator's CSV, the flight application's
// binary log (AMCLOG1) or its CSV (amcgen log2csv). With two or more logs the last is held out for the time-
// domain check; with one, the check runs on the fitted log (and says so). Writes DIR/hover_model.yaml
// (the spec's hover_model section with the identified A, B: `amcgen regenerate SPEC --hover-model
// DIR/hover_model.yaml --previous PKG`), DIR/identify.json and DIR/identify.md with Bode plots.
// Exit status: 0 identified (files written), 2 bad input: a bad log, with its file and the reason.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "amcgen/ident/bode_plots.h"
#include "amcgen/ident/hover_fit.h"
#include "amcgen/ident/hover_model_yaml.h"
#include "amcgen/ident/ident_log.h"
#include "amcgen/ident/spectra.h"
#include "amcgen/ident/time_check.h"
#include "amcgen/model/error.h"
#include "amcgen/model/file_io.h"
#include "amcgen/model/json_eigen.h"
#include "amcgen/model/spec.h"
#include "amcgen/model/yaml_read.h"
#include "codegen/flight_log.h"
#include "commands.h"

namespace amcgen::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// An input is excited when its RMS about the mean reaches 0.1 % of full deflection, half a step of a
// 1000-step PWM output: below it the input cannot have moved the vehicle. (In closed loop the
// controller's reply to sensor noise alone reaches 0.6-1.3 % on scenario 1's noise, and is an excitation
// as good as a sweep where it is coherent; the coherence check refuses inputs that explain nothing.)
constexpr double kMinInputRms = 1e-3;
// A log must hold the longest window (kLongestWindowPeriods periods of the lowest frequency) twice over:
// three windows at half overlap.
constexpr double kMinPeriods = 2.0 * kLongestWindowPeriods;

struct IdentifyOpts {
  std::string spec, out;
  std::vector<std::string> logs;
  double omega_min = 0.1, omega_max = 15.0;
  bool json = false;
};

struct Identification {
  std::vector<IdentLog> fitted;
  IdentLog check_log;
  bool independent = false;
  FrequencyResponse fr;
  HoverFit fit;
  TimeCheck check;
  FitOptions fit_opts;
};

// A log: the flight application's binary log (AMCLOG1, read as amcgen log2csv reads it; a partial last
// record is dropped) or a CSV, the simulator's or log2csv's.
IdentLog read_log(const std::string& file, const HoverModel& h) {
  if (!codegen::is_flight_log(file)) return read_ident_log(file, h);
  const codegen::FlightLogTable f = codegen::read_flight_log(file);
  LogTable t;
  t.names = f.columns;
  t.cols.assign(f.columns.size(), {});
  for (const std::vector<double>& row : f.rows)
    for (std::size_t c = 0; c < row.size(); ++c) t.cols[c].push_back(row[c]);
  return ident_log_from_table(file, t, h);
}

Identification identify(const IdentifyOpts& o, const HoverModel& h) {
  Identification r;
  for (const std::string& f : o.logs) r.fitted.push_back(read_log(f, h));
  r.independent = r.fitted.size() >= 2;
  r.check_log = r.fitted.back();
  if (r.independent) r.fitted.pop_back();
  for (const IdentLog& l : r.fitted) check_duration(l, o.omega_min, kMinPeriods);
  check_excitation(r.fitted, h, kMinInputRms);
  SpectralOptions so;
  so.omega_min = o.omega_min;
  so.omega_max = o.omega_max;
  r.fr = estimate_frequency_response(r.fitted, so);
  std::string files;
  for (const IdentLog& l : r.fitted) files += (files.empty() ? "" : ", ") + l.file;
  r.fit = fit_hover_model(h, r.fr, r.fit_opts, files);
  r.check = time_domain_check(r.fit.A, r.fit.B, r.check_log);
  return r;
}

json identify_json(const IdentifyOpts& o, const HoverModel& h, const Identification& r) {
  json j = {{"spec", o.spec},        {"states", h.states},     {"inputs", h.inputs},    {"A", to_json(r.fit.A)},
            {"B", to_json(r.fit.B)}, {"A_spec", to_json(h.A)}, {"B_spec", to_json(h.B)}};
  for (const IdentLog& l : r.fitted) j["logs"].push_back(l.file);
  j["spectra"] = {{"omega_min", o.omega_min},       {"omega_max", o.omega_max}, {"points", r.fr.omega.size()},
                  {"windows_s", r.fr.windows_s},    {"sampling_s", r.fr.dt},    {"decimation", r.fr.decimation},
                  {"disturbance_mu_m", r.fr.has_mu}};
  j["cost"] = {{"average", r.fit.cost},
               {"average_start", r.fit.cost_start},
               {"evaluations", r.fit.evaluations},
               {"stop", r.fit.stop},
               {"coherence_min", r.fit_opts.coherence_min},
               {"min_points", r.fit_opts.min_points},
               {"max_channel_cost", r.fit_opts.max_channel_cost}};
  for (const ChannelFit& c : r.fit.channels)
    j["channels"].push_back({{"state", h.states[static_cast<std::size_t>(c.state)]},
                             {"input", h.inputs[static_cast<std::size_t>(c.input)]},
                             {"cost", c.cost},
                             {"cost_start", c.cost_start},
                             {"mean_coherence", c.mean_coherence},
                             {"omega_range_rad_s", {c.omega_lo, c.omega_hi}},
                             {"points", c.points.size()}});
  for (const ChannelFit& c : r.fit.excluded)
    j["excluded_channels"].push_back({{"state", h.states[static_cast<std::size_t>(c.state)]},
                                      {"input", h.inputs[static_cast<std::size_t>(c.input)]},
                                      {"cost", c.cost},
                                      {"mean_coherence", c.mean_coherence},
                                      {"omega_range_rad_s", {c.omega_lo, c.omega_hi}}});
  if (r.fit.excluded.empty()) j["excluded_channels"] = json::array();
  // Every pair's coherence: its largest and mean over the grid (what decides which pairs are fitted).
  for (std::size_t i = 0; i < h.states.size(); ++i)
    for (std::size_t k = 0; k < h.inputs.size(); ++k) {
      double top = 0.0, mean = 0.0;
      for (const Eigen::MatrixXd& g : r.fr.coherence) {
        top = std::max(top, g(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)));
        mean +=
            g(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) / static_cast<double>(r.fr.coherence.size());
      }
      j["coherence"][h.states[i]][h.inputs[k]] = {{"max", top}, {"mean", mean}};
    }
  for (const FitParameter& p : r.fit.parameters)
    j["parameters"].push_back({{"name", p.name},
                               {"spec", p.start},
                               {"identified", p.value},
                               {"relative_difference", (p.value - p.start) / std::abs(p.start)},
                               {"cr_bound", p.cr_bound},
                               {"cr_percent", to_json_number(p.cr_percent)},
                               {"insensitivity_percent", to_json_number(p.insensitivity_percent)},
                               {"insensitive", p.insensitive},
                               {"correlated", p.correlated},
                               {"max_correlation", p.max_correlation},
                               {"most_correlated_with", p.most_correlated}});
  json theil = json::object();
  for (std::size_t i = 0; i < h.states.size(); ++i) theil[h.states[i]] = r.check.theil[i];
  j["validation"] = {{"log", r.check.file},
                     {"independent", r.independent},
                     {"segment_s", r.check.segment_s},
                     {"samples", r.check.samples},
                     {"theil", theil},
                     {"theil_mean", r.check.theil_mean}};
  return j;
}

std::string identify_md(const json& j, const std::string& plots) {
  std::string windows;
  for (const auto& w : j["spectra"]["windows_s"])
    windows += fmt::format("{}{:.3g}", windows.empty() ? "" : ", ", w.get<double>());
  std::string s = fmt::format(
      "# amcgen identify: {}\n\nLogs fitted: {}. Frequency responses at {} frequencies "
      "{:.4g}-{:.4g} rad/s from windows of {} s{}. Average cost J_ave {:.4g} (from {:.4g} "
      "for the spec's model; Tischler: <= 100 good), {} evaluations (stop: {}).\n\n",
      j["spec"].get<std::string>(), j["logs"].dump(), j["spectra"]["points"].get<long>(),
      j["spectra"]["omega_min"].get<double>(), j["spectra"]["omega_max"].get<double>(), windows,
      j["spectra"]["disturbance_mu_m"].get<bool>() ? ", with the logged mu_m as a measured disturbance" : "",
      j["cost"]["average"].get<double>(), j["cost"]["average_start"].get<double>(),
      j["cost"]["evaluations"].get<long>(), j["cost"]["stop"].get<std::string>());
  s += fmt::format(
      "## Channels\n\nThe state-input pairs with partial coherence >= {:g} at {} frequencies or more.\n\n"
      "| state | input | cost | cost (spec model) | mean coherence | range (rad/s) |\n|---|---|---:|---:|---:|---|\n",
      j["cost"]["coherence_min"].get<double>(), j["cost"]["min_points"].get<int>());
  for (const auto& c : j["channels"])
    s += fmt::format("| {} | {} | {:.3g} | {:.3g} | {:.3f} | {:.3g}-{:.3g} |\n", c["state"].get<std::string>(),
                     c["input"].get<std::string>(), c["cost"].get<double>(), c["cost_start"].get<double>(),
                     c["mean_coherence"].get<double>(), c["omega_range_rad_s"][0].get<double>(),
                     c["omega_range_rad_s"][1].get<double>());
  for (const auto& c : j["excluded_channels"])
    s += fmt::format("| {} | {} | excluded: {:.3g} > {:g} | | {:.3f} | {:.3g}-{:.3g} |\n",
                     c["state"].get<std::string>(), c["input"].get<std::string>(), c["cost"].get<double>(),
                     j["cost"]["max_channel_cost"].get<double>(), c["mean_coherence"].get<double>(),
                     c["omega_range_rad_s"][0].get<double>(), c["omega_range_rad_s"][1].get<double>());
  s += "\n## Parameters\n\n| parameter | spec | identified | difference | CR bound | CR % | insensitivity % | flag |\n"
       "|---|---:|---:|---:|---:|---:|---:|---|\n";
  for (const auto& p : j["parameters"]) {
    const std::string flag =
        p["insensitive"].get<bool>() ? "insensitive"
        : p["correlated"].get<bool>()
            ? fmt::format("correlated ({} with {})", fmt::format("{:.2f}", p["max_correlation"].get<double>()),
                          p["most_correlated_with"].get<std::string>())
            : "";
    auto num = [](const json& v) {
      return v.is_number() ? fmt::format("{:.3g}", v.get<double>()) : std::string("inf");
    };
    s += fmt::format("| {} | {:.5g} | {:.5g} | {:+.2f} % | {:.3g} | {} | {} | {} |\n", p["name"].get<std::string>(),
                     p["spec"].get<double>(), p["identified"].get<double>(),
                     100.0 * p["relative_difference"].get<double>(), p["cr_bound"].get<double>(), num(p["cr_percent"]),
                     num(p["insensitivity_percent"]), flag);
  }
  const json& v = j["validation"];
  s += fmt::format(
      "\n## Time-domain check\n\n{} ({}), predicted from the logged state every {:.3g} s. Theil's inequality "
      "coefficient (0 perfect; Tischler: <= 0.25-0.3 good): mean {:.3f}.\n\n| state | TIC |\n|---|---:|\n",
      v["log"].get<std::string>(),
      v["independent"].get<bool>() ? "not fitted on" : "the fitted log: no held-out log given",
      v["segment_s"].get<double>(), v["theil_mean"].get<double>());
  for (const auto& [k, x] : v["theil"].items()) s += fmt::format("| {} | {:.3f} |\n", k, x.get<double>());
  return s + "\n" + plots;
}

int run_identify(const IdentifyOpts& o) {
  if (!(o.omega_min > 0.0 && o.omega_max > o.omega_min && std::isfinite(o.omega_max)))
    throw InputError("<command line>", 0, "--omega-min", "need 0 < --omega-min < --omega-max");
  const Spec spec = load_spec(o.spec);
  const HoverModel& h = spec.hover_model;
  const Identification r = identify(o, h);
  fs::create_directories(o.out);
  std::vector<std::string> warnings;
  const std::string plots = write_bode_plots(h, r.fit, r.fr, r.fit_opts.coherence_min, o.out, &warnings);
  json j = identify_json(o, h, r);
  j["warnings"] = warnings;
  const YamlField section = yaml_get(yaml_load_file(o.spec), "hover_model");
  write_file_atomic(
      (fs::path(o.out) / "hover_model.yaml").string(),
      hover_model_yaml(h, r.fit.A, r.fit.B, section,
                       fmt::format("identified by amcgen identify from {} (identify.json)", j["logs"].dump())));
  write_file_atomic((fs::path(o.out) / "identify.json").string(), j.dump(2) + "\n");
  write_file_atomic((fs::path(o.out) / "identify.md").string(), identify_md(j, plots));
  for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
  if (o.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << fmt::format("{}: {} pairs fitted, J_ave {:.4g} (spec's model {:.4g}), Theil mean {:.3f} on {}\n",
                             o.spec, r.fit.channels.size(), r.fit.cost, r.fit.cost_start, r.check.theil_mean,
                             r.check.file);
    std::cout << fmt::format("wrote {0}/hover_model.yaml, {0}/identify.json, {0}/identify.md\n", o.out);
  }
  return 0;
}

}  // namespace

Runner add_identify(CLI::App& app) {
  auto o = std::make_shared<IdentifyOpts>();
  auto* sub = app.add_subcommand("identify", "Re-identify the spec's hover model (eq. (5)) from frequency-sweep logs");
  sub->add_option("SPEC", o->spec, "design spec: its hover model gives the structure and the start")->required();
  sub->add_option("--log", o->logs,
                  "a log: the simulator's CSV, a flight log (amc_flight --log) or its CSV (amcgen log2csv); repeat for "
                  "several, the last of two "
                  "or more is held out for the time-domain check")
      ->required();
  sub->add_option("--out", o->out, "output folder")->required();
  sub->add_option("--omega-min", o->omega_min, "lowest frequency, rad/s")->capture_default_str();
  sub->add_option("--omega-max", o->omega_max, "highest frequency, rad/s")->capture_default_str();
  sub->add_flag("--json", o->json, "print identify.json");
  return [o]() -> int { return run_identify(*o); };
}

}  // namespace amcgen::cli
