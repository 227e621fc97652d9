#include "amcgen/sim/sim_output.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "amcgen/model/error.h"
#include "amcgen/model/file_io.h"
#include "amcgen/model/process.h"

namespace amcgen {
namespace {

constexpr double kDeg = 180.0 / M_PI;

[[noreturn]] void io_fail(const std::string& what, const std::string& path, int err) {
  throw std::runtime_error(fmt::format("{} {}: {}", what, path, std::strerror(err)));
}

std::vector<std::string> read_header(const std::string& path) {
  std::ifstream in(path);
  if (!in) io_fail("cannot read", path, errno);
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return split_csv_line(line);
}


// One curve: a column (minus another, for an error), a legend suffix, or a reference (drawn once,
// from the first run, dashed black).
struct Series {
  std::string col, minus;
  std::string name;
  bool reference = false;
};
struct Panel {
  std::string ylabel;
  std::vector<Series> series;
};
struct Figure {
  int rows = 1, cols = 1, width = 1000, height = 700;
  std::string title;
  std::vector<Panel> panels;
};

Series run(const std::string& col, const std::string& name = "") { return {col, "", name, false}; }
Series ref(const std::string& col) { return {col, "", "reference", true}; }

std::string canonical_kind(const std::string& kind) {
  if (kind == "flight" || kind == "fig7") return "flight";
  if (kind == "disturbance" || kind == "fig8") return "disturbance";
  if (kind == "contact" || kind == "fig9") return "contact";
  if (kind == "response" || kind == "fig13" || kind == "fig14") return "response";
  if (kind == "approach" || kind == "fig17" || kind == "fig18") return "approach";
  return "";
}

int diagnostics_count(const std::vector<std::string>& header) {
  int k = 0;
  while (std::find(header.begin(), header.end(), fmt::format("diag{}", k + 1)) != header.end()) ++k;
  return k;
}

Figure figure(const std::string& kind, int diagnostics) {
  Figure f;
  if (kind == "flight") {
    f = {2, 2, 1000, 700, "Platform position and heading (cf. paper Fig. 7)", {}};
    f.panels = {{"x_b (m)", {run("x"), ref("x_d")}},
                {"y_b (m)", {run("y"), ref("y_d")}},
                {"z_b (m)", {run("z"), ref("z_d")}},
                {"psi (deg)", {run("psi_deg"), ref("psi_d_deg")}}};
  } else if (kind == "response") {
    f = {3, 2, 1000, 900, "Position and attitude responses (cf. paper Figs. 13-14)", {}};
    f.panels = {{"x_b (m)", {run("x"), ref("x_d")}},       {"phi (deg)", {run("phi_deg")}},
                {"y_b (m)", {run("y"), ref("y_d")}},       {"theta (deg)", {run("theta_deg")}},
                {"z_b (m)", {run("z"), ref("z_d")}},       {"psi (deg)", {run("psi_deg"), ref("psi_d_deg")}}};
  } else if (kind == "contact") {
    f = {2, 1, 900, 650, "End-effector position and contact force (cf. paper Fig. 9)", {}};
    f.panels = {{"y_e (m)", {run("ye")}}, {"f_y (N)", {run("fy")}}};
  } else if (kind == "approach") {
    f = {3, 3, 1300, 900, "Approach and contact (cf. paper Figs. 17-18)", {}};
    f.panels = {{"x_e (m)", {run("xe")}},
                {"y_e (m)", {run("ye")}},
                {"z_e (m)", {run("ze")}},
                {"x_b (m)", {run("x"), ref("x_d")}},
                {"y_b (m)", {run("y"), ref("y_d")}},
                {"z_b (m)", {run("z"), ref("z_d")}},
                {"attitude (deg)", {run("phi_deg", "phi"), run("theta_deg", "theta"), run("psi_deg", "psi")}},
                {"u_b", {run("u_alt", "alt"), run("u_rol", "rol"), run("u_pit", "pit"), run("u_yaw", "yaw")}},
                {"f_y (N)", {run("fy")}}};
  } else {  // disturbance: mu_hat - mu_m per channel (paper Fig. 8)
    const int n = std::min(diagnostics, 9);
    f.cols = std::min(n, 3);
    f.rows = (n + 2) / 3;
    f.width = 400 * f.cols + 100;
    f.height = 300 * f.rows + 80;
    f.title = "Disturbance estimate error mu_hat - mu_m (cf. paper Fig. 8)";
    for (int i = 1; i <= n; ++i)
      f.panels.push_back({fmt::format("diag{0} - mu{0}", i), {{fmt::format("diag{}", i), fmt::format("mu{}", i), "", false}}});
  }
  return f;
}


}  // namespace

std::vector<std::string> csv_columns(int dof, int diagnostics) {
  if (dof < 0 || dof > kMaxArmDof)
    throw std::invalid_argument(fmt::format("csv_columns: dof must be in [0, {}], got {}", kMaxArmDof, dof));
  if (diagnostics < 0) throw std::invalid_argument(fmt::format("csv_columns: diagnostics {} < 0", diagnostics));
  std::vector<std::string> c = {"t", "x", "y", "z", "phi_deg", "theta_deg", "psi_deg", "u", "v", "w", "p", "q", "r",
                                "x_d", "y_d", "z_d", "psi_d_deg", "u_alt", "u_rol", "u_pit", "u_yaw"};
  for (int i = 1; i <= dof; ++i) c.push_back(fmt::format("q{}", i));
  for (int i = 1; i <= dof; ++i) c.push_back(fmt::format("q{}_d", i));
  for (int i = 1; i <= dof; ++i) c.push_back(fmt::format("tau{}", i));
  for (const char* s : {"xe", "ye", "ze", "xe_b", "ye_b", "ze_b", "xe_d_b", "ye_d_b", "ze_d_b", "fx", "fy", "fz"})
    c.push_back(s);
  for (int i = 1; i <= 9; ++i) c.push_back(fmt::format("mu{}", i));
  for (int i = 1; i <= diagnostics; ++i) c.push_back(fmt::format("diag{}", i));
  return c;
}

void write_csv(const std::string& path, const std::vector<LogRow>& log, int dof) {
  Eigen::Index K = 0;
  for (const LogRow& r : log) K = std::max(K, r.diagnostics.size());
  const std::vector<std::string> cols = csv_columns(dof, static_cast<int>(K));
  fmt::memory_buffer out;
  auto it = std::back_inserter(out);
  for (std::size_t i = 0; i < cols.size(); ++i) fmt::format_to(it, "{}{}", i ? "," : "", cols[i]);
  fmt::format_to(it, "\n");
  // One cell: the first of a line has no comma before it.
  auto cell = [&](double x) { fmt::format_to(it, ",{:.9g}", x); };
  const auto n = static_cast<std::size_t>(dof);
  for (const LogRow& r : log) {
    fmt::format_to(it, "{:.9g}", r.t);
    for (int i = 0; i < 3; ++i) cell(r.p(i));
    for (int i = 0; i < 3; ++i) cell(r.Phi(i) * kDeg);
    for (int i = 0; i < 3; ++i) cell(r.v_b(i));
    for (int i = 0; i < 3; ++i) cell(r.w_b(i));
    for (int i = 0; i < 3; ++i) cell(r.p_d(i));
    cell(r.psi_d * kDeg);
    for (int i = 0; i < 4; ++i) cell(r.u_b(i));
    for (std::size_t i = 0; i < n; ++i) cell(r.q[i] * kDeg);
    for (std::size_t i = 0; i < n; ++i) cell(r.q_d[i] * kDeg);
    for (std::size_t i = 0; i < n; ++i) cell(r.tau[i]);
    for (int i = 0; i < 3; ++i) cell(r.p_e_n(i));
    for (int i = 0; i < 3; ++i) cell(r.p_e_b(i));
    for (int i = 0; i < 3; ++i) cell(r.p_e_d_b(i));
    for (int i = 0; i < 3; ++i) cell(r.f_ext_n(i));
    for (int i = 0; i < 9; ++i) cell(r.mu_m(i));
    for (Eigen::Index i = 0; i < K; ++i) {
      if (i < r.diagnostics.size())
        cell(r.diagnostics(i));
      else
        fmt::format_to(it, ",");
    }
    fmt::format_to(it, "\n");
  }
  write_file_atomic(path, std::string(out.data(), out.size()));
}

int CsvTable::column(const std::string& name) const {
  const auto at = std::find(columns.begin(), columns.end(), name);
  return at == columns.end() ? -1 : static_cast<int>(at - columns.begin());
}

CsvTable read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) io_fail("cannot read", path, errno);
  CsvTable t;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> cells = split_csv_line(line);
    if (lineno == 1) {
      t.columns = std::move(cells);
      continue;
    }
    if (line.empty()) continue;
    if (cells.size() != t.columns.size())
      throw std::runtime_error(fmt::format("{}:{}: {} cells, the header has {}", path, lineno, cells.size(),
                                           t.columns.size()));
    std::vector<double> row(cells.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (cells[i].empty()) continue;
      char* end = nullptr;
      row[i] = std::strtod(cells[i].c_str(), &end);
      if (end != cells[i].c_str() + cells[i].size())
        throw std::runtime_error(fmt::format("{}:{}: {}: not a number: '{}'", path, lineno, t.columns[i], cells[i]));
    }
    t.rows.push_back(std::move(row));
  }
  if (lineno == 0) throw std::runtime_error(fmt::format("{}: empty file", path));
  return t;
}

