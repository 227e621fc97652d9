#pragma once
// Typed reads out of a parsed YAML (or JSON: yaml-cpp parses it as a YAML flow document) file.
//
// Every failure is an InputError(file, line, key path, message) so that a user can jump to the
// offending value. Key paths name the value from the document root with dots for map keys and
// 0-based brackets for sequence elements: "arm.links[1].inertia[2][0]". Lines are 1-based
// (yaml-cpp's Mark::line is 0-based); 0 means the whole file.
//
// Which line an error names:
//   - a value that a map key holds: the line of that key (a block matrix starts one line below);
//   - a sequence element: the line where the element starts;
//   - a missing key: the line of the key holding the enclosing map (1 for the document root);
//   - an unknown or duplicated key: the line of that key.
#include <yaml-cpp/yaml.h>

#include <Eigen/Dense>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "amcgen/model/error.h"

namespace amcgen {

/// A node of a parsed document and where it came from.
struct YamlField {
  YAML::Node node;
  std::string file;  ///< the document's path, for messages
  std::string path;  ///< key path from the root; "" for the root itself
  int line = 0;      ///< 1-based line that errors about this value name
};

/// The largest input file amcgen reads (spec, scenario, system, target): 4 MiB. The shipped specs
/// are ~10 KiB; a file a thousand times larger is not a hand-written spec, and refusing it by its
/// size keeps a mistaken path (a log, a core dump) from costing seconds of parsing.
constexpr std::uintmax_t kMaxInputFileBytes = 4u << 20;

/// Reads and parses a file. Throws InputError(path, 0, "<document>", ...) when it is missing, not a
/// regular file, larger than kMaxInputFileBytes (checked by its size, before reading) or unreadable;
/// InputError(path, line, "<document>", "not a text file: ...") for a byte YAML does not allow (a
/// control character other than tab, line feed and carriage return, or malformed UTF-8); and
/// InputError(path, line, "<document>", "YAML syntax error: ...") with the parser's line when the
/// text is not YAML (or JSON).
YamlField yaml_load_file(const std::string& path);

/// As yaml_load_file for text already in memory (e.g. a file compiled into the binary); `label`
/// names it in messages.
YamlField yaml_load_text(const std::string& text, const std::string& label);

/// Throws InputError(f.file, f.line, f.path, message).
[[noreturn]] void yaml_fail(const YamlField& f, const std::string& message);

/// The key path of a child: "a.b" + "c" = "a.b.c"; "" + "c" = "c".
std::string yaml_child_path(const std::string& parent, const std::string& key);

/// Requires f to be a map / a sequence; throws InputError "expected a map, got a sequence".
void yaml_expect_map(const YamlField& f);
void yaml_expect_sequence(const YamlField& f);

/// Requires f to be a map whose keys are scalars drawn from `allowed`, each at most once.
/// Throws InputError naming the first unknown (or repeated) key, on that key's line, with the
/// list of allowed keys.
void yaml_check_keys(const YamlField& f, const std::vector<std::string>& allowed);

/// The value under `key` of the map f, or nullopt when absent. A key written without a value
/// ("gamma:") is present and holds a null node.
std::optional<YamlField> yaml_find(const YamlField& f, const std::string& key);
/// As yaml_find, but a missing key throws InputError(file, f.line, "path.key", "missing required key").
YamlField yaml_get(const YamlField& f, const std::string& key);

/// Number of elements of a sequence (throws unless f is a sequence).
std::size_t yaml_size(const YamlField& f);
/// Element i of a sequence; its path is f.path + "[i]" and its line is the element's own.
YamlField yaml_at(const YamlField& f, std::size_t i);

/// A finite number. Quoted strings ("1.0"), sequences, maps and nulls are wrong types;
/// .inf / .nan are rejected as not finite.
double yaml_scalar(const YamlField& f);
/// A finite number with an integral value.
int yaml_int(const YamlField& f);
/// A non-empty scalar, as text.
std::string yaml_string(const YamlField& f);
/// A name that may become a file name or a C identifier: 1 to kMaxNameLength characters from
/// [A-Za-z0-9_.-], not starting with '.' or '-' (so never "..", a hidden file or an option).
/// Throws InputError naming the offending characters.
constexpr std::size_t kMaxNameLength = 64;
std::string yaml_safe_name(const YamlField& f);
/// A sequence of pairwise distinct safe names (yaml_safe_name; duplicates are named on their line).
std::vector<std::string> yaml_name_list(const YamlField& f);

/// A sequence of finite numbers; size >= 0 requires exactly that many.
Eigen::VectorXd yaml_vector(const YamlField& f, Eigen::Index size = -1);
/// A matrix written as a sequence of equally long rows of finite numbers, e.g.
/// [[1, 0], [0, 1]] or a block list of flow rows. rows/cols >= 0 require those dimensions; the
/// message then reads "expected 9 x 4 (rows = states, columns = inputs), got 9 x 3" with
/// `why` in the brackets when given. An empty sequence is a 0 x 0 matrix.
Eigen::MatrixXd yaml_matrix(const YamlField& f, Eigen::Index rows = -1, Eigen::Index cols = -1,
                            const std::string& why = "");

/// Requires M symmetric to within 64 eps max|M_ij| (a hand-written value should be exactly
/// symmetric; the slack admits values produced by another program's round-off).
void yaml_require_symmetric(const YamlField& f, const Eigen::MatrixXd& M);
/// Requires M symmetric and positive definite (Cholesky factorisation succeeds).
void yaml_require_spd(const YamlField& f, const Eigen::MatrixXd& M);
/// Requires M symmetric and positive semidefinite: lambda_min >= -n eps max|lambda|.
void yaml_require_psd(const YamlField& f, const Eigen::MatrixXd& M);

}  // namespace amcgen
