#include "amcgen/ident/hover_model_yaml.h"

#include <fmt/format.h>

#include <sstream>
#include <stdexcept>
#include <vector>

#include "amcgen/model/error.h"
#include "amcgen/model/file_io.h"

namespace amcgen {
namespace {

std::string names(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return "[" + s + "]";
}

std::string matrix(const Eigen::MatrixXd& M) {
  std::string s;
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    s += "    - [";
    for (Eigen::Index j = 0; j < M.cols(); ++j)
      s += fmt::format("{}{:.9g}", j ? ", " : "", M(i, j) == 0.0 ? 0.0 : M(i, j));
    s += "]\n";
  }
  return s;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

bool top_level_key(const std::string& l) { return !l.empty() && l[0] != ' ' && l[0] != '\t' && l[0] != '#'; }
bool comment_or_blank(const std::string& l) { return l.find_first_not_of(" \t\r") == std::string::npos || l[0] == '#'; }
bool hover_line(const std::string& l) { return l.rfind("hover_model:", 0) == 0; }

// [begin, end) of the hover_model block: its key line to the next top-level key, less the comments above that key.
bool find_block(const std::vector<std::string>& L, std::size_t& begin, std::size_t& end) {
  begin = 0;
  while (begin < L.size() && !hover_line(L[begin])) ++begin;
  if (begin == L.size()) return false;
  end = begin + 1;
  while (end < L.size() && !top_level_key(L[end])) ++end;
  while (end > begin + 1 && comment_or_blank(L[end - 1])) --end;
  return true;
}

}  // namespace

std::string hover_model_yaml(const HoverModel& model, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                             const YamlField& section, const std::string& comment) {
  const auto n = static_cast<Eigen::Index>(model.states.size()), m = static_cast<Eigen::Index>(model.inputs.size());
  if (A.rows() != n || A.cols() != n || B.rows() != n || B.cols() != m)
    throw std::invalid_argument("hover_model_yaml: A, B do not fit the model's states and inputs");
  std::string s = "# " + comment + "\nhover_model:\n";
  s += "  states: " + names(model.states) + "\n  inputs: " + names(model.inputs) +
       "\n  outputs: " + names(model.outputs) + "\n  A:\n" + matrix(A) + "  B:\n" + matrix(B);
  for (const auto& kv : section.node) {
    const std::string key = kv.first.as<std::string>();
    if (key == "A" || key == "B" || key == "states" || key == "inputs" || key == "outputs") continue;
    YAML::Emitter e;
    e << YAML::Flow << kv.second;
    s += "  " + key + ": " + e.c_str() + "\n";
  }
  return s;
}

std::string replace_hover_model(const std::string& spec_text, const std::string& spec_label,
                                const std::string& section_text, const std::string& section_label) {
  const std::vector<std::string> S = lines_of(spec_text), H = lines_of(section_text);
  std::size_t sb = 0, se = 0, hb = 0, he = 0;
  if (!find_block(S, sb, se))
    throw InputError(spec_label, 0, "hover_model",
                     "no line 'hover_model:' at the start of a line (a block section) to replace");
  if (!find_block(H, hb, he))
    throw InputError(section_label, 0, "hover_model", "no line 'hover_model:' at the start of a line");
  std::string out;
  for (std::size_t i = 0; i < sb; ++i) out += S[i] + "\n";
  for (std::size_t i = 0; i < he; ++i) out += H[i] + "\n";
  for (std::size_t i = se; i < S.size(); ++i) out += S[i] + "\n";
  return out;
}

std::string self_contained_spec_text(const Spec& spec) {
  const auto bytes = [](const std::string& path) {
    try {
      return read_file_bytes(path);
    } catch (const std::runtime_error& e) {
      throw InputError(path, 0, "<file>", e.what());
    }
  };
  const std::string text = bytes(spec.file);
  if (spec.hover_model_file.empty()) return text;
  return replace_hover_model(text, spec.file, bytes(spec.hover_model_file), spec.hover_model_file);
}

}  // namespace amcgen
