#include "campaign_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>

#include "amcgen/model/error.h"
#include "amcgen/model/file_io.h"
#include "amcgen/model/process.h"
#include "amcgen/sim/campaign_sample.h"

namespace amcgen::cli {
namespace {

namespace fs = std::filesystem;

// The score of a run's controller for ordering: a diverged leg (null) is the worst.
double score_of(const nlohmann::json& c) {
  return c.at("score").is_null() ? std::numeric_limits<double>::infinity() : c.at("score").get<double>();
}

struct Shard {
  fs::path file;
  int k = 0, n = 0;
  nlohmann::json header;
  std::vector<std::pair<int, nlohmann::json>> runs;  // line number, run
};

Shard read_shard(const fs::path& file) {
  Shard s;
  s.file = file;
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), 0, "shard", "cannot be read");
  std::string line;
  for (int no = 1; std::getline(in, line); ++no) {
    if (line.empty()) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::parse_error& e) {
      throw InputError(file.string(), no, "line", fmt::format("not JSON: {}", e.what()));
    }
    if (no == 1) {
      if (!j.is_object() || !j.contains("campaign") || !j["campaign"].contains("shard"))
        throw InputError(file.string(), 1, "campaign", "the first line is not a campaign header");
      s.header = j["campaign"];
      s.k = s.header["shard"].at("k").get<int>();
      s.n = s.header["shard"].at("n").get<int>();
      s.header.erase("shard");
    } else {
      if (!j.is_object() || !j.contains("run") || !j.contains("seed"))
        throw InputError(file.string(), no, "run", "not a campaign run");
      s.runs.emplace_back(no, j);
    }
  }
  if (s.header.is_null()) throw InputError(file.string(), 0, "campaign", "empty shard file (no header)");
  return s;
}

void check_shard_runs(const Shard& s, std::vector<int>& seen) {
  const std::uint64_t runs = s.header.at("runs").get<std::uint64_t>(), seed = s.header.at("seed").get<std::uint64_t>();
  const auto [first, last] = shard_runs(runs, s.k, s.n);
  for (const auto& [no, r] : s.runs) {
    const std::uint64_t i = r.at("run").get<std::uint64_t>();
    if (r.at("seed").get<std::uint64_t>() != seed)
      throw InputError(s.file.string(), no, "seed",
                       fmt::format("run {} has seed {}, the campaign {}", i, r["seed"].dump(), seed));
    if (i < first || i >= last)
      throw InputError(s.file.string(), no, "run",
                       fmt::format("run {} is not one of shard {}/{} (runs {} .. {})", i, s.k, s.n, first, last - 1));
    if (seen[i]++ > 0) throw InputError(s.file.string(), no, "run", fmt::format("run {} appears twice", i));
  }
}

std::string failed_list(const nlohmann::json& legs) {
  std::string s;
  for (const auto& [leg, v] : legs.items())
    for (const auto& f : v.at("failed")) s += (s.empty() ? "" : ", ") + leg + ":" + f.get<std::string>();
  return s.empty() ? "-" : s;
}

std::string score_text(const nlohmann::json& score) {
  return score.is_null() ? "diverged" : fmt::format("{:.3f}", score.get<double>());
}

}  // namespace

std::string shard_file_name(int k, int n) { return fmt::format("shard-{}-of-{}.jsonl", k, n); }

CampaignData merge_shards(const std::string& dir) {
  const std::regex name(R"(shard-([0-9]+)-of-([0-9]+)\.jsonl)");
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (std::regex_match(e.path().filename().string(), name)) files.push_back(e.path());
  if (ec) throw InputError(dir, 0, "DIR", ec.message());
  if (files.empty())
    throw InputError(dir, 0, "DIR", "no shard-K-of-N.jsonl files: run `amcgen campaign ... --out DIR` first");
  std::sort(files.begin(), files.end());
  std::vector<Shard> shards;
  for (const auto& f : files) shards.push_back(read_shard(f));
  const Shard& s0 = shards.front();
  std::vector<int> k_seen(static_cast<std::size_t>(std::max(s0.n, 0)) + 1, 0);
  for (const Shard& s : shards) {
    if (s.header != s0.header)
      throw InputError(s.file.string(), 1, "campaign",
                       fmt::format("another campaign than {} (headers differ)", s0.file.string()));
    if (s.n != s0.n || s.k < 1 || s.k > s.n)
      throw InputError(s.file.string(), 1, "campaign.shard",
                       fmt::format("shard {}/{} of a campaign in {} shards", s.k, s.n, s0.n));
    if (s.file.filename() != shard_file_name(s.k, s.n))
      throw InputError(s.file.string(), 1, "campaign.shard", fmt::format("holds shard {}/{}", s.k, s.n));
    ++k_seen[static_cast<std::size_t>(s.k)];
  }
  for (int k = 1; k <= s0.n; ++k)
    if (k_seen[static_cast<std::size_t>(k)] == 0)
      throw InputError(dir, 0, "shard",
                       fmt::format("shard {} of {} is missing ({})", k, s0.n, shard_file_name(k, s0.n)));
  const std::uint64_t runs = s0.header.at("runs").get<std::uint64_t>();
  std::vector<int> seen(runs, 0);
  CampaignData d;
  d.header = s0.header;
  d.runs.resize(runs);
  for (const Shard& s : shards) {
    check_shard_runs(s, seen);
    for (const auto& [no, r] : s.runs) d.runs[r["run"].get<std::uint64_t>()] = r;
  }
  for (std::uint64_t i = 0; i < runs; ++i)
    if (seen[i] == 0)
      throw InputError(dir, 0, "run", fmt::format("run {} is in no shard (a shard did not finish?)", i));
  return d;
}

