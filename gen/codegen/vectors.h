#pragma once
// The files the equivalence runner (templates/equiv_runner.cpp.mustache) reads and writes: input
// vectors with state re-synchronisations, and what the compiled controller computed for them.
#include <cstdint>
#include <string>
#include <vector>

namespace amcgen::codegen {

/// One record: 'I' a step with its inputs (program.inputs order, physical units), 'S' set the state
/// (program.states order), 'R' amc_init().
struct VectorRecord {
  char kind = 'I';
  std::vector<double> values;
};

struct VectorSet {
  std::string name;  ///< e.g. flight, random, edge-nan
  std::vector<VectorRecord> records;
  long steps() const;
};

/// The file's bytes: a banner line (`banner`, a single line), then "AMCVEC1\0", uint32 n_inputs,
/// n_states, n_records, and the records, little-endian. Throws std::invalid_argument when a record has
/// the wrong number of values.
std::string encode_vectors(const VectorSet& v, int n_inputs, int n_states, const std::string& banner);
/// Throws std::runtime_error naming `what` when the bytes are not a vectors file.
VectorSet decode_vectors(const std::string& bytes, const std::string& what);

/// What the runner wrote: per step the outputs, the status word and the state after the step.
struct RunnerOutput {
  std::vector<std::vector<double>> outputs, states;
  std::vector<std::uint32_t> status;
};
RunnerOutput decode_outputs(const std::string& bytes, int n_outputs, int n_states, const std::string& what);

}  // namespace amcgen::codegen
