// Benchmarks of the numerics core: the continuous Lyapunov solve, the
// H-infinity norm and the certified L1 norm.
//
// Three modes, one executable:
//   numerics_bench [--benchmark_...]   Google Benchmark of our side only, on the
//                                      seeded matrices generated in memory.
//   numerics_bench --write DIR         writes the seeded matrices as plain text
//                                      (one row per line, %.17g, which round-trips
//                                      every double exactly) for Octave and SciPy.
//   numerics_bench --side DIR          reads them back, times our solvers (median
//                                      of repeats), writes our Lyapunov solutions to
//                                      DIR/lyap_<n>_P_ours.txt and prints JSON.
// tests/bench/run_numerics_bench.sh runs the side-by-side comparison with SLICOT
// (through Octave's control package) and SciPy.
#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "amcgen/numerics/hinf_norm.h"
#include "amcgen/numerics/l1_norm.h"
#include "amcgen/numerics/lyapunov.h"
#include "amcgen/numerics/state_space.h"

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using amcgen::StateSpace;

// The problem sizes of the comparison (the 9-state hover model of the paper up
// to a large design-loop size).
const std::vector<int> kSizes = {9, 50, 200, 500};
constexpr int kHinfPorts = 4;                       // 4 inputs, 4 outputs, D = 0
constexpr int kL1States = 12, kL1Outputs = 4, kL1Inputs = 9;
constexpr double kHinfTol = 1e-10;                  // our default; AB13DD gets the same
constexpr double kL1Gap = 1e-6;

// ---------------------------------------------------------------------------
// Seeded problem generators. std::mt19937 and libstdc++'s normal_distribution
// are deterministic, and the text files carry the exact doubles, so Octave and
// SciPy see bit-identical matrices.

MatrixXd gaussian(Eigen::Index rows, Eigen::Index cols, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd M(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) M(i, j) = normal(rng);
  return M;
}

// Haar-distributed orthogonal matrix: Q of a Gaussian matrix, columns signed by diag(R).
MatrixXd random_orthogonal(Eigen::Index n, std::mt19937& rng) {
  Eigen::HouseholderQR<MatrixXd> qr(gaussian(n, n, rng));
  MatrixXd Q = qr.householderQ();
  const MatrixXd& R = qr.matrixQR();
  for (Eigen::Index j = 0; j < n; ++j)
    if (R(j, j) < 0.0) Q.col(j) = -Q.col(j);
  return Q;
}

// Non-normal stable matrix: G / sqrt(n) (eigenvalues fill the unit disc,
// circular law) shifted so that the spectral abscissa is -margin.
MatrixXd shifted_gaussian(Eigen::Index n, double margin, std::mt19937& rng) {
  MatrixXd A = gaussian(n, n, rng) / std::sqrt(static_cast<double>(n));
  const double abscissa = amcgen::spectral_abscissa(A);
  A.diagonal().array() -= abscissa + margin;
  return A;
}

// Real 2x2 block with eigenvalues -zeta wn +- j wn sqrt(1 - zeta^2) (a normal matrix).
Eigen::Matrix2d mode_block(double zeta, double wn) {
  const double re = -zeta * wn, im = wn * std::sqrt(1.0 - zeta * zeta);
  Eigen::Matrix2d M;
  M << re, im, -im, re;
  return M;
}

struct LyapunovProblem {
  MatrixXd A, Q;
};

// A: non-normal stable, spectral abscissa -0.2; Q = W W^T / n + I, exactly symmetric.
LyapunovProblem lyapunov_problem(int n) {
  std::mt19937 rng(20240601u + static_cast<unsigned>(n));
  LyapunovProblem p;
  p.A = shifted_gaussian(n, 0.2, rng);
  const MatrixXd W = gaussian(n, n, rng);
  MatrixXd Q = W * W.transpose() / n + MatrixXd::Identity(n, n);
  p.Q = 0.5 * (Q + Q.transpose());
  return p;
}

// A = V diag(lightly damped modes, shifted Gaussian block) V^T with V orthogonal:
// 2 lightly damped pairs at n = 9, 3 from n = 12 on (narrow resonance peaks are
// the hard case for the level-set iteration); B, C Gaussian; D = 0.
StateSpace hinf_problem(int n) {
  std::mt19937 rng(20240701u + static_cast<unsigned>(n));
  const struct { double zeta, wn; } modes[] = {{0.01, 1.0}, {0.003, 4.0}, {0.02, 12.0}};
  const int pairs = n >= 12 ? 3 : 2;
  MatrixXd M = MatrixXd::Zero(n, n);
  for (int k = 0; k < pairs; ++k) M.block<2, 2>(2 * k, 2 * k) = mode_block(modes[k].zeta, modes[k].wn);
  const int rest = n - 2 * pairs;
  M.bottomRightCorner(rest, rest) = shifted_gaussian(rest, 0.2, rng);
  const MatrixXd V = random_orthogonal(n, rng);
  StateSpace G;
  G.A = V * M * V.transpose();
  G.B = gaussian(n, kHinfPorts, rng);
  G.C = gaussian(kHinfPorts, n, rng);
  G.D = MatrixXd::Zero(kHinfPorts, kHinfPorts);
  return G;
}