std::string replay_command(const nlohmann::json& header, std::uint64_t run) {
  std::string cmd =
      fmt::format("amcgen campaign {} --seed {} --run {} --duration {}", header.at("spec").get<std::string>(),
                  header.at("seed").get<std::uint64_t>(), run, header.at("duration_s").get<double>());
  const std::string pkg = header.at("package").get<std::string>();
  if (!pkg.empty()) cmd += " --controller " + pkg;
  return cmd;
}

nlohmann::json campaign_summary(const CampaignData& d, int worst) {
  nlohmann::json summary = nlohmann::json::object();
  const double runs = static_cast<double>(d.runs.size());
  for (const auto& name_j : d.header.at("controllers")) {
    const std::string name = name_j.get<std::string>();
    long passed = 0;
    std::map<std::string, long> leg_passed;
    std::map<std::string, std::map<std::string, long>> leg_failed;
    for (const auto& r : d.runs) {
      const nlohmann::json& c = r.at("controllers").at(name);
      passed += c.at("pass").get<bool>() ? 1 : 0;
      for (const auto& [leg, v] : c.at("legs").items()) {
        leg_passed[leg] += v.at("pass").get<bool>() ? 1 : 0;
        for (const auto& f : v.at("failed")) ++leg_failed[leg][f.get<std::string>()];
      }
    }
    nlohmann::json legs = nlohmann::json::object();
    for (const auto& leg_j : d.header.at("legs")) {
      const std::string leg = leg_j.get<std::string>();
      legs[leg] = {{"passed", leg_passed[leg]},
                   {"pass_rate", runs > 0 ? leg_passed[leg] / runs : 0.0},
                   {"failed", leg_failed[leg]}};
    }
    std::vector<const nlohmann::json*> order;
    for (const auto& r : d.runs) order.push_back(&r);
    std::stable_sort(order.begin(), order.end(), [&](const nlohmann::json* a, const nlohmann::json* b) {
      return score_of(a->at("controllers").at(name)) > score_of(b->at("controllers").at(name));
    });
    nlohmann::json worst_runs = nlohmann::json::array();
    for (std::size_t i = 0; i < order.size() && i < static_cast<std::size_t>(worst); ++i) {
      const nlohmann::json& r = *order[i];
      const nlohmann::json& c = r.at("controllers").at(name);
      nlohmann::json failed = nlohmann::json::object();
      for (const auto& [leg, v] : c.at("legs").items()) failed[leg] = v.at("failed");
      worst_runs.push_back({{"run", r.at("run")},
                            {"seed", r.at("seed")},
                            {"score", c.at("score")},
                            {"pass", c.at("pass")},
                            {"failed", failed},
                            {"sample", r.at("sample")},
                            {"replay", replay_command(d.header, r.at("run").get<std::uint64_t>())}});
    }
    summary[name] = {{"runs", d.runs.size()},
                     {"passed", passed},
                     {"pass_rate", runs > 0 ? passed / runs : 0.0},
                     {"legs", legs},
                     {"worst", worst_runs}};
  }
  return summary;
}

