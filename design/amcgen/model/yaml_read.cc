#include "amcgen/model/yaml_read.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <iterator>

namespace amcgen {
namespace {

// yaml-cpp marks are 0-based and null nodes carry Mark::null_mark() (line -1).
int line_of(const YAML::Node& n, int fallback) {
  const int l = n.Mark().line;
  return l >= 0 ? l + 1 : fallback;
}

const char* type_name(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null: return "nothing (null)";
    case YAML::NodeType::Scalar: return "a scalar";
    case YAML::NodeType::Sequence: return "a sequence";
    case YAML::NodeType::Map: return "a map";
    default: return "an undefined node";
  }
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The first byte YAML does not allow in a stream (its c-printable set, approximately): a C0 control
// character other than tab, LF and CR, DEL, or a malformed UTF-8 sequence. Returns its offset, or
// npos when the text is clean.
std::size_t first_bad_byte(const std::string& text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) return i;
      ++i;
      continue;
    }
    // A lead byte 110xxxxx (not the overlong 0xc0, 0xc1), 1110xxxx or 11110xxx (up to 0xf4) followed
    // by that many continuation bytes 10xxxxxx. (Overlong 3- and 4-byte forms and surrogates pass:
    // the point is to tell text from binary, not to validate Unicode.)
    const int extra = c >= 0xc2 && c <= 0xdf ? 1 : (c >= 0xe0 && c <= 0xef ? 2 : (c >= 0xf0 && c <= 0xf4 ? 3 : -1));
    if (extra < 0 || i + static_cast<std::size_t>(extra) >= text.size()) return i;
    for (int k = 1; k <= extra; ++k)
      if ((static_cast<unsigned char>(text[i + static_cast<std::size_t>(k)]) & 0xc0) != 0x80) return i;
    i += static_cast<std::size_t>(extra) + 1;
  }
  return std::string::npos;
}

}  // namespace

YamlField yaml_load_text(const std::string& text, const std::string& label) {
  if (const std::size_t bad = first_bad_byte(text); bad != std::string::npos) {
    const auto line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(bad), '\n'));
    throw InputError(label, line, "<document>",
                     fmt::format("not a text file: byte 0x{:02x} at offset {} (YAML and JSON are UTF-8 text without "
                                 "control characters)",
                                 static_cast<unsigned char>(text[bad]), bad));
  }
  YamlField root;
  try {
    root.node = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(label, e.mark.line >= 0 ? e.mark.line + 1 : 0, "<document>", "YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(label, 0, "<document>", std::string("YAML error: ") + e.what());
  }
  root.file = label;
  root.path = "";
  root.line = 1;
  return root;
}

YamlField yaml_load_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, 0, "<document>", "file does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, 0, "<document>", "not a regular file");
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path, 0, "<document>", "cannot read the file's size: " + ec.message());
  if (bytes > kMaxInputFileBytes)
    throw InputError(path, 0, "<document>",
                     fmt::format("file is {} bytes, over the {} MiB limit for input files (a spec is a few KiB)",
                                 bytes, kMaxInputFileBytes >> 20));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "<document>", "cannot open file for reading");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, 0, "<document>", "cannot read file");
  return yaml_load_text(text, path);
}

void yaml_fail(const YamlField& f, const std::string& message) {
  throw InputError(f.file, f.line, f.path.empty() ? "<document>" : f.path, message);
}

std::string yaml_child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

void yaml_expect_map(const YamlField& f) {
  if (!f.node.IsMap()) yaml_fail(f, fmt::format("expected a map, got {}", type_name(f.node)));
}

void yaml_expect_sequence(const YamlField& f) {
  if (!f.node.IsSequence()) yaml_fail(f, fmt::format("expected a sequence, got {}", type_name(f.node)));
}

void yaml_check_keys(const YamlField& f, const std::vector<std::string>& allowed) {
  yaml_expect_map(f);
  std::vector<std::string> seen;
  for (auto it = f.node.begin(); it != f.node.end(); ++it) {
    YamlField key{it->first, f.file, f.path, line_of(it->first, f.line)};
    if (!it->first.IsScalar()) yaml_fail(key, "map keys must be scalars");
    const std::string& k = it->first.Scalar();
    key.path = yaml_child_path(f.path, k);
    bool known = false;
    for (const auto& a : allowed) known = known || a == k;
    if (!known) yaml_fail(key, fmt::format("unknown key '{}'; allowed: {}", k, join(allowed)));
    for (const auto& s : seen)
      if (s == k) yaml_fail(key, fmt::format("key '{}' given more than once", k));
    seen.push_back(k);
  }
}

