// amcgen all [SPEC] [--target navio2] [--numeric N ...] [--out DIR] [--json]
// The main job in one command: design and verify SPEC, generate the package of each numeric type, build
// it for the host and the target, run the equivalence tests on both (the target under its emulator),
// and write DIR/report.md (with the design's plots) and DIR/report.json. Progress goes to stderr, one
// line per step with its time. A design that fails writes its report and no code (exit 1); invalid
// input writes nothing (exit 2). Defaults: the default vehicle, navio2, float32 and fixed32, out/<spec>.
//
// Atomic output (issue 12 item 3): everything is made in a staging folder beside DIR
// (codegen/staged_folder.h) and moved into place whole at the end. A passing run replaces DIR whole. A
// failing run (a design check, a build or an equivalence test) leaves a previous output in DIR untouched,
// byte for byte, and puts its own in DIR/failed/ (removed by the next passing run); with nothing before
// it, it becomes DIR. An interrupted run leaves DIR as it was. DIR must be absent, empty or an earlier
// output of `amcgen all` (report.json): any other folder is refused (exit 2) rather than replaced.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <future>
#include <iostream>
#include <mutex>
#include <vector>
#include <nlohmann/json.hpp>

#include "amcgen/model/error.h"
#include "amcgen/model/spec.h"
#include "codegen/build.h"
#include "codegen/equiv.h"
#include "codegen/generate.h"
#include "codegen/package.h"
#include "codegen/staged_folder.h"
#include "commands.h"
#include "design_run.h"

namespace amcgen::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Progress lines of concurrent jobs, one whole line at a time.
std::mutex progress_mutex;

void progress(const std::string& line) {
  const std::lock_guard<std::mutex> lock(progress_mutex);
  std::cerr << "amcgen all: " << line << "\n";
}

// One job's steps: each one's name and seconds, and its progress lines on stderr.
class Steps {
 public:
  template <class F>
  auto run(const std::string& name, F&& f) {
    progress(name + " ...");
    const auto t0 = std::chrono::steady_clock::now();
    auto result = f();
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    steps_.push_back({{"step", name}, {"seconds", s}});
    progress(fmt::format("{} done in {:.1f} s", name, s));
    return result;
  }
  void append(const Steps& other) {
    for (const auto& st : other.steps_) steps_.push_back(st);
  }
  json to_json() const { return steps_; }
  double total() const {
    double t = 0.0;
    for (const auto& s : steps_) t += s["seconds"].get<double>();
    return t;
  }

 private:
  json steps_ = json::array();
};

// One numeric type: generate, build for the host and the target (concurrently), equivalence on both.
json package_job(Steps& steps, const std::string& dir, const codegen::DesignData& d, const codegen::Target& target,
                 codegen::Numeric n) {
  const std::string numeric = codegen::numeric_name(n);
  json p = {{"numeric", numeric}, {"pass", false}};
  try {
    const codegen::GeneratedPackage pkg =
        steps.run("generate " + numeric, [&] { return codegen::generate_package(d, target, n); });
    codegen::write_generated(dir, pkg);
    const std::string path = dir + "/" + pkg.name;
    p["package"] = pkg.name;  // its folder; the path where the output ends up is set once the run's verdict is known
    p["operations_per_step"] = pkg.program.ops.size();
    p["tolerances"] = json::object();
    for (std::size_t o = 0; o < pkg.program.outputs.size(); ++o)
      p["tolerances"][pkg.program[pkg.program.outputs[o]].name] = pkg.bound.tolerance[o];
    // The host and the target trees are independent (build_package serialises their manifest entries).
    Steps host_steps, target_steps;
    auto build = [&](Steps& st, codegen::BuildFor f, const char* name) {
      return std::async(std::launch::async, [&st, f, name, &numeric, &path] {
        return st.run("build " + numeric + " for " + name, [&] { return codegen::build_package(path, f).measured; });
      });
    };
    auto host = build(host_steps, codegen::BuildFor::host, "host");
    auto target_build = build(target_steps, codegen::BuildFor::target, "target");
    p["build"]["host"] = host.get();
    p["build"]["target"] = target_build.get();
    steps.append(host_steps);
    steps.append(target_steps);
    const codegen::EquivalenceReport r = steps.run("equivalence " + numeric + " (host, armhf under qemu-arm)", [&] {
      return codegen::check_equivalence(path, {codegen::BuildFor::host, codegen::BuildFor::target});
    });
    p["equivalence"] = codegen::to_json(r);
    p["pass"] = r.pass;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    p["error"] = e.what();
    std::cerr << "amcgen all: " << numeric << ": " << e.what() << "\n";
  }
  return p;
}

