#include "amcgen/ident/ident_log.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>

#include "amcgen/model/error.h"
#include "amcgen/model/file_io.h"

namespace amcgen {
namespace {

// The runtime log's columns of the standard states (templates/runtime/log.hpp).
const std::map<std::string, std::string> kRuntimeStates = {{"u", "v_b_0"},   {"v", "v_b_1"},     {"w", "v_b_2"},
                                                           {"p", "w_b_0"},   {"q", "w_b_1"},     {"r", "w_b_2"},
                                                           {"phi", "Phi_0"}, {"theta", "Phi_1"}, {"psi", "Phi_2"}};

// Where a signal comes from: a column and the factor that converts it to SI.
struct Source {
  int col = -1;
  double scale = 1.0;
};

// A table with its columns found by name.
struct Table : LogTable {
  int find(const std::string& n) const {
    const auto it = std::find(names.begin(), names.end(), n);
    return it == names.end() ? -1 : static_cast<int>(it - names.begin());
  }
};

LogTable read_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "<file>", fmt::format("cannot read: {}", std::strerror(errno)));
  LogTable t;
  std::string line;
  if (!std::getline(in, line)) throw InputError(path, 1, "<header>", "empty file: no header line");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  t.names = split_csv_line(line);
  t.cols.resize(t.names.size());
  for (int n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> cells = split_csv_line(line);
    if (cells.size() != t.names.size())
      throw InputError(path, n, "<row>", fmt::format("{} cells, the header names {}", cells.size(), t.names.size()));
    for (std::size_t c = 0; c < cells.size(); ++c) {
      char* end = nullptr;
      const double v = cells[c].empty() ? NAN : std::strtod(cells[c].c_str(), &end);
      if (!cells[c].empty() && (end == cells[c].c_str() || *end != '\0'))
        throw InputError(path, n, t.names[c], fmt::format("'{}' is not a number", cells[c]));
      t.cols[c].push_back(v);
    }
  }
  return t;
}

Source state_source(const Table& t, const std::string& path, const std::string& state, bool runtime) {
  if (runtime) {
    const auto it = kRuntimeStates.find(state);
    if (it != kRuntimeStates.end() && t.find(it->second) >= 0) return {t.find(it->second), 1.0};
  }
  if (t.find(state) >= 0) return {t.find(state), 1.0};
  if (t.find(state + "_deg") >= 0) return {t.find(state + "_deg"), M_PI / 180.0};
  throw InputError(path, 1, state,
                   fmt::format("missing column: state '{}' needs a column {} or {}_deg{}", state, state, state,
                               runtime && kRuntimeStates.count(state) ? " or " + kRuntimeStates.at(state) : ""));
}

Source input_source(const Table& t, const std::string& path, const std::string& input, int j, bool runtime) {
  const std::string sim = "u_" + input, rt = fmt::format("u_b_{}", j);
  if (t.find(sim) >= 0) return {t.find(sim), 1.0};
  if (runtime && t.find(rt) >= 0) return {t.find(rt), 1.0};
  throw InputError(
      path, 1, sim,
      fmt::format("missing column: input '{}' needs a column {}{}", input, sim, runtime ? " or " + rt : ""));
}

// One column as a vector, refusing NaN (an empty cell) in it.
Eigen::VectorXd column(const Table& t, const std::string& path, const Source& s) {
  const std::vector<double>& c = t.cols[static_cast<std::size_t>(s.col)];
  Eigen::VectorXd v(static_cast<Eigen::Index>(c.size()));
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!std::isfinite(c[i]))
      throw InputError(path, static_cast<int>(i) + 2, t.names[static_cast<std::size_t>(s.col)], "not a finite number");
    v(static_cast<Eigen::Index>(i)) = c[i] * s.scale;
  }
  return v;
}

void unwrap(Eigen::Ref<Eigen::VectorXd> a) {
  double shift = 0.0;
  for (Eigen::Index i = 1; i < a.size(); ++i) {
    const double raw = a(i) + shift, d = raw - a(i - 1);
    if (d > M_PI) shift -= 2.0 * M_PI;
    if (d < -M_PI) shift += 2.0 * M_PI;
    a(i) += shift;
  }
}

}  // namespace

