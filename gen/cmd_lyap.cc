// amcgen lyap SYSTEM.yaml [--json] [--repeat N]
// Continuous systems: A^T P + P A = -Q; discrete (Ts > 0): A^T P A - P = -Q. Q defaults to I.
// P is a Lyapunov certificate only when A is stable (and Q positive definite): for an unstable A the
// equation still has a unique P, which is printed with a warning ("stable": false in the JSON). An A
// with lambda_i + lambda_j = 0 (discrete: lambda_i lambda_j = 1) makes the equation singular: no
// unique P, bad input (exit 2) naming the file, A's line and the eigenvalues.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <stdexcept>
#include <vector>

#include "amcgen/model/json_eigen.h"
#include "amcgen/model/system_file.h"
#include "amcgen/model/yaml_read.h"
#include "amcgen/numerics/lyapunov.h"
#include "commands.h"

namespace amcgen::cli {

Runner add_lyap(CLI::App& app) {
  struct Opts {
    std::string file;
    bool json = false;
    int repeat = 1;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("lyap", "Solve the Lyapunov equation of a system file's A (and Q)");
  sub->add_option("SYSTEM", o->file, "system file (YAML or JSON) with A and optionally Q")->required();
  sub->add_flag("--json", o->json, "print JSON: P, residual, seconds_median, sep_estimate, condition");
  sub->add_option("--repeat", o->repeat, "solve N times and report the median time")->check(CLI::Range(1, 1000000));
  return [o]() -> int {
    const SystemFile f = load_system_file(o->file);
    const Eigen::MatrixXd& A = f.sys.A;
    const Eigen::MatrixXd Q = f.Q ? *f.Q : Eigen::MatrixXd::Identity(A.rows(), A.rows());
    const bool discrete = f.sys.discrete();
    std::vector<double> seconds;
    LyapunovResult r;
    try {
      for (int k = 0; k < o->repeat; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        r = discrete ? solve_discrete_lyapunov(A, Q) : solve_continuous_lyapunov(A, Q);
        seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
    } catch (const std::domain_error& e) {
      // The solver's message names the eigenvalue pair after "singular equation: "; the solver's
      // name before it means nothing to a user.
      const std::string what = e.what(), mark = "singular equation: ";
      const auto at = what.find(mark);
      const YamlField root = yaml_load_file(o->file);
      const auto a = yaml_find(root, "A");
      throw InputError(o->file, a ? a->line : 0, "A",
                       "no unique P, the Lyapunov equation is singular: " +
                           (at == std::string::npos ? what : what.substr(at + mark.size())));
    }
    const bool stable = discrete ? spectral_radius(A) < 1.0 : spectral_abscissa(A) < 0.0;
    const bool positive_definite = Eigen::LLT<Eigen::MatrixXd>(r.X).info() == Eigen::Success;
    if (!stable)
      std::cerr << fmt::format("warning: {}: A is not stable ({} {:.6g}): P solves the equation but is no Lyapunov "
                               "certificate{}\n",
                               o->file, discrete ? "spectral radius" : "spectral abscissa",
                               discrete ? spectral_radius(A) : spectral_abscissa(A),
                               positive_definite ? "" : " (P is not positive definite)");
    std::nth_element(seconds.begin(), seconds.begin() + static_cast<long>(seconds.size() / 2), seconds.end());
    const double median = seconds[seconds.size() / 2];
    if (o->json) {
      nlohmann::json j{{"file", o->file},
                       {"equation", discrete ? "A^T P A - P = -Q" : "A^T P + P A = -Q"},
                       {"states", A.rows()},
                       {"P", to_json(r.X)},
                       {"stable", stable},
                       {"positive_definite", positive_definite},
                       {"residual", r.residual},
                       {"sep_estimate", to_json_number(r.sep_estimate)},
                       {"condition", to_json_number(r.condition)},
                       {"repeat", o->repeat},
                       {"seconds_median", median}};
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << fmt::format("{}: {} ({} states)\n", o->file, discrete ? "A^T P A - P = -Q" : "A^T P + P A = -Q",
                               A.rows());
      Eigen::IOFormat fmt(6, 0, "  ", "\n", "  [", "]");
      std::cout << "P =\n" << r.X.format(fmt) << "\n";
      std::cout << fmt::format("relative residual {:.3e}, condition ~{:.3e}, median {:.3e} s over {} run(s)\n",
                               r.residual, r.condition, median, o->repeat);
    }
    return 0;
  };
}

}  // namespace amcgen::cli