std::string yes_no(bool b) { return b ? "yes" : "**no**"; }

// report.md: the verdicts, the design's failing checks, each package's figures and the design's plots.
std::string report_md(const json& r, const std::vector<std::string>& plots) {
  std::string s = fmt::format("# amcgen all: {}\n\nSpec `{}`, target {}. Verdict: **{}**.\n\n",
                              r["spec"]["name"].get<std::string>(), r["spec"]["file"].get<std::string>(),
                              r["target"].get<std::string>(), r["pass"].get<bool>() ? "pass" : "fail");
  s += "| step | seconds |\n|---|---:|\n";
  for (const auto& st : r["steps"]) s += fmt::format("| {} | {:.1f} |\n", st["step"].get<std::string>(), st["seconds"].get<double>());
  s += fmt::format("| total (wall clock: the numeric types' packages are made concurrently) | {:.1f} |\n\n",
                   r["total_seconds"].get<double>());
  s += fmt::format("## Design\n\nVerdict: {} (details: [design.md](design.md)).\n\n", r["design"]["pass"].get<bool>() ? "pass" : "fail");
  for (const auto& c : r["design"]["checks"])
    if (!c["holds"].get<bool>())
      s += fmt::format("- FAIL {} ({}): {}\n", c["name"].get<std::string>(), c["channel"].get<std::string>(),
                       c["why"].get<std::string>());
  for (const auto& p : r["packages"]) {
    s += fmt::format("\n## {}\n\n", p["numeric"].get<std::string>());
    if (p.contains("error")) {
      s += fmt::format("Failed: {}\n", p["error"].get<std::string>());
      continue;
    }
    s += fmt::format("Package `{}`, {} operations per step. Equivalence: {}.\n\n", p["package"].get<std::string>(),
                     p["operations_per_step"].get<std::size_t>(), p["pass"].get<bool>() ? "pass" : "**fail**");
    const json& e = p["equivalence"];
    s += "| build | steps | bit-identical to the model | pass |\n|---|---:|---|---|\n";
    for (const auto& b : e["builds"])
      s += fmt::format("| {} | {} | {} | {} |\n", b["build"].get<std::string>(), b["steps"].get<long>(),
                       yes_no(b["bit_identical_to_model"].get<bool>()), yes_no(b["pass"].get<bool>()));
    s += fmt::format("\nHost and armhf bit-identical: {}.\n\n| output | max error (host) | tolerance |\n|---|---:|---:|\n",
                     yes_no(e["host_target_identical"].get<bool>()));
    for (const auto& sig : e["builds"][0]["signals"])
      s += fmt::format("| {} | {:.3e} | {:.3e} |\n", sig["name"].get<std::string>(), sig["max_abs_error"].get<double>(),
                       sig["tolerance"].get<double>());
    s += "\n| closed loop | figure | reference | package |\n|---|---|---:|---:|\n";
    for (const auto& c : e["closed_loop"])
      for (const auto& f : c["figures"])
        s += fmt::format("| {} | {} | {:.6g} | {:.6g} |\n", c["scenario"].get<std::string>(), f["name"].get<std::string>(),
                         f["reference"].get<double>(), f["package"].get<double>());
    const json& t = p["build"]["target"];
    if (t.contains("text")) s += fmt::format("\narmhf: step text {} B", t["text"].get<long>());
    if (t.contains("stack") && t["stack"].contains("amc_step"))
      s += fmt::format(", `amc_step` stack {} B", t["stack"]["amc_step"]["bytes"].get<long>());
    s += ".\n";
  }
  if (!plots.empty()) {
    s += "\n## Plots\n\n";
    for (const auto& p : plots) s += fmt::format("![{}]({})\n\n", fs::path(p).stem().string(), p);
  }
  return s;
}

std::vector<std::string> design_plots(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".png") out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// The state of --out before the run: nothing to keep (absent or empty), or an earlier output of this
// command. Anything else is refused: a passing run replaces the folder whole.
bool previous_output(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return false;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, 0, "--out", "is a file, not a folder");
  if (fs::is_empty(dir, ec)) return false;
  if (!fs::is_regular_file(fs::path(dir) / "report.json", ec))
    throw InputError(dir, 0, "--out",
                     "exists and is not an output of `amcgen all` (no report.json); a run replaces its output folder "
                     "whole: choose a new folder or remove this one");
  return true;
}

}  // namespace

