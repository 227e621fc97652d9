#include "codegen/equiv.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "amcgen/model/file_io.h"
#include "amcgen/model/process.h"
#include "codegen/generate.h"
#include "codegen/model_run.h"
#include "codegen/package.h"
#include "codegen/reference.h"
#include "codegen/vectors.h"

namespace amcgen::codegen {

namespace fs = std::filesystem;

namespace {

struct Run {
  std::vector<std::vector<double>> outputs, states;
  std::vector<std::uint32_t> status;
};

// The reference on the vectors, with the inputs as the package sees them.
// The reference takes the recorded inputs as they are, in double: the trajectory the vectors' 'S' states
// come from. (The package's conversion of the inputs to its type is one of the roundings its tolerance
// bounds, error_bound.h.)
Run reference_run(ReferenceStepper& ref, const VectorSet& v) {
  Run r;
  for (const VectorRecord& rec : v.records) {
    if (rec.kind == 'R') ref.reset();
    if (rec.kind != 'I') continue;  // 'S': the reference keeps its own state, the package is re-synchronised to it
    std::uint32_t status = 0;
    r.outputs.push_back(ref.step(rec.values, status));
    r.status.push_back(status);
  }
  return r;
}

Run runner_run(const PackageBuild& b, const std::string& vectors, const Program& p) {
  // One file per run: `amcgen all` checks its packages in concurrent threads.
  static std::atomic<unsigned> runs{0};
  const std::string out = (fs::temp_directory_path() / ("amcgen-equiv-" + std::to_string(::getpid()) + "-" +
                                                        std::to_string(runs++) + ".bin"))
                              .string();
  std::vector<std::string> args = b.emulator;
  args.push_back(b.runner);
  args.push_back(vectors);
  args.push_back(out);
  std::string log;
  const int rc = run_process_output(args, log);
  if (rc != 0) throw std::runtime_error(b.runner + " failed on " + vectors + " (exit status " + std::to_string(rc) + "): " + log);
  const RunnerOutput o = decode_outputs(read_file_bytes(out), static_cast<int>(p.outputs.size()),
                                        static_cast<int>(p.states.size()), out);
  fs::remove(out);
  return Run{o.outputs, o.states, o.status};
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

constexpr std::uint32_t kNonFiniteBits = 0x3u;  // bits 0 and 1: the contract of a refused step

void compare(const Program& p, const Run& model, const Run& ref, const Run& got, BuildResult& r, BuildResult::Set& set) {
  set.max_abs_error.assign(p.outputs.size(), 0.0);
  double worst = -1.0;
  for (std::size_t k = 0; k < got.outputs.size(); ++k) {
    if (!same_bits(got.outputs[k], model.outputs[k]) || got.status[k] != model.status[k] ||
        !same_bits(got.states[k], model.states[k]))
      ++r.model_mismatches;
    if ((got.status[k] & kNonFiniteBits) != (ref.status[k] & kNonFiniteBits)) ++r.status_mismatches;
    for (std::size_t o = 0; o < p.outputs.size(); ++o) {
      double e = std::fabs(got.outputs[k][o] - ref.outputs[k][o]);
      if (std::isnan(e)) e = INFINITY;
      r.signals[o].max_abs_error = std::max(r.signals[o].max_abs_error, e);
      set.max_abs_error[o] = std::max(set.max_abs_error[o], e);
      if (e / r.signals[o].tolerance > worst) {
        worst = e / r.signals[o].tolerance;
        set.worst_step = static_cast<long>(k);
      }
    }
  }
  set.steps = static_cast<long>(got.outputs.size());
  r.steps += set.steps;
}

}  // namespace

EquivalenceReport check_equivalence(const std::string& pkg, const std::vector<BuildFor>& builds) {
  const nlohmann::json man = nlohmann::json::parse(read_file_bytes((fs::path(pkg) / "manifest.json").string()));
  const DesignData d = read_design((fs::path(pkg) / "design.json").string());
  const Target t = load_target(man.at("target").get<std::string>());
  const Numeric n = numeric_from_name(man.at("numeric").get<std::string>());
  // The package must be exactly what this generator makes of its design.
  const GeneratedPackage regen = generate_sources(d, t, n);
  for (const auto& [path, bytes] : regen.files)
    if (read_file_bytes((fs::path(pkg) / path).string()) != bytes)
      throw std::runtime_error(pkg + "/" + path + " differs from what " + generator_version() +
                               " generates from the package's design.json: regenerate it");
  const Program& p = regen.program;
  ReferenceStepper ref(d, p);
  EquivalenceReport rep;
  std::vector<std::vector<Run>> runs;  // per build, per vector set: host and target must agree bit for bit
  for (const BuildFor f : builds) {
    runs.emplace_back();
    const PackageBuild b = existing_build(pkg, f);
    BuildResult r;
    r.build = f == BuildFor::host ? "host" : "armhf-qemu";
    for (std::size_t o = 0; o < p.outputs.size(); ++o) {
      const std::string name = p[p.outputs[o]].name;
      r.signals.push_back({name, 0.0, man.at("tolerances").at("outputs").at(name).get<double>()});
    }
    for (const auto& [path, digest] : man.at("files").items()) {
      if (path.rfind("test/vectors/", 0) != 0) continue;
      const std::string file = (fs::path(pkg) / path).string();
      const VectorSet v = decode_vectors(read_file_bytes(file), file);
      const ModelRun mr = run_model(p, n, v);
      const Run model{mr.outputs, mr.states, mr.status};
      const Run refr = reference_run(ref, v);
      const Run got = runner_run(b, file, p);
      BuildResult::Set set;
      set.name = fs::path(path).stem().string();
      compare(p, model, refr, got, r, set);
      r.sets.push_back(set);
      runs.back().push_back(got);
    }
    if (r.model_mismatches) r.why.push_back(std::to_string(r.model_mismatches) + " steps differ from the bit-accurate model");
    if (r.status_mismatches)
      r.why.push_back(std::to_string(r.status_mismatches) + " steps disagree with the reference on refusing a non-finite step");
    for (const SignalResult& s : r.signals)
      if (!(s.max_abs_error <= s.tolerance))
        r.why.push_back(s.name + ": error " + std::to_string(s.max_abs_error) + " beyond the tolerance " +
                        std::to_string(s.tolerance));
    r.pass = r.why.empty() && r.steps > 0;
    rep.builds.push_back(r);
  }
  for (std::size_t b = 1; b < runs.size(); ++b)
    for (std::size_t v = 0; v < runs[b].size(); ++v)
      for (std::size_t k = 0; k < runs[b][v].outputs.size(); ++k)
        rep.host_target_identical = rep.host_target_identical && same_bits(runs[b][v].outputs[k], runs[0][v].outputs[k]) &&
                                    same_bits(runs[b][v].states[k], runs[0][v].states[k]) &&
                                    runs[b][v].status[k] == runs[0][v].status[k];
  rep.pass = !rep.builds.empty() && rep.host_target_identical;
  for (const BuildResult& r : rep.builds) rep.pass = rep.pass && r.pass;
  if (std::find(builds.begin(), builds.end(), BuildFor::host) != builds.end())
    for (const char* sc : {"flight", "contact"}) rep.closed_loop.push_back(fly_closed_loop(pkg, d, p, sc));
  for (const ClosedLoopResult& c : rep.closed_loop) rep.pass = rep.pass && c.pass;
  write_file_atomic((fs::path(pkg) / "equivalence.json").string(), to_json(rep).dump(2) + "\n");
  return rep;
}

nlohmann::json to_json(const EquivalenceReport& r) {
  nlohmann::json builds = nlohmann::json::array();
  for (const BuildResult& b : r.builds) {
    nlohmann::json sig = nlohmann::json::array();
    for (const SignalResult& s : b.signals)
      sig.push_back({{"name", s.name}, {"max_abs_error", s.max_abs_error}, {"tolerance", s.tolerance}});
    nlohmann::json sets = nlohmann::json::array();
    for (const auto& s : b.sets)
      sets.push_back({{"vectors", s.name}, {"steps", s.steps}, {"max_abs_error", s.max_abs_error}, {"worst_step", s.worst_step}});
    builds.push_back({{"build", b.build}, {"pass", b.pass}, {"steps", b.steps}, {"signals", sig}, {"vectors", sets},
                      {"bit_identical_to_model", b.model_mismatches == 0}, {"model_mismatches", b.model_mismatches},
                      {"status_mismatches", b.status_mismatches}, {"why", b.why}});
  }
  nlohmann::json loops = nlohmann::json::array();
  for (const ClosedLoopResult& c : r.closed_loop) {
    nlohmann::json figs = nlohmann::json::array();
    for (const ClosedLoopFigure& f : c.figures)
      figs.push_back({{"name", f.name}, {"reference", f.reference}, {"package", f.package}, {"pass", f.pass}});
    loops.push_back({{"scenario", c.scenario}, {"pass", c.pass}, {"reference_diverged", c.reference_diverged},
                     {"package_diverged", c.package_diverged}, {"rel_tolerance", kClosedLoopRelTol},
                     {"abs_floor", kClosedLoopAbsFloor}, {"figures", figs}});
  }
  return {{"builds", builds}, {"host_target_identical", r.host_target_identical}, {"closed_loop", loops},
          {"pass", r.pass}};
}

}  // namespace amcgen::codegen
