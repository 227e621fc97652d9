#pragma once
// What a simulation leaves behind: the log as CSV, gnuplot figures in the style of the paper's
// Figs. 7-9, 13-14 and 17-18, and the RMSE tables of Tables 3-4 as Markdown.
//
// Files are written atomically (to PATH.tmp, then renamed), so a reader never sees half a file and
// a failed run leaves none behind.
#include <string>
#include <utility>
#include <vector>

#include "amcgen/model/file_io.h"
#include "amcgen/sim/scenario.h"
#include "amcgen/sim/simulator.h"

namespace amcgen {

/// The CSV column names for an arm of `dof` joints and `diagnostics` controller diagnostics, in order:
///   t, x, y, z (m, earth NED), phi_deg, theta_deg, psi_deg, u, v, w (m/s, body), p, q, r (rad/s),
///   x_d, y_d, z_d, psi_d_deg, u_alt, u_rol, u_pit, u_yaw (u_b as applied),
///   q1..q<dof> (deg), q1_d..q<dof>_d (deg), tau1..tau<dof> (N m),
///   xe, ye, ze (end effector, earth), xe_b, ye_b, ze_b (body), xe_d_b, ye_d_b, ze_d_b (body reference),
///   fx, fy, fz (contact force on the end effector, earth, N), mu1..mu9 (eq. (4)'s mu_m),
///   diag1..diag<diagnostics>.
/// Throws std::invalid_argument unless 0 <= dof <= kMaxArmDof and diagnostics >= 0.
std::vector<std::string> csv_columns(int dof, int diagnostics);

/// Writes the log as CSV: the header of csv_columns(dof, K) with K the largest diagnostics size
/// in the log (rows with fewer diagnostics leave the rest of their diag cells empty), then one line
/// per row. Numbers are printed with {:.9g}, so equal logs give byte-identical files. The file is
/// written to path + ".tmp" and renamed to path.
/// Throws std::invalid_argument for a bad dof, std::runtime_error (naming the path and errno's
/// message) when the file cannot be written or renamed; no .tmp file is left behind.
void write_csv(const std::string& path, const std::vector<LogRow>& log, int dof = 3);

/// A CSV read back: the header's names and the numbers, row by row (an empty cell is NaN).
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  /// The index of a column; -1 when absent.
  int column(const std::string& name) const;
};
/// Reads a CSV written by write_csv. Throws std::runtime_error naming the path and line when the
/// file is missing or a line has the wrong number of cells or a cell is not a number.
CsvTable read_csv(const std::string& path);

/// The plot sets, in the paper's style (the first name of each line; the figNN names are aliases):
///   flight (fig7):       x_b, y_b, z_b, psi against their references, 4 panels;
///   disturbance (fig8):  the disturbance-estimate error diag_i - mu_i, one panel per channel
///                        (i <= min(K, 9)); needs diagnostics columns;
///   contact (fig9):      y_e and the contact force f_y, 2 panels;
///   response (fig13, fig14): x_b, y_b, z_b with references, phi, theta, psi (psi with reference), 6 panels;
///   approach (fig17, fig18): x_e, y_e, z_e, x_b, y_b, z_b, attitude, u_b, f_y, 9 panels.
/// Several runs (label, csv path) are overlaid in each panel; references are drawn from the first run.
std::vector<std::string> plot_kinds();

/// The plot sets that suit a scenario: approach for an approach scenario, contact for a wall,
/// response for the noisy experiments of Sec. 4 (scenarios 1-2), flight otherwise; plus
/// disturbance when the log has diagnostics.
std::vector<std::string> plot_kinds_for(const Scenario& sc, bool has_diagnostics);

/// Checks that every CSV of a plot is a readable file with the columns `kind` reads from it: t, each
/// series' columns, the references from the first CSV only; disturbance needs diag1 at least. Throws
/// InputError(csv, 0, "<document>", why) for a missing or unreadable file, InputError(csv, 1, column,
/// why) for a missing column, std::invalid_argument for an unknown kind. `amcgen plot` calls it first,
/// so that bad input is refused (exit 2) rather than reported as a plot warning.
void check_plot_inputs(const std::string& kind, const std::vector<std::pair<std::string, std::string>>& label_csv);

/// Writes a gnuplot script next to png_path (same name, extension .gp) that draws `kind` from the
/// CSVs into png_path, runs `gnuplot_exe` on it, and renames the PNG into place when gnuplot
/// succeeded. Returns "" on success, otherwise a one-line warning (gnuplot missing, gnuplot's exit
/// status and first error line, a CSV without the needed columns, no diagnostics for
/// `disturbance`) and leaves no PNG: plotting is an extra that never fails a simulation.
/// Throws std::invalid_argument for an unknown kind or an empty label_csv.
std::string plot(const std::string& kind, const std::vector<std::pair<std::string, std::string>>& label_csv,
                 const std::string& png_path, const std::string& gnuplot_exe = "gnuplot");

/// The RMSE table of the paper's Tables 3-4 as Markdown: a header row
/// "| State Variables | x_b (m) | y_b (m) | z_b (m) | phi (deg) | theta (deg) | psi (deg) |", an
/// alignment row (numbers right-aligned) and one row per (controller, metrics) with `digits`
/// decimals (fixed notation). Throws std::invalid_argument unless 0 <= digits <= 17.
std::string rmse_table_markdown(const std::vector<std::pair<std::string, ErrorMetrics>>& rows, int digits = 4);


}  // namespace amcgen
