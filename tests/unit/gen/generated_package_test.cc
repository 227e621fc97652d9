// THE check that the renderer and the models agree: the generated package's controller, compiled for
// the host with the package's own flags, against the model of its numeric type (fixed32: the
// bit-accurate FixedInterpreter; float32 and double: Interpreter<float>, Interpreter<double>), on
// seeded random inputs inside the declared ranges and on edge cases: NaN and +-Inf inputs, inputs far
// beyond their ranges, the arm at the singular pose q_3 = 0, and mu_hat set on and beyond the
// projection's boundary. Outputs, status words and states must be identical bit for bit.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <type_traits>

#include <unistd.h>

#include "codegen/fixed_interpret.h"
#include "codegen/generate.h"
#include "codegen/interpret.h"
#include "gen_fixture.h"

namespace amcgen::codegen {
namespace {

namespace fs = std::filesystem;
using test::fixture_design;
using test::fixture_program;
using test::fixture_target;

// Reads records from argv[1] ('R': amc_init; 'S' + amc_state: set the state; 'I' + amc_input: one step)
// and writes, per step, the outputs, the status word and the state after it to argv[2].
constexpr const char* kDriver = R"(#include <stdio.h>
#include "amc/controller.hpp"
static_assert(sizeof(amc_input) == AMC_N_INPUTS * sizeof(amc_real), "amc_input is packed");
static_assert(sizeof(amc_state) == AMC_N_STATES * sizeof(amc_real), "amc_state is packed");
int main(int argc, char** argv) {
  if (argc != 3) return 2;
  FILE* in = fopen(argv[1], "rb");
  FILE* out = fopen(argv[2], "wb");
  if (!in || !out) return 2;
  amc_state s;
  amc_init(&s);
  amc_input u;
  amc_output y;
  int c = 0;
  while ((c = fgetc(in)) != EOF) {
    if (c == 'R') {
      amc_init(&s);
    } else if (c == 'S') {
      if (fread(&s, sizeof s, 1, in) != 1) return 3;
    } else if (c == 'I') {
      if (fread(&u, sizeof u, 1, in) != 1) return 3;
      amc_step(&s, &u, &y);
      if (fwrite(&y, AMC_N_OUTPUTS * sizeof(amc_real), 1, out) != 1) return 4;
      if (fwrite(&y.status, sizeof y.status, 1, out) != 1 || fwrite(&s, sizeof s, 1, out) != 1) return 4;
    } else {
      return 5;
    }
  }
  return fclose(out) == 0 ? 0 : 4;
}
)";

struct Record {
  char kind;               // R, S, I
  std::vector<double> x;   // inputs or states, physical values
};

// The vectors: random steps in every mode, then the edge cases.
std::vector<Record> vectors(const Program& p) {
  std::vector<Record> r;
  std::mt19937_64 rng(20240611);
  r.push_back({'R', {}});
  for (int k = 0; k < 240; ++k) {
    const int mode = (k / 30) % 8;
    r.push_back({'I', test::random_inputs(p, rng, mode & 1, mode & 2, mode & 4)});
  }
  auto index = [&](const std::vector<int>& set, const std::string& name) {
    for (std::size_t i = 0; i < set.size(); ++i)
      if (p[set[i]].name == name) return i;
    throw std::logic_error("no signal " + name);
  };
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (double bad : {nan, inf, -inf}) {
    for (const char* name : {"p_n_0", "Phi_2", "q_1", "pdd_e_d_2", "adaptive"}) {
      std::vector<double> x = test::random_inputs(p, rng, true, true, true);
      x[index(p.inputs, name)] = bad;
      r.push_back({'I', x});
    }
  }
  for (double scale : {3.0, -3.0, 1e6, -1e30}) {  // beyond the ranges: saturated (fixed32), flagged
    for (int mode = 0; mode < 8; ++mode) {
      std::vector<double> x = test::random_inputs(p, rng, mode & 1, mode & 2, mode & 4);
      for (std::size_t i = 0; i < x.size(); ++i)
        if (!test::is_mode_flag(p, p.inputs[i]))
          x[i] = scale * p[p.inputs[i]].range.max_abs() * (i % 3 == 0 ? 1.0 : 0.5);
      r.push_back({'I', x});
    }
  }
  for (int k = 0; k < 10; ++k) {  // the singular pose q_3 = 0 (and q_2 = 0 too), in both arm modes
    std::vector<double> x = test::random_inputs(p, rng, k & 1, k & 2, k & 4);
    x[index(p.inputs, "q_2")] = 0.0;
    if (k >= 5) x[index(p.inputs, "q_1")] = 0.0;
    r.push_back({'I', x});
  }
  // mu_hat on the projection's boundary |mu_hat| = M, and beyond it (the clip), in the adaptive mode.
  const double M = fixture_design().M;
  for (double radius : {M, M * (1 - 1e-6), M * 1.01}) {
    for (int k = 0; k < 4; ++k) {
      std::vector<double> s(p.states.size(), 0.0);
      s[index(p.states, "started")] = 1.0;
      std::vector<double> dir(9);
      double n2 = 0.0;
      for (double& v : dir) {
        v = std::normal_distribution<double>(0.0, 1.0)(rng);
        n2 += v * v;
      }
      for (std::size_t i = 0; i < 9; ++i)
        s[index(p.states, "mu_hat_" + std::to_string(i))] = radius * dir[i] / std::sqrt(n2);
      r.push_back({'S', s});
      r.push_back({'I', test::random_inputs(p, rng, true, k & 1, k & 2)});
      r.push_back({'I', test::random_inputs(p, rng, true, k & 1, k & 2)});
    }
  }
  return r;
}

// The model of one numeric type, over its raw values.
template <class Real>
struct Model;
template <>
struct Model<std::int32_t> {
  static constexpr Numeric numeric = Numeric::fixed32;
  explicit Model(const Program& p) : p_(p), m(p) {}
  std::vector<std::int32_t> raw(const std::vector<int>& set, const std::vector<double>& x) const {
    return to_raw(p_, set, x);
  }
  const Program& p_;
  FixedInterpreter m;
};
template <class F>
struct FloatModel {
  explicit FloatModel(const Program& p) : m(p) {}
  std::vector<F> raw(const std::vector<int>&, const std::vector<double>& x) const {
    std::vector<F> r;
    for (double v : x) r.push_back(static_cast<F>(v));
    return r;
  }
  Interpreter<F> m;
};
template <>
struct Model<float> : FloatModel<float> {
  static constexpr Numeric numeric = Numeric::float32;
  using FloatModel<float>::FloatModel;
};
template <>
struct Model<double> : FloatModel<double> {
  static constexpr Numeric numeric = Numeric::float64;
  using FloatModel<double>::FloatModel;
};

template <class T>
void append(std::string& b, const std::vector<T>& v) {
  b.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

std::string read_all(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The package's compile flags (set(AMC_FLAGS ...) of its CMakeLists.txt): the flight-code rules.
std::string package_flags(const std::string& cmake) {
  const std::size_t a = cmake.find("set(AMC_FLAGS");
  const std::size_t b = cmake.find(')', a);
  if (a == std::string::npos || b == std::string::npos) throw std::runtime_error("no AMC_FLAGS in the package");
  std::string f = cmake.substr(a + 13, b - a - 13);
  for (char& c : f)
    if (c == '\n') c = ' ';
  return f;
}

// How the package is compiled and run: the host compiler, or the target's cross compiler (its toolchain
// file's CMAKE_CXX_COMPILER and CMAKE_CXX_FLAGS_INIT) and emulator.
struct Toolchain {
  std::string name, cxx, flags, run;
};

Toolchain host_toolchain() { return {"host", AMCGEN_TEST_CXX, "", ""}; }

std::string cmake_value(const std::string& text, const std::string& var) {
  const std::size_t a = text.find("set(" + var + " ");
  if (a == std::string::npos) return "";
  const std::size_t b = a + var.size() + 5, e = text.find(')', b);
  std::string v = text.substr(b, e - b);
  if (!v.empty() && v.front() == '"') v = v.substr(1, v.size() - 2);
  return v;
}

Toolchain target_toolchain() {
  const Target& t = fixture_target();
  Toolchain c{t.name, cmake_value(t.toolchain, "CMAKE_CXX_COMPILER"),
              cmake_value(t.toolchain, "CMAKE_CXX_FLAGS_INIT") + " -static", ""};
  for (const std::string& w : t.emulator) c.run += w + " ";
  return c;
}

bool available(const Toolchain& c) {
  std::string probe = "command -v " + c.cxx + " > /dev/null";
  if (!c.run.empty()) probe += " && command -v " + c.run.substr(0, c.run.find(' ')) + " > /dev/null";
  return !c.cxx.empty() && std::system(probe.c_str()) == 0;
}

template <class Real>
void check_package(const Toolchain& tc) {
  const GeneratedPackage pkg = generate_sources(fixture_design(), fixture_target(), Model<Real>::numeric);
  // The package's own program: for fixed32 its formats are narrowed to the vectors' (simulated_ranges.h).
  const Program& p = pkg.program;
  const fs::path dir =
      fs::temp_directory_path() / ("amcgen_gen_test_" + pkg.name + "_" + tc.name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  for (const auto& [rel, bytes] : pkg.files) {
    fs::create_directories((dir / rel).parent_path());
    std::ofstream(dir / rel, std::ios::binary) << bytes;
  }
  std::ofstream(dir / "driver.cpp") << kDriver;
  const auto t0 = std::chrono::steady_clock::now();
  const std::string cmd = "cd '" + dir.string() + "' && " + tc.cxx + " -std=c++17 -O2 " + tc.flags + " " +
                          package_flags(pkg.files.at("CMakeLists.txt")) +
                          " -Iinclude src/controller.cpp driver.cpp -o driver 2> compile.log";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << read_all(dir / "compile.log");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  Model<Real> model(p);
  std::string in, want;
  int steps = 0;
  for (const Record& r : vectors(p)) {
    in.push_back(r.kind);
    if (r.kind == 'R') {
      model.m.init();
    } else if (r.kind == 'S') {
      const auto s = model.raw(p.states, r.x);
      append(in, s);
      model.m.set_states(s);
    } else {
      const auto u = model.raw(p.inputs, r.x);
      append(in, u);
      model.m.step(u);
      append(want, model.m.outputs());
      const std::uint32_t st = model.m.status();
      want.append(reinterpret_cast<const char*>(&st), sizeof st);
      append(want, model.m.states());
      ++steps;
    }
  }
  std::ofstream(dir / "vectors.bin", std::ios::binary) << in;
  const std::string run = "cd '" + dir.string() + "' && " + tc.run + "./driver vectors.bin results.bin";
  ASSERT_EQ(std::system(run.c_str()), 0) << run;
  const std::string got = read_all(dir / "results.bin");
  ASSERT_EQ(got.size(), want.size());
  const std::size_t per = got.size() / static_cast<std::size_t>(steps);
  for (int k = 0; k < steps; ++k)
    ASSERT_EQ(std::memcmp(got.data() + k * per, want.data() + k * per, per), 0)
        << pkg.name << " on " << tc.name << ": step " << k << " differs";
  std::printf("%s on %s: %d steps bit-identical to the model (compile %.1f s)\n", pkg.name.c_str(), tc.name.c_str(),
              steps, seconds);
  if (!std::getenv("AMCGEN_KEEP_PACKAGE")) fs::remove_all(dir);
}

TEST(GeneratedPackage, Fixed32IsBitIdenticalToTheFixedModel) { check_package<std::int32_t>(host_toolchain()); }
TEST(GeneratedPackage, Float32IsBitIdenticalToTheFloatModel) { check_package<float>(host_toolchain()); }
TEST(GeneratedPackage, DoubleIsBitIdenticalToTheDoubleModel) { check_package<double>(host_toolchain()); }

// fixed32 is integer arithmetic only: the target's build, run under its emulator, must agree as well.
TEST(GeneratedPackage, Fixed32OnTheTargetIsBitIdenticalToTheFixedModel) {
  const Toolchain tc = target_toolchain();
  if (!available(tc)) GTEST_SKIP() << "no " << tc.cxx << " or emulator";
  check_package<std::int32_t>(tc);
}

}  // namespace
}  // namespace amcgen::codegen