namespace {

// campaign_runs.dat: one line per run, the sampled parameters and each controller's score (capped at 3 for
// the plot; a diverged run at the cap).
void write_plot_data(const CampaignData& d, const fs::path& file) {
  std::string s = "# run payload_kg delay_ms k_wall_N_m joint_amplitude noise_scale link1_mass_factor";
  for (const auto& c : d.header.at("controllers")) s += " score_" + c.get<std::string>();
  s += "\n";
  for (const auto& r : d.runs) {
    const nlohmann::json& p = r.at("sample");
    s += fmt::format("{} {:.6g} {:.6g} {:.6g} {:.6g} {:.6g} {:.6g}", r.at("run").get<std::uint64_t>(),
                     p.at("payload_kg").get<double>(), 1e3 * p.at("input_delay_s").get<double>(),
                     p.at("k_wall_N_m").get<double>(), p.at("joint_amplitude").get<double>(),
                     p.at("noise_scale").get<double>(), p.at("link_mass_factor").at(0).get<double>());
    for (const auto& c : d.header.at("controllers"))
      s += fmt::format(" {:.6g}", std::min(3.0, score_of(r.at("controllers").at(c.get<std::string>()))));
    s += "\n";
  }
  write_file_atomic(file.string(), s);
}

std::string plot_script(const CampaignData& d) {
  const auto& ctrls = d.header.at("controllers");
  std::string gp =
      "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n  set terminal pngcairo size 1200,800 font 'Sans,9'\n"
      "} else {\n  set terminal png size 1200,800\n}\n"
      "set output outfile\nset grid\nset key top left horizontal font ',8'\nset yrange [0:3.6]\n"
      "set multiplot layout 2,3 title 'campaign score per run (> 1 fails; capped at 3, a diverged run at 3)'\n";
  const std::vector<std::pair<int, std::string>> panels = {{2, "payload (kg)"},         {3, "input delay (ms)"},
                                                           {4, "wall stiffness (N/m)"}, {5, "joint amplitude"},
                                                           {6, "noise scale"},          {7, "link 1 mass factor"}};
  for (const auto& [col, label] : panels) {
    gp += col == 4 ? "set logscale x\n" : "unset logscale x\n";
    gp += fmt::format("set xlabel '{}'\nplot 1 with lines lc rgb 'black' dt 2 notitle", label);
    for (std::size_t i = 0; i < ctrls.size(); ++i)
      gp += fmt::format(", datadir.'/campaign_runs.dat' using {}:{} with points pt {} lc {} title '{}'", col, 8 + i,
                        i == 0 ? 7 : 6, i + 1, ctrls[i].get<std::string>());
    gp += "\n";
  }
  return gp + "unset multiplot\nset output\n";
}

std::string markdown(const CampaignData& d, const nlohmann::json& summary, const std::string& plot_warning) {
  const nlohmann::json& h = d.header;
  std::string md = fmt::format(
      "# Robustness campaign: {}\n\n{} runs, seed {}, legs {} of at most {} s simulated each "
      "(amcgen {}; spec sha256 {}).\n\n",
      h.at("spec").get<std::string>(), d.runs.size(), h.at("seed").dump(), h.at("legs").dump(),
      h.at("duration_s").dump(), h.at("amcgen").get<std::string>(), h.at("spec_sha256").get<std::string>());
  md +=
      "Each run perturbs the plant (payload, link masses, hover model, input delay, sensor noise, wall stiffness, "
      "joint amplitude; `ranges` in campaign.json) and flies every controller through every leg. A leg passes when "
      "it does not diverge, the platform stays within the position and attitude bounds and, in contact, the end "
      "effector touches the wall, stays on it and never pushes harder than F_max (`criteria`).\n\n";
  md += "| controller | runs passed | pass rate |";
  for (const auto& leg : h.at("legs")) md += " " + leg.get<std::string>() + " |";
  md += "\n| --- | ---: | ---: |";
  for (std::size_t i = 0; i < h.at("legs").size(); ++i) md += " ---: |";
  md += "\n";
  for (const auto& [name, s] : summary.items()) {
    md += fmt::format("| {} | {} / {} | {:.1f} % |", name, s.at("passed").get<long>(), s.at("runs").get<long>(),
                      100.0 * s.at("pass_rate").get<double>());
    for (const auto& leg : h.at("legs")) {
      const nlohmann::json& l = s.at("legs").at(leg.get<std::string>());
      std::string why;
      for (const auto& [crit, n] : l.at("failed").items())
        why += fmt::format("{}{} {}", why.empty() ? "" : ", ", crit, n.dump());
      md += fmt::format(" {:.1f} %{} |", 100.0 * l.at("pass_rate").get<double>(),
                        why.empty() ? "" : " (failed: " + why + ")");
    }
    md += "\n";
  }
  for (const auto& [name, s] : summary.items()) {
    md += fmt::format("\n## Worst runs: {}\n\n| run | score | failed | replay |\n| ---: | ---: | --- | --- |\n", name);
    for (const auto& w : s.at("worst")) {
      nlohmann::json legs = nlohmann::json::object();
      for (const auto& [leg, f] : w.at("failed").items()) legs[leg] = {{"failed", f}};
      md += fmt::format("| {} | {} | {} | `{}` |\n", w.at("run").dump(), score_text(w.at("score")), failed_list(legs),
                        w.at("replay").get<std::string>());
    }
  }
  md += plot_warning.empty() ? "\n![scores](campaign_scores.png)\n" : "\nNo plot: " + plot_warning + "\n";
  return md;
}

}  // namespace

std::string write_campaign(const CampaignData& d, const std::string& dir) {
  const fs::path out(dir);
  fs::create_directories(out);
  const nlohmann::json summary = campaign_summary(d);
  nlohmann::json j = {
      {"campaign", d.header}, {"summary", summary}, {"plots", {"campaign_scores.png"}}, {"runs", d.runs}};
  write_file_atomic((out / "campaign.json").string(), j.dump(2) + "\n");
  write_plot_data(d, out / "campaign_runs.dat");
  write_file_atomic((out / "campaign_scores.gp").string(), plot_script(d));
  const std::string warning = render_gnuplot("gnuplot", (out / "campaign_scores.gp").string(),
                                             (out / "campaign_scores.png").string(), out.string());
  write_file_atomic((out / "campaign.md").string(), markdown(d, summary, warning));
  return warning;
}

}  // namespace amcgen::cli