std::optional<YamlField> yaml_find(const YamlField& f, const std::string& key) {
  yaml_expect_map(f);
  // Iterate rather than f.node[key]: the first matching key wins, like yaml-cpp's lookup, and we
  // need the key's own mark for the line.
  for (auto it = f.node.begin(); it != f.node.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key)
      return YamlField{it->second, f.file, yaml_child_path(f.path, key), line_of(it->first, f.line)};
  }
  return std::nullopt;
}

YamlField yaml_get(const YamlField& f, const std::string& key) {
  auto child = yaml_find(f, key);
  if (!child) throw InputError(f.file, f.line, yaml_child_path(f.path, key), "missing required key");
  return *child;
}

std::size_t yaml_size(const YamlField& f) {
  yaml_expect_sequence(f);
  return f.node.size();
}

YamlField yaml_at(const YamlField& f, std::size_t i) {
  yaml_expect_sequence(f);
  const YAML::Node e = f.node[i];
  return YamlField{e, f.file, fmt::format("{}[{}]", f.path, i), line_of(e, f.line)};
}

double yaml_scalar(const YamlField& f) {
  // Tag "!" marks a quoted scalar: "1.0" is text, not a number (JSON strings are quoted too).
  if (!f.node.IsScalar() || f.node.Tag() == "!")
    yaml_fail(f, fmt::format("expected a number, got {}",
                             f.node.IsScalar() ? fmt::format("the string \"{}\"", f.node.Scalar())
                                               : std::string(type_name(f.node))));
  double x = 0.0;
  try {
    x = f.node.as<double>();
  } catch (const YAML::Exception&) {
    yaml_fail(f, fmt::format("expected a number, got '{}'", f.node.Scalar()));
  }
  if (!std::isfinite(x)) yaml_fail(f, fmt::format("value must be finite, got {}", f.node.Scalar()));
  return x;
}

int yaml_int(const YamlField& f) {
  const double x = yaml_scalar(f);
  if (x != std::floor(x) || std::abs(x) > std::numeric_limits<int>::max())
    yaml_fail(f, fmt::format("expected an integer, got {}", f.node.Scalar()));
  return static_cast<int>(x);
}

std::string yaml_string(const YamlField& f) {
  if (!f.node.IsScalar()) yaml_fail(f, fmt::format("expected a string, got {}", type_name(f.node)));
  if (f.node.Scalar().empty()) yaml_fail(f, "expected a non-empty string");
  return f.node.Scalar();
}

std::string yaml_safe_name(const YamlField& f) {
  const std::string name = yaml_string(f);
  std::string bad;
  for (char c : name) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) && static_cast<unsigned char>(c) < 0x80;
    if (!(ok || c == '_' || c == '-' || c == '.') && bad.find(c) == std::string::npos) bad += c;
  }
  // A name becomes a file name and part of C identifiers and string literals in generated code.
  if (!bad.empty())
    yaml_fail(f, fmt::format("name '{}' has characters outside letters, digits, '_', '-' and '.': '{}'", name, bad));
  if (name[0] == '.' || name[0] == '-') yaml_fail(f, fmt::format("name '{}' must not start with '.' or '-'", name));
  if (name.size() > kMaxNameLength)
    yaml_fail(f, fmt::format("name is {} characters long, at most {} allowed", name.size(), kMaxNameLength));
  return name;
}

std::vector<std::string> yaml_name_list(const YamlField& f) {
  const std::size_t n = yaml_size(f);
  std::vector<std::string> names;
  names.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const YamlField e = yaml_at(f, i);
    std::string name = yaml_safe_name(e);
    for (std::size_t j = 0; j < names.size(); ++j)
      if (names[j] == name)
        yaml_fail(e, fmt::format("duplicate name '{}' (also element {})", name, j));
    names.push_back(std::move(name));
  }
  return names;
}

