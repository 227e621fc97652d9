#include "codegen/vectors.h"

#include <cstring>
#include <stdexcept>

namespace amcgen::codegen {

long VectorSet::steps() const {
  long n = 0;
  for (const auto& r : records) n += r.kind == 'I';
  return n;
}

namespace {

// Both the host (x86-64) and the target (armhf) are little-endian, which the formats assume.
void put_u32(std::string& s, std::uint32_t x) { s.append(reinterpret_cast<const char*>(&x), sizeof x); }
void put_doubles(std::string& s, const std::vector<double>& v) {
  s.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
}

struct Cursor {
  const std::string& b;
  std::size_t at;
  std::string what;
  void need(std::size_t n) const {
    if (at + n > b.size()) throw std::runtime_error(what + ": truncated at byte " + std::to_string(at));
  }
  std::uint32_t u32() {
    need(4);
    std::uint32_t x = 0;
    std::memcpy(&x, b.data() + at, 4);
    at += 4;
    return x;
  }
  std::vector<double> doubles(std::size_t n) {
    need(n * sizeof(double));
    std::vector<double> v(n);
    std::memcpy(v.data(), b.data() + at, n * sizeof(double));
    at += n * sizeof(double);
    return v;
  }
};

}  // namespace

std::string encode_vectors(const VectorSet& v, int n_inputs, int n_states, const std::string& banner) {
  if (banner.find('\n') != std::string::npos) throw std::invalid_argument("encode_vectors: the banner is one line");
  std::string s = banner + "\n";
  s.append("AMCVEC1\0", 8);
  put_u32(s, static_cast<std::uint32_t>(n_inputs));
  put_u32(s, static_cast<std::uint32_t>(n_states));
  put_u32(s, static_cast<std::uint32_t>(v.records.size()));
  for (const auto& r : v.records) {
    const std::size_t want = r.kind == 'I' ? static_cast<std::size_t>(n_inputs)
                             : r.kind == 'S' ? static_cast<std::size_t>(n_states) : 0u;
    if (r.values.size() != want || (r.kind != 'I' && r.kind != 'S' && r.kind != 'R'))
      throw std::invalid_argument("encode_vectors: " + v.name + ": a '" + std::string(1, r.kind) + "' record with " +
                                  std::to_string(r.values.size()) + " values");
    s.push_back(r.kind);
    put_doubles(s, r.values);
  }
  return s;
}

VectorSet decode_vectors(const std::string& bytes, const std::string& what) {
  const std::size_t nl = bytes.find('\n');
  if (nl == std::string::npos) throw std::runtime_error(what + ": not a vectors file (no banner line)");
  Cursor c{bytes, nl + 1, what};
  c.need(8);
  if (std::memcmp(bytes.data() + c.at, "AMCVEC1\0", 8) != 0) throw std::runtime_error(what + ": not a vectors file");
  c.at += 8;
  const std::uint32_t ni = c.u32(), ns = c.u32(), nr = c.u32();
  VectorSet v;
  for (std::uint32_t r = 0; r < nr; ++r) {
    c.need(1);
    VectorRecord rec;
    rec.kind = bytes[c.at++];
    if (rec.kind == 'I') rec.values = c.doubles(ni);
    else if (rec.kind == 'S') rec.values = c.doubles(ns);
    else if (rec.kind != 'R') throw std::runtime_error(what + ": unknown record kind");
    v.records.push_back(std::move(rec));
  }
  return v;
}

RunnerOutput decode_outputs(const std::string& bytes, int n_outputs, int n_states, const std::string& what) {
  Cursor c{bytes, 0, what};
  c.need(8);
  if (std::memcmp(bytes.data(), "AMCOUT1\0", 8) != 0) throw std::runtime_error(what + ": not a runner output file");
  c.at = 8;
  const std::uint32_t no = c.u32(), ns = c.u32(), steps = c.u32();
  if (no != static_cast<std::uint32_t>(n_outputs) || ns != static_cast<std::uint32_t>(n_states))
    throw std::runtime_error(what + ": written by another controller (" + std::to_string(no) + " outputs, " +
                             std::to_string(ns) + " states)");
  RunnerOutput o;
  for (std::uint32_t k = 0; k < steps; ++k) {
    o.outputs.push_back(c.doubles(no));
    o.status.push_back(c.u32());
    o.states.push_back(c.doubles(ns));
  }
  return o;
}

}  // namespace amcgen::codegen
