#pragma once
// Numbers in the constructors' error messages, without a formatting library (control/ links Eigen only).
#include <Eigen/Dense>
#include <cstdio>
#include <string>

namespace amcgen {

/// x with 6 significant digits ("%.6g").
inline std::string to_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

/// [a, b, ...] for a vector, [[..], [..]] for a matrix, entries as to_text.
template <class Derived>
std::string to_text(const Eigen::DenseBase<Derived>& m) {
  const bool vector = m.cols() == 1 || m.rows() == 1;
  std::string s = "[";
  for (Eigen::Index i = 0; i < (vector ? 1 : m.rows()); ++i) {
    if (!vector) s += i ? ", [" : "[";
    const Eigen::Index n = vector ? m.size() : m.cols();
    for (Eigen::Index j = 0; j < n; ++j) s += (j ? ", " : "") + to_text(vector ? m(j) : m(i, j));
    if (!vector) s += "]";
  }
  return s + "]";
}

}  // namespace amcgen