Eigen::VectorXd yaml_vector(const YamlField& f, Eigen::Index size) {
  if (!f.node.IsSequence())
    yaml_fail(f, fmt::format("expected a sequence of numbers, got {}", type_name(f.node)));
  const auto n = static_cast<Eigen::Index>(f.node.size());
  if (size >= 0 && n != size) yaml_fail(f, fmt::format("expected {} numbers, got {}", size, n));
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v(i) = yaml_scalar(yaml_at(f, static_cast<std::size_t>(i)));
  return v;
}

Eigen::MatrixXd yaml_matrix(const YamlField& f, Eigen::Index rows, Eigen::Index cols,
                            const std::string& why) {
  if (!f.node.IsSequence())
    yaml_fail(f, fmt::format("expected a matrix (a sequence of rows), got {}", type_name(f.node)));
  const auto r = static_cast<Eigen::Index>(f.node.size());
  Eigen::Index c = 0;
  for (Eigen::Index i = 0; i < r; ++i) {
    const YamlField row = yaml_at(f, static_cast<std::size_t>(i));
    if (!row.node.IsSequence())
      yaml_fail(row, fmt::format("expected a matrix row (a sequence of numbers), got {}", type_name(row.node)));
    const auto ci = static_cast<Eigen::Index>(row.node.size());
    if (i == 0) c = ci;
    if (ci != c) yaml_fail(row, fmt::format("row {} has {} entries, row 0 has {}", i, ci, c));
  }
  const std::string suffix = why.empty() ? "" : " (" + why + ")";
  if ((rows >= 0 && r != rows) || (cols >= 0 && c != cols))
    yaml_fail(f, fmt::format("expected {} x {}{}, got {} x {}", rows >= 0 ? std::to_string(rows) : "any",
                             cols >= 0 ? std::to_string(cols) : "any", suffix, r, c));
  Eigen::MatrixXd M(r, c);
  for (Eigen::Index i = 0; i < r; ++i) {
    const YamlField row = yaml_at(f, static_cast<std::size_t>(i));
    for (Eigen::Index j = 0; j < c; ++j) M(i, j) = yaml_scalar(yaml_at(row, static_cast<std::size_t>(j)));
  }
  return M;
}

void yaml_require_symmetric(const YamlField& f, const Eigen::MatrixXd& M) {
  if (M.rows() != M.cols()) yaml_fail(f, fmt::format("must be square, got {} x {}", M.rows(), M.cols()));
  const double tol = 64.0 * std::numeric_limits<double>::epsilon() * M.cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < i; ++j)
      if (std::abs(M(i, j) - M(j, i)) > tol)
        yaml_fail(f, fmt::format("must be symmetric: entry ({}, {}) = {} but ({}, {}) = {}", i, j, M(i, j),
                                 j, i, M(j, i)));
}

void yaml_require_spd(const YamlField& f, const Eigen::MatrixXd& M) {
  yaml_require_symmetric(f, M);
  Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (M.rows() == 0 || llt.info() != Eigen::Success) {
    const Eigen::VectorXd lambda = M.rows() ? Eigen::VectorXd(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                                                  M, Eigen::EigenvaluesOnly).eigenvalues())
                                            : Eigen::VectorXd();
    yaml_fail(f, fmt::format("must be positive definite (Cholesky fails); smallest eigenvalue {}",
                             lambda.size() ? lambda(0) : 0.0));
  }
}

void yaml_require_psd(const YamlField& f, const Eigen::MatrixXd& M) {
  yaml_require_symmetric(f, M);
  if (M.rows() == 0) return;
  const Eigen::VectorXd lambda =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M, Eigen::EigenvaluesOnly).eigenvalues();
  // The eigensolver is backward stable: computed eigenvalues carry O(n eps ||M||) error, so a
  // singular PSD matrix may show a slightly negative lambda_min.
  const double tol = static_cast<double>(M.rows()) * std::numeric_limits<double>::epsilon() *
                     lambda.cwiseAbs().maxCoeff();
  if (lambda(0) < -tol)
    yaml_fail(f, fmt::format("must be positive semidefinite; smallest eigenvalue {}", lambda(0)));
}

}  // namespace amcgen
