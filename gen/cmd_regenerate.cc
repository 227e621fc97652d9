// amcgen regenerate NEW_SPEC --previous DIR/<target>-<numeric> [--hover-model FILE] [--json]
// After re-identification: designs NEW_SPEC (with --hover-model, NEW_SPEC with its hover_model section
// replaced by FILE's, e.g. the DIR/hover_model.yaml of `amcgen identify`, written as
// DIR/regenerate_spec.yaml, the spec the new package then holds), compares it with the design the previous package was
// generated from, and replaces the package only when the new design passes every check. Writes the
// change report DIR/regenerate.md and DIR/regenerate.json (model matrices, gains, margins, L1 bounds,
// the discrete implementation's stability, operations per step, the source diff, and a flag on every
// condition that newly fails) and the new design's own report in DIR/regenerate/. A failing design
// leaves the previous package byte for byte (exit 1); invalid input writes nothing (exit 2).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "amcgen/ident/hover_model_yaml.h"
#include "amcgen/model/error.h"
#include "amcgen/model/file_io.h"
#include "amcgen/model/json_eigen.h"
#include "amcgen/model/spec.h"
#include "codegen/generate.h"
#include "codegen/package.h"
#include "commands.h"
#include "design_run.h"

namespace amcgen::cli {

namespace fs = std::filesystem;
using Eigen::MatrixXd;
using nlohmann::json;

namespace {

json read_json(const std::string& path, const std::string& what) {
  if (!fs::is_regular_file(path)) throw InputError(path, 0, "<document>", "missing: " + what);
  try {
    return json::parse(read_file_bytes(path));
  } catch (const json::exception& e) {
    throw InputError(path, 0, "<document>", std::string("not JSON: ") + e.what());
  }
}

// A_b = A_bc + B_b K (design.json holds the closed loop of eq. (15) and K).
MatrixXd hover_A(const json& d) {
  return matrix_from_json(d["closed_loop"]["A_bc"]) +
         matrix_from_json(d["closed_loop"]["B_bc"]) * matrix_from_json(d["inner_loop"]["K"]);
}

// How a matrix changed: its largest entry change, relative to its largest entry, and how many entries moved.
json matrix_change(const MatrixXd& before, const MatrixXd& after) {
  if (before.rows() != after.rows() || before.cols() != after.cols() || before.size() == 0)
    return {{"shape_before", {before.rows(), before.cols()}}, {"shape_after", {after.rows(), after.cols()}}};
  const MatrixXd D = after - before;
  const double scale = std::max(before.cwiseAbs().maxCoeff(), 1e-300);
  long moved = 0;
  for (Eigen::Index i = 0; i < D.size(); ++i) moved += std::abs(D(i)) > 1e-12 * scale ? 1 : 0;
  return {{"max_abs_change", D.cwiseAbs().maxCoeff()}, {"relative_change", D.cwiseAbs().maxCoeff() / scale},
          {"entries_changed", moved}, {"entries", D.size()}};
}

json number_change(const json& before, const json& after) {
  return {{"before", before}, {"after", after}};
}

// Every condition of the new design against the old: a check that held (or did not exist) and fails now is flagged.
json condition_changes(const json& before, const json& after) {
  std::map<std::pair<std::string, std::string>, bool> old;
  for (const auto& c : before) old[{c["name"].get<std::string>(), c["channel"].get<std::string>()}] = c["holds"].get<bool>();
  json out = json::array();
  for (const auto& c : after) {
    const auto key = std::make_pair(c["name"].get<std::string>(), c["channel"].get<std::string>());
    const auto it = old.find(key);
    const bool now = c["holds"].get<bool>();
    out.push_back({{"name", key.first}, {"channel", key.second}, {"before", it == old.end() ? json() : json(it->second)},
                   {"after", now}, {"newly_fails", !now && (it == old.end() || it->second)}, {"why", c["why"]}});
  }
  return out;
}

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::size_t a = 0;
  while (a < s.size()) {
    const std::size_t b = s.find('\n', a);
    out.push_back(s.substr(a, b == std::string::npos ? std::string::npos : b - a));
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return out;
}

// Per file: unchanged, changed (lines only in the old / only in the new, as multisets), added or removed.
json source_diff(const std::string& pkg_dir, const std::map<std::string, std::string>& files, const json& old_manifest) {
  json out = json::array();
  std::set<std::string> names;
  for (const auto& [f, _] : files) names.insert(f);
  for (const auto& [f, _] : old_manifest["files"].items()) names.insert(f);
  for (const auto& f : names) {
    const bool was = old_manifest["files"].contains(f), is = files.count(f) > 0;
    json e = {{"file", f}};
    if (!was || !is) {
      e["status"] = was ? "removed" : "added";
    } else {
      const std::string before = read_file_bytes(pkg_dir + "/" + f), &after = files.at(f);
      if (before == after) {
        e["status"] = "unchanged";
      } else {
        std::multiset<std::string> a, b;
        for (auto& l : lines_of(before)) a.insert(l);
        for (auto& l : lines_of(after)) b.insert(l);
        long removed = 0, added = 0;
        for (const auto& l : a) removed += b.count(l) ? 0 : 1;
        for (const auto& l : b) added += a.count(l) ? 0 : 1;
        e["status"] = "changed";
        e["lines_removed"] = removed;
        e["lines_added"] = added;
      }
    }
    out.push_back(e);
  }
  return out;
}

std::string fmt_num(const json& v) { return v.is_number() ? fmt::format("{:.6g}", v.get<double>()) : "null"; }

std::string report_md(const json& r) {
  std::string s = fmt::format("# amcgen regenerate: {} -> {}\n\nPrevious package `{}` ({}). New design: **{}**. {}\n\n",
                              r["previous"]["design_name"].get<std::string>(), r["spec"].get<std::string>(),
                              r["previous"]["package"].get<std::string>(), r["previous"]["numeric"].get<std::string>(),
                              r["pass"].get<bool>() ? "pass" : "fail", r["outcome"].get<std::string>());
  s += "## Matrices\n\n| matrix | max change | relative | entries changed |\n|---|---:|---:|---:|\n";
  for (const auto& [k, m] : r["matrices"].items())
    s += m.contains("max_abs_change")
             ? fmt::format("| {} | {:.3e} | {:.3e} | {} of {} |\n", k, m["max_abs_change"].get<double>(),
                           m["relative_change"].get<double>(), m["entries_changed"].get<long>(), m["entries"].get<long>())
             : fmt::format("| {} | {} | | |\n", k, m.contains("missing") ? "missing " + m["missing"].get<std::string>() : "shape changed");
  s += "\n## Figures\n\n| figure | before | after |\n|---|---:|---:|\n";
  for (const auto& [k, v] : r["figures"].items())
    s += fmt::format("| {} | {} | {} |\n", k, fmt_num(v["before"]), fmt_num(v["after"]));
  s += "\n## Conditions\n\n";
  long flagged = 0;
  for (const auto& c : r["conditions"])
    if (c["newly_fails"].get<bool>()) {
      ++flagged;
      s += fmt::format("- **NEWLY FAILS** {} ({}): {}\n", c["name"].get<std::string>(), c["channel"].get<std::string>(),
                       c["why"].get<std::string>());
    }
  if (flagged == 0) s += "No condition fails that held before.\n";
  if (r.contains("sources")) {
    s += "\n## Sources\n\n| file | status | lines removed | lines added |\n|---|---|---:|---:|\n";
    for (const auto& f : r["sources"])
      if (f["status"] != "unchanged")
        s += fmt::format("| {} | {} | {} | {} |\n", f["file"].get<std::string>(), f["status"].get<std::string>(),
                         f.value("lines_removed", 0L), f.value("lines_added", 0L));
  }
  return s + "\nThe new design's own report: [regenerate/design.md](regenerate/design.md).\n";
}

json figures(const json& d) {
  json f;
  f["disk margin, multiloop gain (dB)"] = d["margins"]["multiloop"]["gain_db"];
  f["disk margin, multiloop phase (deg)"] = d["margins"]["multiloop"]["phase_deg"];
  f["disturbance bound M"] = d["disturbance_bound"]["M"];
  for (const auto& [k, v] : d["bounds"].items()) f["L1 bound " + k] = v;
  f["discrete spectral radius"] = d["discrete"]["spectral_radius"];
  f["discrete Gamma_max"] = d["discrete"]["gamma_max"];
  f["time-delay margin (s)"] = d["discrete"]["time_delay_margin_s"];
  return f;
}

// --hover-model: NEW_SPEC's text with FILE's hover_model section, as DIR/regenerate_spec.yaml (removed
// again when it is not a valid spec, so that invalid input leaves nothing behind).
Spec spec_with_hover_model(const std::string& spec_path, const std::string& hover_model, const std::string& dir) {
  const std::string text = replace_hover_model(read_file_bytes(spec_path), spec_path,
                                               read_file_bytes(hover_model), hover_model);
  const std::string merged = dir + "/regenerate_spec.yaml";
  write_file_atomic(merged, text);
  try {
    return load_spec(merged);
  } catch (const InputError&) {
    fs::remove(merged);
    throw;
  }
}

}  // namespace

Runner add_regenerate(CLI::App& app) {
  struct Opts {
    std::string spec, previous, hover_model;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("regenerate", "Redesign from a re-identified spec; replace the package only if it passes");
  sub->add_option("NEW_SPEC", o->spec, "the re-identified design spec")->required();
  sub->add_option("--previous", o->previous, "the package generated before (DIR/<target>-<numeric>)")->required();
  sub->add_option("--hover-model", o->hover_model,
                  "a hover_model section (amcgen identify's DIR/hover_model.yaml) to use in place of NEW_SPEC's");
  sub->add_flag("--json", o->json, "print regenerate.json on stdout");
  return [o]() -> int {
    fs::path pkg_path = fs::path(o->previous).lexically_normal();
    if (!pkg_path.has_filename()) pkg_path = pkg_path.parent_path();  // "DIR/navio2-float32/"
    const std::string pkg_dir = pkg_path.string();
    const json manifest = read_json(pkg_dir + "/manifest.json", "a package generated by amcgen has manifest.json");
    const json before = read_json(pkg_dir + "/design.json", "a package generated by amcgen holds its design.json");
    const codegen::Target target = codegen::load_target(manifest["target"].get<std::string>());
    const codegen::Numeric numeric = codegen::numeric_from_name(manifest["numeric"].get<std::string>());
    // The new package is written as DIR/<target>-<numeric>: it replaces the previous one only under that name.
    const std::string pkg_name = manifest["target"].get<std::string>() + "-" + manifest["numeric"].get<std::string>();
    if (pkg_path.filename() != pkg_name)
      throw InputError(pkg_dir + "/manifest.json", 0, "target",
                       "the package's folder must be named " + pkg_name + " (its target and numeric type) to be replaced");
    const std::string dir = pkg_path.has_parent_path() ? pkg_path.parent_path().string() : ".";
    if (!o->hover_model.empty() && !fs::is_regular_file(o->hover_model))
      throw InputError(o->hover_model, 0, "<document>", "missing: --hover-model names no file");
    const Spec spec = o->hover_model.empty() ? load_spec(o->spec) : spec_with_hover_model(o->spec, o->hover_model, dir);
    std::cerr << "amcgen regenerate: designing " << spec.file << "\n";
    const DesignRun d = run_design(spec);
    const std::string staging = dir + "/regenerate";
    fs::remove_all(staging);
    for (const auto& w : write_design(d, staging)) std::cerr << "warning: " << w << "\n";
    const json& after = d.json;
    json r = {{"spec", spec.file},
              {"previous", {{"package", pkg_dir}, {"design_name", manifest["design_name"]}, {"numeric", manifest["numeric"]},
                            {"design_sha256", manifest["design_sha256"]}}},
              {"pass", d.pass}};
    // (A design whose A_bc is not Hurwitz has no P: a matrix missing on either side is reported so.)
    auto change = [&](const std::string& name, const json& b, const json& a) {
      r["matrices"][name] = b.is_array() && a.is_array() ? matrix_change(matrix_from_json(b), matrix_from_json(a))
                                                         : json{{"missing", b.is_array() ? "after" : "before"}};
    };
    r["matrices"]["A_b"] = matrix_change(hover_A(before), hover_A(after));
    change("B_b", before["closed_loop"]["B_bc"], after["closed_loop"]["B_bc"]);
    change("K", before["inner_loop"]["K"], after["inner_loop"]["K"]);
    change("K_des", before["K_des"], after["K_des"]);
    change("P", before["lyapunov"]["P"], after["lyapunov"]["P"]);
    change("impedance K_P", before["impedance"]["K_P"], after["impedance"]["K_P"]);
    change("impedance K_D", before["impedance"]["K_D"], after["impedance"]["K_D"]);
    r["figures"] = json::object();
    const json fb = figures(before), fa = figures(after);
    for (const auto& [k, v] : fa.items()) r["figures"][k] = number_change(fb.contains(k) ? fb[k] : json(), v);
    r["figures"]["operations per step"] = number_change(manifest["operations"]["total"], json());
    r["conditions"] = condition_changes(before["conditions"], after["conditions"]);
    int rc = 1;
    if (!d.pass) {
      r["outcome"] = "The previous package is kept, byte for byte: the new design fails its checks.";
    } else {
      const codegen::GeneratedPackage pkg =
          codegen::generate_package(codegen::read_design(staging + "/design.json"), target, numeric);
      r["figures"]["operations per step"]["after"] = pkg.program.ops.size();
      r["sources"] = source_diff(pkg_dir, pkg.files, manifest);
      codegen::write_generated(dir, pkg);
      r["outcome"] = fmt::format("The package {}/{} is regenerated from the new design (its build trees kept: run "
                                 "`amcgen build` and `amcgen equiv` on it).", dir, pkg.name);
      rc = 0;
    }
    codegen::write_file_atomically(dir + "/regenerate.json", r.dump(2) + "\n");
    codegen::write_file_atomically(dir + "/regenerate.md", report_md(r));
    if (o->json) {
      std::cout << r.dump(2) << "\n";
    } else {
      for (const auto& c : r["conditions"])
        if (c["newly_fails"].get<bool>())
          std::cout << fmt::format("NEWLY FAILS: {} ({}): {}\n", c["name"].get<std::string>(), c["channel"].get<std::string>(),
                                   c["why"].get<std::string>());
      std::cout << r["outcome"].get<std::string>() << "\n" << dir << "/regenerate.md\n";
    }
    return rc;
  };
}

}  // namespace amcgen::cli