// 12 states: 4 real poles and 4 oscillatory pairs (damping 0.05 to 0.7, so the
// impulse responses cross zero many times), rotated by an orthogonal V; 4 x 9.
StateSpace l1_problem() {
  std::mt19937 rng(20240801u);
  MatrixXd M = MatrixXd::Zero(kL1States, kL1States);
  const double real_poles[] = {-0.5, -2.0, -6.0, -25.0};
  for (int k = 0; k < 4; ++k) M(k, k) = real_poles[k];
  const struct { double zeta, wn; } modes[] = {{0.05, 3.0}, {0.2, 1.5}, {0.4, 9.0}, {0.7, 20.0}};
  for (int k = 0; k < 4; ++k) M.block<2, 2>(4 + 2 * k, 4 + 2 * k) = mode_block(modes[k].zeta, modes[k].wn);
  const MatrixXd V = random_orthogonal(kL1States, rng);
  StateSpace G;
  G.A = V * M * V.transpose();
  G.B = gaussian(kL1States, kL1Inputs, rng);
  G.C = gaussian(kL1Outputs, kL1States, rng);
  G.D = MatrixXd::Zero(kL1Outputs, kL1Inputs);
  return G;
}

// ---------------------------------------------------------------------------
// Plain-text matrix files.

void write_matrix(const std::string& path, const MatrixXd& M) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path);
  for (Eigen::Index i = 0; i < M.rows(); ++i) {
    for (Eigen::Index j = 0; j < M.cols(); ++j) std::fprintf(f, j ? " %.17g" : "%.17g", M(i, j));
    std::fputc('\n', f);
  }
  std::fclose(f);
}

MatrixXd read_matrix(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::vector<double> values;
  Eigen::Index rows = 0, cols = -1;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    Eigen::Index count = 0;
    double v;
    while (ss >> v) {
      values.push_back(v);
      ++count;
    }
    if (count == 0) continue;
    if (cols >= 0 && count != cols) throw std::runtime_error("ragged rows in " + path);
    cols = count;
    ++rows;
  }
  MatrixXd M(rows, std::max<Eigen::Index>(cols, 0));
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) M(i, j) = values[static_cast<size_t>(i * M.cols() + j)];
  return M;
}

std::string lyap_file(const std::string& dir, int n, const char* what) {
  return dir + "/lyap_" + std::to_string(n) + "_" + what + ".txt";
}
std::string hinf_file(const std::string& dir, int n, const char* what) {
  return dir + "/hinf_" + std::to_string(n) + "_" + what + ".txt";
}
std::string l1_file(const std::string& dir, const char* what) { return dir + "/l1_" + what + ".txt"; }

void write_all(const std::string& dir) {
  for (int n : kSizes) {
    const LyapunovProblem p = lyapunov_problem(n);
    write_matrix(lyap_file(dir, n, "A"), p.A);
    write_matrix(lyap_file(dir, n, "Q"), p.Q);
    const StateSpace G = hinf_problem(n);
    write_matrix(hinf_file(dir, n, "A"), G.A);
    write_matrix(hinf_file(dir, n, "B"), G.B);
    write_matrix(hinf_file(dir, n, "C"), G.C);
  }
  const StateSpace L = l1_problem();
  write_matrix(l1_file(dir, "A"), L.A);
  write_matrix(l1_file(dir, "B"), L.B);
  write_matrix(l1_file(dir, "C"), L.C);
  write_matrix(l1_file(dir, "D"), L.D);
}

// ---------------------------------------------------------------------------
// Side-by-side timing. The same rule in all three languages: one discarded
// warm-up call, then repeat until 1 s has been spent (at least 3, at most 1000
// calls); report the median.

struct Timing {
  double median_s;
  int repeats;
};

template <class F>
Timing median_time(F&& f) {
  using clock = std::chrono::steady_clock;
  f();
  std::vector<double> t;
  double total = 0.0;
  while (t.size() < 3 || (total < 1.0 && t.size() < 1000)) {
    const auto t0 = clock::now();
    f();
    const double dt = std::chrono::duration<double>(clock::now() - t0).count();
    t.push_back(dt);
    total += dt;
  }
  std::sort(t.begin(), t.end());
  const size_t k = t.size();
  return {k % 2 ? t[k / 2] : 0.5 * (t[k / 2 - 1] + t[k / 2]), static_cast<int>(k)};
}