std::vector<std::string> plot_kinds() { return {"flight", "disturbance", "contact", "response", "approach"}; }

std::vector<std::string> plot_kinds_for(const Scenario& sc, bool has_diagnostics) {
  std::vector<std::string> k;
  if (sc.approach)
    k.push_back("approach");
  else if (sc.wall)
    k.push_back("contact");
  else if (sc.noise.any())
    k.push_back("response");
  else
    k.push_back("flight");
  if (has_diagnostics) k.push_back("disturbance");
  return k;
}

namespace {

std::string known_kind(const std::string& kind) {
  const std::string canon = canonical_kind(kind);
  if (canon.empty()) {
    std::string known;
    for (const auto& k : plot_kinds()) known += (known.empty() ? "" : ", ") + k;
    throw std::invalid_argument(fmt::format("plot: unknown kind '{}' (known: {})", kind, known));
  }
  return canon;
}

}  // namespace

void check_plot_inputs(const std::string& kind, const std::vector<std::pair<std::string, std::string>>& label_csv) {
  const std::string canon = known_kind(kind);
  for (std::size_t r = 0; r < label_csv.size(); ++r) {
    const std::string& path = label_csv[r].second;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
      throw InputError(path, 0, "<document>",
                       std::filesystem::exists(path, ec) ? "not a regular file" : "file does not exist");
    if (!std::ifstream(path)) throw InputError(path, 0, "<document>", "cannot open file for reading");
    const std::vector<std::string> header = read_header(path);
    const int k = diagnostics_count(header);
    std::vector<std::string> need = {"t"};
    if (canon == "disturbance" && k == 0) need.emplace_back("diag1");
    for (const Panel& panel : figure(canon, k).panels)
      for (const Series& s : panel.series) {
        if (s.reference && r > 0) continue;  // references are drawn from the first run only
        need.push_back(s.col);
        if (!s.minus.empty()) need.push_back(s.minus);
      }
    for (const std::string& c : need)
      if (std::find(header.begin(), header.end(), c) == header.end()) {
        std::string all;
        for (const auto& n : need) all += (all.empty() ? "" : ", ") + n;
        throw InputError(path, 1, c, fmt::format("missing column: plot {} reads {}", canon, all));
      }
  }
}

