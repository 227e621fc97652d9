#pragma once
// A flight log read for identification (amcgen identify): the states and inputs of the spec's hover
// model (eq. (5)) sampled at equal intervals, from
//   - the simulator's CSV (amcgen simulate; sim_output.h): t, u v w (m/s), p q r (rad/s), phi_deg
//     theta_deg psi_deg, u_<input> (u_alt ...) and, when present, mu1..mu9 (eq. (4)'s mu_m);
//   - the flight application's log, as CSV (amcgen log2csv) or as the binary log itself (the command
//     line reads it with codegen/flight_log.h and hands its table to ident_log_from_table): t_s,
//     v_b_0..2, w_b_0..2, Phi_0..2 (rad), u_b_0..3 (in the spec's input order).
// A state named s is read from the column s, or s_deg (converted to rad); the runtime's names stand
// for the states u v w p q r phi theta psi. Angles are unwrapped (a jump of more than pi is a wrap).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "amcgen/model/spec.h"

namespace amcgen {

struct IdentLog {
  std::string file;
  double dt = 0.0;     ///< sampling interval, s (the median of the log's)
  Eigen::MatrixXd x;   ///< samples x states (the spec's order)
  Eigen::MatrixXd u;   ///< samples x inputs (the spec's order), as applied (held over each interval)
  Eigen::MatrixXd mu;  ///< samples x states of the measured disturbance mu_m, or 0 columns when the log has none
  long rows() const { return x.rows(); }
};

/// The largest relative deviation of one sampling interval from the median, 1e-3: the CSV's times
/// carry 9 significant digits, so 1e-3 of a 2.5 ms period is well above their rounding at an hour.
constexpr double kSamplingTolerance = 1e-3;

/// A log's columns by name, as read from a file.
struct LogTable {
  std::vector<std::string> names;
  std::vector<std::vector<double>> cols;  ///< by column, each as long as the log
};

/// The log of a table, for the hover model `model`: as read_ident_log without the reading (the errors'
/// line numbers count as the CSV's do: the header is line 1, row i line i + 2).
IdentLog ident_log_from_table(const std::string& path, const LogTable& t, const HoverModel& model);

/// Reads a CSV log for the hover model `model`. Throws InputError(path, line, key, why) for a file that
/// cannot be read, a missing column (line 1, key = the column or state), a cell that is not a number or
/// is NaN in a column used (its line and column), fewer than 16 rows, and a sampling interval that is
/// not positive or deviates from the median by more than kSamplingTolerance (a gap or unequal
/// sampling: the line of the later row, key "t").
IdentLog read_ident_log(const std::string& path, const HoverModel& model);

/// Requires every input to be excited in the logs together: the RMS of input j about its mean, over all
/// samples of all logs, at least `min_rms` (in units of u_b). Throws InputError(files, 0, "u_<input>", why)
/// naming the logs, the input's RMS and the threshold.
void check_excitation(const std::vector<IdentLog>& logs, const HoverModel& model, double min_rms);

/// Requires each log to cover the lowest frequency: at least `periods` periods of omega_min
/// (duration >= periods 2 pi / omega_min). Throws InputError(file, 0, "t", why).
void check_duration(const IdentLog& log, double omega_min, double periods);

}  // namespace amcgen