Runner add_all(CLI::App& app) {
  struct Opts {
    std::string spec = "design/specs/ducted_fan_am.yaml", target = "navio2", out;
    std::vector<std::string> numerics = {"float32", "fixed32"};
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand(
      "all", "Design, verify, generate, build for host and target, and prove equivalent: the main job in one command");
  sub->add_option("SPEC", o->spec, "design spec (default: the default vehicle)");
  sub->add_option("--target", o->target, "target (targets/<name>/target.yaml)");
  sub->add_option("--numeric", o->numerics, "numeric types (default: float32 fixed32)")
      ->check(CLI::IsMember({"double", "float32", "fixed32"}));
  sub->add_option("--out", o->out, "output folder (default out/<spec name>)");
  sub->add_flag("--json", o->json, "print report.json on stdout instead of the summary");
  return [o]() -> int {
    const auto t0 = std::chrono::steady_clock::now();
    const codegen::Target target = codegen::load_target(o->target);
    Steps steps;
    const Spec spec = load_spec(o->spec);
    const std::string out = o->out.empty() ? "out/" + fs::path(o->spec).stem().string() : o->out;
    const bool keep_previous = previous_output(out);
    json r = {{"spec", {{"file", o->spec}, {"name", spec.name}}}, {"target", target.name}, {"packages", json::array()}};
    codegen::StagedFolder stage(out);
    const std::string& dir = stage.path();
    const DesignRun d = steps.run("design and verification", [&] { return run_design(spec); });
    for (const auto& w : write_design(d, dir)) std::cerr << "warning: " << w << "\n";
    // design.json's conditions: both halves of the design.
    r["design"] = {{"pass", d.pass}, {"checks", d.json["conditions"]}};
    if (d.pass) {
      const codegen::DesignData data = codegen::read_design(dir + "/design.json");
      // The numeric types' packages are independent (own folder, own build trees, own manifest): one
      // thread each, so that their compilations, the long part, overlap. Reported in the order asked.
      std::vector<Steps> job_steps(o->numerics.size());
      std::vector<std::future<json>> jobs;
      for (std::size_t i = 0; i < o->numerics.size(); ++i)
        jobs.push_back(std::async(std::launch::async, [&, i] {
          return package_job(job_steps[i], dir, data, target, codegen::numeric_from_name(o->numerics[i]));
        }));
      for (std::size_t i = 0; i < jobs.size(); ++i) {
        r["packages"].push_back(jobs[i].get());
        steps.append(job_steps[i]);
      }
    }
    bool pass = d.pass;
    for (const auto& p : r["packages"]) pass = pass && p["pass"].get<bool>();
    // Where the output ends up, which the reports name: DIR, or DIR/failed when a failing run keeps a
    // previous output.
    const std::string published = pass || !keep_previous ? out : out + "/failed";
    if (!d.pass)
      std::cerr << "amcgen all: the design fails its checks (" << published << "/design.md): no code generated\n";
    r["design"]["report"] = published + "/design.md";
    for (auto& p : r["packages"])
      if (p.contains("package")) p["package"] = published + "/" + p["package"].get<std::string>();
    r["pass"] = pass;
    r["output"] = published;
    r["steps"] = steps.to_json();
    r["step_seconds_sum"] = steps.total();
    r["total_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    codegen::write_file_atomically(dir + "/report.json", r.dump(2) + "\n");
    codegen::write_file_atomically(dir + "/report.md", report_md(r, design_plots(dir)));
    stage.commit(published);
    if (!pass && keep_previous)
      std::cerr << "amcgen all: the run fails: " << out << " keeps its previous output; this run's is in " << published
                << "\n";
    if (o->json) {
      std::cout << r.dump(2) << "\n";
    } else {
      if (!d.pass) print_checks(d.checks(), d.pass);
      for (const auto& p : r["packages"])
        std::cout << fmt::format("{}: {}\n", p["numeric"].get<std::string>(),
                                 p.contains("error") ? "FAILED: " + p["error"].get<std::string>()
                                                     : (p["pass"].get<bool>() ? "equivalent on host and armhf" : "FAIL"));
      std::cout << fmt::format("{}/report.md: {} ({:.1f} s)\n", published, pass ? "pass" : "fail",
                               r["total_seconds"].get<double>());
    }
    return pass ? 0 : 1;
  };
}

}  // namespace amcgen::cli