int run_side(const std::string& dir) {
  nlohmann::json out;
  for (int n : kSizes) {
    const MatrixXd A = read_matrix(lyap_file(dir, n, "A"));
    const MatrixXd Q = read_matrix(lyap_file(dir, n, "Q"));
    amcgen::LyapunovResult r;
    const Timing t = median_time([&] { r = amcgen::solve_continuous_lyapunov(A, Q); });
    write_matrix(lyap_file(dir, n, "P_ours"), r.X);
    out["lyap"].push_back({{"n", n},
                           {"time_s", t.median_s},
                           {"repeats", t.repeats},
                           {"residual_self", r.residual},
                           {"sep_estimate", r.sep_estimate},
                           {"condition", r.condition}});
    std::cerr << "ours lyap n=" << n << ": " << t.median_s * 1e3 << " ms\n";
  }
  for (int n : kSizes) {
    const StateSpace G = amcgen::make_state_space(
        read_matrix(hinf_file(dir, n, "A")), read_matrix(hinf_file(dir, n, "B")),
        read_matrix(hinf_file(dir, n, "C")), MatrixXd::Zero(kHinfPorts, kHinfPorts));
    amcgen::HinfNorm h{};
    const Timing t = median_time([&] { h = amcgen::hinf_norm(G, kHinfTol); });
    out["hinf"].push_back({{"n", n},
                           {"time_s", t.median_s},
                           {"repeats", t.repeats},
                           {"value", h.value},
                           {"lower", h.lower},
                           {"upper", h.upper},
                           {"omega", h.omega},
                           {"iterations", h.iterations}});
    std::cerr << "ours hinf n=" << n << ": " << t.median_s * 1e3 << " ms\n";
  }
  {
    const StateSpace G = amcgen::make_state_space(read_matrix(l1_file(dir, "A")), read_matrix(l1_file(dir, "B")),
                                                  read_matrix(l1_file(dir, "C")), read_matrix(l1_file(dir, "D")));
    amcgen::L1Bracket b{};
    const Timing t = median_time([&] { b = amcgen::l1_norm(G, kL1Gap); });
    out["l1"] = {{"states", G.states()},
                 {"outputs", G.outputs()},
                 {"inputs", G.inputs()},
                 {"rel_gap_requested", kL1Gap},
                 {"time_s", t.median_s},
                 {"repeats", t.repeats},
                 {"lower", b.lower},
                 {"upper", b.upper},
                 {"converged", b.converged},
                 {"steps", b.steps},
                 {"horizon", b.horizon}};
  }
  std::cout << out.dump(1) << "\n";
  return 0;
}

// ---------------------------------------------------------------------------
// Google Benchmark (our side only). The results are kept by assignment to a
// variable read after the loop, with ClobberMemory (a compiler barrier) per
// iteration; benchmark::DoNotOptimize on a double lvalue is avoided, as GCC can
// miscompile its "+m,r" asm constraint (google/benchmark issue #903, GCC PR 92597;
// seen here with libbenchmark 1.7.1: the counter read back garbage).

void BM_ContinuousLyapunov(benchmark::State& state) {
  const LyapunovProblem p = lyapunov_problem(static_cast<int>(state.range(0)));
  amcgen::LyapunovResult r;
  for (auto _ : state) {
    r = amcgen::solve_continuous_lyapunov(p.A, p.Q);
    benchmark::ClobberMemory();
  }
  state.counters["residual"] = amcgen::continuous_lyapunov_residual(p.A, p.Q, r.X);
}
BENCHMARK(BM_ContinuousLyapunov)->Arg(9)->Arg(50)->Arg(200)->Arg(500)->Unit(benchmark::kMillisecond);

void BM_HinfNorm(benchmark::State& state) {
  const StateSpace G = hinf_problem(static_cast<int>(state.range(0)));
  amcgen::HinfNorm h{};
  for (auto _ : state) {
    h = amcgen::hinf_norm(G, kHinfTol);
    benchmark::ClobberMemory();
  }
  state.counters["hinf"] = h.value;
  state.counters["hamiltonians"] = h.iterations;
}
BENCHMARK(BM_HinfNorm)->Arg(9)->Arg(50)->Arg(200)->Arg(500)->Unit(benchmark::kMillisecond);

void BM_L1Norm_12x4x9(benchmark::State& state) {
  const StateSpace G = l1_problem();
  amcgen::L1Bracket b{};
  for (auto _ : state) {
    b = amcgen::l1_norm(G, kL1Gap);
    benchmark::ClobberMemory();
  }
  state.counters["lower"] = b.lower;
  state.counters["rel_gap"] = (b.upper - b.lower) / b.lower;
}
BENCHMARK(BM_L1Norm_12x4x9)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 3 && std::strcmp(argv[1], "--write") == 0) {
      write_all(argv[2]);
      return 0;
    }
    if (argc == 3 && std::strcmp(argv[1], "--side") == 0) return run_side(argv[2]);
  } catch (const std::exception& e) {
    std::cerr << "numerics_bench: " << e.what() << "\n";
    return 1;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
