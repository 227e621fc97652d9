#include "amcgen/model/system_file.h"

#include <fmt/format.h>

#include "amcgen/model/yaml_read.h"

namespace amcgen {

SystemFile load_system_file(const std::string& path) {
  const YamlField root = yaml_load_file(path);
  if (root.node.IsNull()) throw InputError(path, 0, "<document>", "empty document: expected a map with A and B");
  yaml_check_keys(root, {"A", "B", "C", "D", "Ts", "K", "Q"});

  const YamlField A_f = yaml_get(root, "A");
  const Eigen::MatrixXd A = yaml_matrix(A_f);
  if (A.rows() == 0) yaml_fail(A_f, "needs at least one state");
  if (A.rows() != A.cols()) yaml_fail(A_f, fmt::format("must be square, got {} x {}", A.rows(), A.cols()));
  const Eigen::Index n = A.rows();
  // Without B the system has no inputs (n x 0): enough for `amcgen lyap`, which needs A and Q.
  Eigen::MatrixXd B(n, 0);
  if (auto f = yaml_find(root, "B")) {
    B = yaml_matrix(*f, n, -1, "rows = states");
    if (B.cols() == 0) yaml_fail(*f, "needs at least one input (omit B for none)");
  }
  const Eigen::Index m = B.cols();

  Eigen::MatrixXd C = Eigen::MatrixXd::Identity(n, n);
  if (auto f = yaml_find(root, "C")) {
    C = yaml_matrix(*f, -1, n, "columns = states");
    if (C.rows() == 0) yaml_fail(*f, "needs at least one output");
  }
  const Eigen::Index p = C.rows();
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(p, m);
  if (auto f = yaml_find(root, "D")) D = yaml_matrix(*f, p, m, "rows = outputs, columns = inputs");
  double Ts = 0.0;
  if (auto f = yaml_find(root, "Ts")) {
    Ts = yaml_scalar(*f);
    if (Ts < 0.0) yaml_fail(*f, fmt::format("sample time must be >= 0 (0: continuous), got {}", Ts));
  }

  SystemFile out;
  out.file = path;
  out.sys = make_state_space(A, B, C, D, Ts);
  if (auto f = yaml_find(root, "K")) out.K = yaml_matrix(*f, m, p, "rows = inputs, columns = outputs; u = -K y");
  if (auto f = yaml_find(root, "Q")) {
    Eigen::MatrixXd Q = yaml_matrix(*f, n, n, "rows and columns = states");
    yaml_require_symmetric(*f, Q);
    out.Q = std::move(Q);
  } else {
    out.Q = Eigen::MatrixXd::Identity(n, n);
  }
  return out;
}

}  // namespace amcgen
