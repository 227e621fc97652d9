#pragma once
// A linear system (and optionally a static output feedback and a weight) read from a YAML or
// JSON file, for `amcgen analyze` and the tests:
//
//   A: n x n        required, nested row lists, n >= 1
//   B: n x m        optional, default n x 0 (no inputs: enough for a Lyapunov equation)
//   C: p x n        optional, default I_n
//   D: p x m        optional, default 0
//   Ts: seconds     optional, default 0 (continuous); >= 0
//   K: m x p        optional: the static loop u = -K y
//   Q: n x n        optional, symmetric; default I_n (e.g. the right-hand side of a Lyapunov equation)
//
// JSON works unchanged because yaml-cpp parses JSON as a YAML flow document.
#include <Eigen/Dense>
#include <optional>
#include <string>

#include "amcgen/model/error.h"
#include "amcgen/numerics/state_space.h"

namespace amcgen {

struct SystemFile {
  StateSpace sys;
  std::optional<Eigen::MatrixXd> K;  ///< m x p, u = -K y
  std::optional<Eigen::MatrixXd> Q;  ///< n x n symmetric; load_system_file sets I_n when absent
  std::string file;
};

/// Loads a system file (format above). Throws InputError(file, line, key, message) — line
/// 1-based, 0 for the whole file — when the file is missing, unreadable or not YAML/JSON, a
/// key is unknown or repeated, A is missing, a value is not a matrix of finite numbers,
/// dimensions disagree (B n rows, C n columns, D p x m, K m x p, Q n x n), Q is not symmetric,
/// or Ts is negative.
SystemFile load_system_file(const std::string& path);

}  // namespace amcgen
