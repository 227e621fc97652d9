// amcgen campaign SPEC --runs N --seed S [--shard k/n] --out DIR [--duration D] [--controller PKG]
// amcgen campaign SPEC --seed S --run I [--duration D] [--controller PKG]
// amcgen campaign-merge DIR [--out DIR2]
// The robustness campaign (issue 12 item 6): N runs, run i flying the plant perturbed by draw_sample(S, i)
// (amcgen/sim/campaign_sample.h) through the hover and contact legs (campaign_run.h) with the reference
// controllers and, with --controller, a generated package's host build, judged by campaign_verdict.h.
// --shard k/n flies only shard k's runs into DIR/shard-k-of-n.jsonl; without it the one shard 1/1 is flown
// and merged at once. campaign-merge joins DIR's shards into DIR/campaign.json, campaign.md and the plot.
// --run I flies run I alone and prints its JSON line (the line the shard file holds).
// Exit status: 0 done (whatever the pass rates: a campaign measures them), 1 the controller cannot be
// built from the spec, 2 bad input (bad options, a package of another spec, shards that do not make one
// campaign: nothing written).
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>

#include "amcgen/ident/hover_model_yaml.h"
#include "amcgen/model/error.h"
#include "amcgen/model/file_io.h"
#include "amcgen/model/spec.h"
#include "amcgen/sim/campaign_run.h"
#include "campaign_report.h"
#include "codegen/design_data.h"
#include "codegen/loaded_controller.h"
#include "codegen/package.h"
#include "codegen/sha256.h"
#include "commands.h"

namespace amcgen::cli {
namespace {
namespace campaign_cli {  // named: the command files share unity sources

struct CampaignOpts {
  std::string spec, shard, out, controller;
  std::uint64_t runs = 0, seed = 0, run = 0;
  double duration = 10.0;
  CLI::Option* run_opt = nullptr;
};

[[noreturn]] void refuse(const std::string& option, const std::string& why) {
  throw InputError("<command line>", 0, option, why);
}

std::pair<int, int> parse_shard(const std::string& s) {
  if (s.empty()) return {1, 1};
  std::smatch m;
  if (!std::regex_match(s, m, std::regex(R"(([0-9]{1,9})/([0-9]{1,9}))")))
    refuse("--shard", fmt::format("'{}' is not k/n", s));
  const int k = std::stoi(m[1].str()), n = std::stoi(m[2].str());
  if (!(k >= 1 && k <= n)) refuse("--shard", fmt::format("'{}': need 1 <= k <= n", s));
  return {k, n};
}

// A loaded controller lent to one leg, reset to its initial state first.
class LentController : public PeriodController {
 public:
  explicit LentController(codegen::LoadedController& c) : c_(c) { c_.reset(); }
  ControlOutput step(const Sensors& s, const PeriodReference& r) override { return c_.step(s, r); }
  Diagnostics diagnostics() const override { return c_.diagnostics(); }

