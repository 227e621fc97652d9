// amcgen plot KIND --run LABEL=CSV [--run LABEL=CSV ...] --out PNG
// Overlays simulation runs (e.g. BC and AC, OC and IC) in the paper's figure styles.
// Exit status: 0 written, 1 gnuplot failed, 2 bad input (unknown kind, LABEL=CSV malformed, a CSV
// missing or without a column the kind reads).
#include <iostream>

#include "amcgen/sim/sim_output.h"
#include "commands.h"

namespace amcgen::cli {

Runner add_plot(CLI::App& app) {
  struct Opts {
    std::string kind, out;
    std::vector<std::string> runs;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("plot", "Overlay simulation CSVs in one of the paper's figure styles");
  sub->add_option("KIND", o->kind, "plot kind: " + [] {
    std::string s;
    for (const auto& k : plot_kinds()) s += (s.empty() ? "" : ", ") + k;
    return s;
  }())->required();
  sub->add_option("--run", o->runs, "LABEL=CSV (repeatable)")->required();
  sub->add_option("--out", o->out, "PNG file")->required();
  return [o]() -> int {
    std::vector<std::pair<std::string, std::string>> runs;
    for (const auto& r : o->runs) {
      const auto eq = r.find('=');
      if (eq == std::string::npos || eq == 0) {
        std::cerr << "amcgen plot: --run " << r << ": expected LABEL=CSV\n";
        return 2;
      }
      runs.emplace_back(r.substr(0, eq), r.substr(eq + 1));
    }
    // Bad input (a missing CSV, a missing column) is refused with exit 2 before plotting; what can
    // still go wrong after this is gnuplot itself (exit 1).
    check_plot_inputs(o->kind, runs);
    try {
      const std::string warning = plot(o->kind, runs, o->out);
      if (!warning.empty()) {
        std::cerr << "amcgen plot: " << warning << "\n";
        return 1;
      }
    } catch (const std::invalid_argument& e) {
      std::cerr << "amcgen plot: " << e.what() << "\n";
      return 2;
    }
    std::cout << "wrote " << o->out << "\n";
    return 0;
  };
}

}  // namespace amcgen::cli
