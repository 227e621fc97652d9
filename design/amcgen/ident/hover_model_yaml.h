#pragma once
// The identified hover model as a spec section (design/amcgen/model/spec.h, key hover_model), and the
// spec with its hover_model section replaced by one, for `amcgen identify` and `amcgen regenerate
// --hover-model`.
#include <Eigen/Dense>
#include <string>

#include "amcgen/model/spec.h"
#include "amcgen/model/yaml_read.h"

namespace amcgen {

/// The text of a YAML document holding one key, hover_model, with states, inputs and outputs of
/// `model`, A and B (numbers in {:.9g}, so the values read back to within 5e-10 relative), then every
/// other key of the spec's section `section` (a map) as it reads there, and a first comment line
/// `comment`. Throws std::invalid_argument when A, B do not fit the model's names.
std::string hover_model_yaml(const HoverModel& model, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                             const YamlField& section, const std::string& comment);

/// spec_text with its top-level `hover_model:` block (from that line to the next top-level key, less
/// the comment lines just above that key) replaced by the hover_model block of section_text (its
/// comment lines before the key are kept above it). Throws InputError(spec_label, 0, "hover_model", why)
/// when the spec has no top-level block `hover_model:` line, and InputError(section_label, 0,
/// "hover_model", why) when section_text has none.
std::string replace_hover_model(const std::string& spec_text, const std::string& spec_label,
                                const std::string& section_text, const std::string& section_label);

/// The spec's text as one document that loads on its own: the bytes of spec.file, and when its
/// hover_model names a file (spec.hover_model_file), with that line replaced by the file's section
/// (replace_hover_model). What design.json records as spec.text, so that a package regenerates and
/// re-checks from design.json alone. Throws InputError(file, 0, "<file>", why) for a file that cannot be
/// read.
std::string self_contained_spec_text(const Spec& spec);

}  // namespace amcgen
