// libFuzzer target over a generated package's amc_step (issue 12, item 5): arbitrary input sequences,
// NaN and +-Inf included, through the compiled step with AddressSanitizer and UndefinedBehaviorSanitizer.
// Every step must return finite commands within their limits (|u_b| <= 1, |tau_i| <= tau_max_i), refuse a
// non-finite input (AMC_STATUS_NON_FINITE_INPUT) and keep mu_hat within the projection's bound M; a
// violation aborts with the values. Built by tests/cli/fuzz.sh with the package's limits:
//   -DAMC_FUZZ_TAU_MAX=4.1,4.1,4.1 -DAMC_FUZZ_M=15.6 -DAMC_FUZZ_MU0=10 -DAMC_FUZZ_NMU=9 -DAMC_FUZZ_FLAGS=40,41,42,43
// Input bytes, per step: one byte per input (codes 0-5 are NaN, +Inf, -Inf, 0, +1e30, -1e30; others map
// linearly onto [-20, 20], a little beyond every declared range), then the next step; a short input is
// read cyclically.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "amc/controller.hpp"

namespace {

constexpr double kTauMax[] = {AMC_FUZZ_TAU_MAX};
constexpr int kFlags[] = {AMC_FUZZ_FLAGS};
constexpr int kNTau = sizeof kTauMax / sizeof kTauMax[0];
// mu_hat after the radial clip: M up to the rounding of the clip's scale and product, and at most
// M (1 + 2^-10), where the step's guard drops a larger estimate (controller_program.cc, adaptive_law).
// A 6-minute run found fixed32 at M (1 + 4.5e-4) past its narrowed formats: inside the guard.
constexpr double kMuSlack = 1.0 / 1024.0;

[[noreturn]] void fail(const char* what, int i, double v, double limit) {
  std::fprintf(stderr, "step_fuzz: %s [%d] = %.17g (limit %.17g)\n", what, i, v, limit);
  std::abort();
}

double decode(std::uint8_t b) {
  switch (b) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return 0.0;
    case 4: return 1e30;
    case 5: return -1e30;
    default: return (static_cast<double>(b) - 130.0) / 125.0 * 20.0;
  }
}

bool is_flag(int i) {
  for (int f : kFlags)
    if (f == i) return true;
  return false;
}

void check_step(const amc_state& s, const double* in, const double* out, std::uint32_t status) {
  bool finite_in = true;
  for (int i = 0; i < AMC_N_INPUTS; ++i) finite_in = finite_in && std::isfinite(in[i]);
  if (!finite_in && !(status & AMC_STATUS_NON_FINITE_INPUT)) fail("non-finite input not refused, status", 0, status, 0);
  for (int o = 0; o < AMC_N_OUTPUTS; ++o) {
    const double limit = o < AMC_N_OUTPUTS - kNTau ? 1.0 : kTauMax[o - (AMC_N_OUTPUTS - kNTau)];
    if (!std::isfinite(out[o]) || std::fabs(out[o]) > limit) fail("output", o, out[o], limit);
  }
  double x[AMC_N_STATES];
  amc_state_get_f64(&s, x);
  double mu2 = 0.0;
  for (int k = 0; k < AMC_FUZZ_NMU; ++k) mu2 += x[AMC_FUZZ_MU0 + k] * x[AMC_FUZZ_MU0 + k];
  if (!(std::sqrt(mu2) <= AMC_FUZZ_M * (1.0 + kMuSlack))) fail("|mu_hat|", 0, std::sqrt(mu2), AMC_FUZZ_M);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  amc_state s;
  amc_init(&s);
  double in[AMC_N_INPUTS], out[AMC_N_OUTPUTS];
  // At least one step; a short input is read cyclically.
  const std::size_t steps = size / AMC_N_INPUTS > 0 ? size / AMC_N_INPUTS : 1;
  for (std::size_t k = 0; k < steps; ++k) {
    for (int i = 0; i < AMC_N_INPUTS; ++i) {
      const std::uint8_t b = data[(k * AMC_N_INPUTS + static_cast<std::size_t>(i)) % size];
      in[i] = is_flag(i) ? static_cast<double>(b & 1u) : decode(b);
    }
    std::uint32_t status = 0;
    amc_step_f64(&s, in, out, &status);
    check_step(s, in, out, status);
  }
  return 0;
}