IdentLog read_ident_log(const std::string& path, const HoverModel& model) {
  return ident_log_from_table(path, read_table(path), model);
}

IdentLog ident_log_from_table(const std::string& path, const LogTable& table, const HoverModel& model) {
  const Table t{table};
  const bool runtime = t.find("t") < 0 && t.find("t_s") >= 0;
  const int tc = runtime ? t.find("t_s") : t.find("t");
  if (tc < 0) throw InputError(path, 1, "t", "missing column: the time t (simulator) or t_s (flight log)");
  const Eigen::VectorXd time = column(t, path, {tc, 1.0});
  if (time.size() < 16) throw InputError(path, 0, "t", fmt::format("{} rows: too few to identify from", time.size()));
  std::vector<double> dts(static_cast<std::size_t>(time.size() - 1));
  for (Eigen::Index i = 1; i < time.size(); ++i) dts[static_cast<std::size_t>(i - 1)] = time(i) - time(i - 1);
  std::vector<double> sorted = dts;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  IdentLog log;
  log.file = path;
  log.dt = sorted[sorted.size() / 2];
  if (!(log.dt > 0.0)) throw InputError(path, 0, "t", "the times do not increase");
  for (std::size_t i = 0; i < dts.size(); ++i)
    if (!(std::abs(dts[i] - log.dt) <= kSamplingTolerance * log.dt))
      throw InputError(path, static_cast<int>(i) + 3, "t",
                       fmt::format("sampling interval {:.6g} s after t = {:.6g} s against the log's {:.6g} s: "
                                   "a gap or unequal sampling (identification needs equal intervals)",
                                   dts[i], time(static_cast<Eigen::Index>(i)), log.dt));
  const auto n = static_cast<Eigen::Index>(model.states.size()), m = static_cast<Eigen::Index>(model.inputs.size());
  log.x.resize(time.size(), n);
  log.u.resize(time.size(), m);
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string& s = model.states[static_cast<std::size_t>(i)];
    log.x.col(i) = column(t, path, state_source(t, path, s, runtime));
    if (s == "phi" || s == "theta" || s == "psi") unwrap(log.x.col(i));
  }
  for (Eigen::Index j = 0; j < m; ++j)
    log.u.col(j) =
        column(t, path, input_source(t, path, model.inputs[static_cast<std::size_t>(j)], static_cast<int>(j), runtime));
  if (t.find("mu1") >= 0) {
    log.mu.resize(time.size(), n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const int c = t.find(fmt::format("mu{}", i + 1));
      if (c < 0)
        throw InputError(path, 1, fmt::format("mu{}", i + 1), "missing column: mu1 is given, so all of mu_m is");
      log.mu.col(i) = column(t, path, {c, 1.0});
    }
  }
  return log;
}

void check_excitation(const std::vector<IdentLog>& logs, const HoverModel& model, double min_rms) {
  std::string files;
  for (const IdentLog& l : logs) files += (files.empty() ? "" : ", ") + l.file;
  for (std::size_t j = 0; j < model.inputs.size(); ++j) {
    double sq = 0.0, count = 0.0;
    for (const IdentLog& l : logs) {
      const auto c = l.u.col(static_cast<Eigen::Index>(j));
      const double mean = c.mean();
      sq += (c.array() - mean).square().sum();
      count += static_cast<double>(c.size());
    }
    const double rms = std::sqrt(sq / std::max(count, 1.0));
    if (!(rms >= min_rms))
      throw InputError(files, 0, "u_" + model.inputs[j],
                       fmt::format("input '{}' is never excited: its RMS about the mean is {:.3g}, below {:.3g} "
                                   "(fly a sweep on it: design/scenarios/sweep.yaml)",
                                   model.inputs[j], rms, min_rms));
  }
}

void check_duration(const IdentLog& log, double omega_min, double periods) {
  const double need = periods * 2.0 * M_PI / omega_min, have = static_cast<double>(log.rows() - 1) * log.dt;
  if (have < need)
    throw InputError(log.file, 0, "t",
                     fmt::format("{:.6g} s of log: too short for the lowest frequency {:.4g} rad/s, which needs {:g} "
                                 "periods = {:.6g} s",
                                 have, omega_min, periods, need));
}

}  // namespace amcgen