std::string plot(const std::string& kind, const std::vector<std::pair<std::string, std::string>>& label_csv,
                 const std::string& png_path, const std::string& gnuplot_exe) {
  const std::string canon = known_kind(kind);
  if (label_csv.empty()) throw std::invalid_argument("plot: no CSV to plot");

  std::vector<std::vector<std::string>> headers;
  try {
    for (const auto& lc : label_csv) headers.push_back(read_header(lc.second));
  } catch (const std::exception& e) {
    return fmt::format("plot {}: {}", png_path, e.what());
  }
  int diagnostics = std::numeric_limits<int>::max();
  for (const auto& h : headers) diagnostics = std::min(diagnostics, diagnostics_count(h));
  if (canon == "disturbance" && diagnostics == 0)
    return fmt::format("plot {}: no diagnostics columns (diag1..) in every CSV: the vehicle controller "
                       "reports no disturbance estimate", png_path);
  const Figure fig = figure(canon, diagnostics);

  std::string gp = fmt::format("# {} plot of amcgen simulate; run as: gnuplot {}\n", canon,
                               std::filesystem::path(png_path).replace_extension(".gp").filename().string());
  gp += fmt::format("if (!exists('outfile')) outfile = {}\n", gnuplot_quote(std::filesystem::path(png_path).filename().string()));
  gp += fmt::format(
      "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {{\n"
      "  set terminal pngcairo size {0},{1} font 'Sans,9'\n"
      "}} else {{\n"
      "  set terminal png size {0},{1}\n"
      "}}\n",
      fig.width, fig.height);
  gp += "set output outfile\nset datafile separator ','\nset grid\nset key top right font ',8'\n";
  gp += fmt::format("set multiplot layout {},{} title {} noenhanced\n", fig.rows, fig.cols, gnuplot_quote(fig.title));
  for (const Panel& panel : fig.panels) {
    gp += fmt::format("set xlabel 't (s)'\nset ylabel {}\n", gnuplot_quote(panel.ylabel));
    std::vector<std::string> items;
    int non_ref = 0;
    for (const Series& s : panel.series) non_ref += s.reference ? 0 : 1;
    for (std::size_t r = 0; r < label_csv.size(); ++r) {
      const auto& h = headers[r];
      const std::string file = gnuplot_quote(std::filesystem::absolute(label_csv[r].second).string());
      int series_index = 0;
      for (const Series& s : panel.series) {
        if (s.reference && r > 0) continue;
        auto col = [&](const std::string& name) {
          const auto at = std::find(h.begin(), h.end(), name);
          if (at == h.end())
            throw std::runtime_error(fmt::format("{} has no column '{}'", label_csv[r].second, name));
          return static_cast<int>(at - h.begin()) + 1;
        };
        std::string expr;
        try {
          const int t_col = col("t");
          expr = s.minus.empty() ? fmt::format("{}:{}", t_col, col(s.col))
                                 : fmt::format("{}:(${} - ${})", t_col, col(s.col), col(s.minus));
        } catch (const std::exception& e) {
          return fmt::format("plot {}: {}", png_path, e.what());
        }
        if (s.reference) {
          items.push_back(fmt::format("{} skip 1 using {} with lines dt 2 lw 1 lc rgb 'black' title 'reference'", file,
                                      expr));
          continue;
        }
        const std::string title =
            s.name.empty() ? label_csv[r].first : fmt::format("{} {}", label_csv[r].first, s.name);
        // One curve per run: colour tells the runs apart; several curves per run: colour tells
        // the curves apart and the dash the runs.
        const std::size_t lc = non_ref == 1 ? r + 1 : static_cast<std::size_t>(series_index) + 1;
        const std::size_t dt = non_ref == 1 ? 1 : r + 1;
        items.push_back(fmt::format("{} skip 1 using {} with lines lw 1.2 lc {} dt {} title {} noenhanced", file, expr,
                                    lc, dt, gnuplot_quote(title)));
        ++series_index;
      }
    }
    gp += "plot ";
    for (std::size_t i = 0; i < items.size(); ++i) gp += (i ? ", \\\n     " : "") + items[i];
    gp += "\n";
  }
  gp += "unset multiplot\nset output\n";

  const std::string script = std::filesystem::path(png_path).replace_extension(".gp").string();
  try {
    write_file_atomic(script, gp);
  } catch (const std::exception& e) {
    return fmt::format("plot {}: {}", png_path, e.what());
  }
  return render_gnuplot(gnuplot_exe, script, png_path);
}

std::string rmse_table_markdown(const std::vector<std::pair<std::string, ErrorMetrics>>& rows, int digits) {
  if (digits < 0 || digits > 17)
    throw std::invalid_argument(fmt::format("rmse_table_markdown: digits must be in [0, 17], got {}", digits));
  std::string md = "| State Variables | x_b (m) | y_b (m) | z_b (m) | phi (deg) | theta (deg) | psi (deg) |\n"
                   "| --- | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const auto& [name, m] : rows) {
    std::string cell;
    for (char c : name) cell += c == '|' ? std::string("\\|") : std::string(1, c);  // a bar would split the cell
    md += "| " + cell + " |";
    for (double x : m.rmse) md += fmt::format(" {:.{}f} |", x, digits);
    md += "\n";
  }
  return md;
}

}  // namespace amcgen