 private:
  codegen::LoadedController& c_;
};

// --controller PKG: generated from this very spec (design.json keeps its text), flown through its host build,
// loaded once per arm mode and reset for each leg.
CampaignController generated_controller(const CampaignOpts& o, const Spec& spec) {
  namespace fs = std::filesystem;
  const fs::path design = fs::path(o.controller) / "design.json";
  if (!fs::is_regular_file(design))
    refuse("--controller", o.controller + " is not a generated package (no design.json): run amcgen generate");
  if (codegen::read_design(design.string()).spec_text != self_contained_spec_text(spec))
    refuse("--controller", o.controller + " was generated from another spec than " + o.spec);
  std::shared_ptr<codegen::LoadedController> pid, impedance;
  try {
    pid = std::make_shared<codegen::LoadedController>(o.controller, true, false);
    impedance = std::make_shared<codegen::LoadedController>(o.controller, true, true);
  } catch (const std::runtime_error& e) {
    refuse("--controller", e.what());
  }
  return {"generated", [pid, impedance](bool imp) -> std::unique_ptr<PeriodController> {
            return std::make_unique<LentController>(imp ? *impedance : *pid);
          }};
}

nlohmann::json header(const CampaignOpts& o, const Spec& spec, const std::vector<CampaignLeg>& legs,
                      const std::vector<CampaignController>& ctrls, const CampaignCriteria& c) {
  const CampaignRanges r;
  nlohmann::json leg_names = nlohmann::json::array(), names = nlohmann::json::array();
  for (const auto& l : legs) leg_names.push_back(l.name);
  for (const auto& x : ctrls) names.push_back(x.name);
  const std::string pkg_design =
      o.controller.empty() ? "" : (std::filesystem::path(o.controller) / "design.json").string();
  return {
      {"amcgen", AMCGEN_VERSION},
      {"spec", o.spec},
      {"spec_sha256", codegen::sha256_hex(self_contained_spec_text(spec))},
      {"seed", o.seed},
      {"runs", o.runs},
      {"duration_s", o.duration},
      {"legs", leg_names},
      {"controllers", names},
      {"package", o.controller},
      {"package_design_sha256", pkg_design.empty() ? "" : codegen::sha256_hex(read_file_bytes(pkg_design))},
      {"vehicle", "adaptive"},
      {"arm", {{"hover", "pid"}, {"contact", "impedance"}}},
      {"ranges",
       {{"payload_kg", {0.0, r.payload_max_kg}},
        {"link_mass_factor", {1.0 - r.link_mass_rel, 1.0 + r.link_mass_rel}},
        {"hover_factor", {1.0 - r.hover_rel, 1.0 + r.hover_rel}},
        {"input_delay_s", {0.0, r.delay_max_s}},
        {"noise_scale", {0.0, r.noise_scale_max}},
        {"k_wall_N_m_log_uniform", {r.k_wall_lo, r.k_wall_hi}},
        {"joint_amplitude", {r.joint_amplitude_lo, r.joint_amplitude_hi}}}},
      {"criteria",
       {{"hover_settle_s", c.hover_settle_s},
        {"hover_position_max_m", c.hover_position_max_m},
        {"hover_attitude_max_deg", c.hover_attitude_max_deg},
        {"contact_position_max_m", c.contact_position_max_m},
        {"contact_attitude_max_deg", c.contact_attitude_max_deg},
        {"contact_kept_min", c.contact_kept_min},
        {"F_max_N", c.F_max_N}}}};
}

void print_summary(const CampaignData& d, const std::string& dir, const std::string& warning) {
  const nlohmann::json s = campaign_summary(d, 1);
  for (const auto& [name, c] : s.items()) {
    std::cout << fmt::format("{}: {} / {} runs passed ({:.1f} %)", name, c["passed"].get<long>(), c["runs"].get<long>(),
                             100.0 * c["pass_rate"].get<double>());
    if (!c["worst"].empty() && !c["worst"][0]["pass"].get<bool>())
      std::cout << fmt::format("; worst run {}: {}", c["worst"][0]["run"].dump(),
                               c["worst"][0]["replay"].get<std::string>());
    std::cout << "\n";
  }
  std::cout << "  wrote " << (std::filesystem::path(dir) / "campaign.json").string() << ", campaign.md\n";
  if (!warning.empty()) std::cout << "  warning: " << warning << "\n";
}

int run_campaign(CampaignOpts& o) {
  const bool replay = o.run_opt->count() > 0;
  if (!replay && o.out.empty()) refuse("--out", "required (the folder of the shard files and the report)");
  if (!replay && o.runs == 0) refuse("--runs", "required, at least 1");
  const auto [k, n] = parse_shard(o.shard);
  const Spec spec = load_spec(o.spec);
  const std::vector<CampaignLeg> legs = campaign_legs(spec, o.duration);
  std::vector<CampaignController> ctrls;
  try {
    ctrls.push_back(reference_controller(spec));
  } catch (const std::domain_error& e) {
    std::cerr << "amcgen campaign: " << e.what() << "\n";
    return 1;
  }
  if (!o.controller.empty()) ctrls.push_back(generated_controller(o, spec));
  const CampaignCriteria criteria = campaign_criteria(spec);
  if (replay) {
    std::cout << fly_run(spec, legs, ctrls, draw_sample(o.seed, o.run, spec), criteria).dump() << "\n";
    return 0;
  }
  const nlohmann::json h = header(o, spec, legs, ctrls, criteria);
  nlohmann::json shard_h = h;
  shard_h["shard"] = {{"k", k}, {"n", n}};
  std::string text = nlohmann::json{{"campaign", shard_h}}.dump() + "\n";
  const auto [first, last] = shard_runs(o.runs, k, n);
  const auto t0 = std::chrono::steady_clock::now();
  for (std::uint64_t i = first; i < last; ++i)
    text += fly_run(spec, legs, ctrls, draw_sample(o.seed, i, spec), criteria).dump() + "\n";
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::filesystem::create_directories(o.out);
  const std::string file = (std::filesystem::path(o.out) / shard_file_name(k, n)).string();
  write_file_atomic(file, text);
  std::cerr << fmt::format("amcgen campaign: shard {}/{}: runs {} .. {} ({}) in {:.2f} s, {:.3f} runs/s\n", k, n, first,
                           last == 0 ? 0 : last - 1, last - first, wall,
                           wall > 0 ? static_cast<double>(last - first) / wall : 0.0);
  std::cout << "  wrote " << file << "\n";
  if (!o.shard.empty()) return 0;
  const CampaignData d = merge_shards(o.out);
  print_summary(d, o.out, write_campaign(d, o.out));
  return 0;
}

}  // namespace campaign_cli
}  // namespace

Runner add_campaign(CLI::App& app) {
  auto o = std::make_shared<campaign_cli::CampaignOpts>();
  auto* sub =
      app.add_subcommand("campaign", "Monte-Carlo robustness campaign of the controllers over a perturbed plant");
  sub->add_option("SPEC", o->spec, "design spec (the controllers are designed on it, the plant perturbed)")->required();
  sub->add_option("--runs", o->runs, "number of runs N (run indices 0 .. N-1)");
  sub->add_option("--seed", o->seed, "campaign seed S: run i draws its perturbation from (S, i) alone")->required();
  auto* shard = sub->add_option("--shard", o->shard, "k/n: fly only the k-th of n shards into DIR/shard-k-of-n.jsonl");
  sub->add_option("--out", o->out, "output folder DIR");
  sub->add_option("--duration", o->duration, "simulated time of each leg at most, s (hover-random, contact)")
      ->capture_default_str();
  sub->add_option(
      "--controller", o->controller,
      "a generated package (amcgen generate; amcgen build --for host): fly its host build beside the reference");
  o->run_opt = sub->add_option("--run", o->run, "fly run I alone and print its JSON line (replay)")->excludes(shard);
  return [o]() -> int { return campaign_cli::run_campaign(*o); };
}

Runner add_campaign_merge(CLI::App& app) {
  auto dir = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  auto* sub = app.add_subcommand("campaign-merge", "Join a campaign's shards into DIR/campaign.json and campaign.md");
  sub->add_option("DIR", *dir, "the folder of the shard-k-of-n.jsonl files")->required();
  sub->add_option("--out", *out, "report folder (default DIR)");
  return [dir, out]() -> int {
    const CampaignData d = merge_shards(*dir);
    const std::string to = out->empty() ? *dir : *out;
    campaign_cli::print_summary(d, to, write_campaign(d, to));
    return 0;
  };
}

}  // namespace amcgen::cli
