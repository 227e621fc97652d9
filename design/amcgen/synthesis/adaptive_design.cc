#include "amcgen/synthesis/adaptive_design.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <nlopt.hpp>
#include <sstream>

#include "amcgen/model/json_eigen.h"
#include "amcgen/synthesis/adaptive_analysis.h"
#include "amcgen/numerics/disk_margin.h"
#include "amcgen/numerics/lyapunov.h"
#include "amcgen/numerics/structure.h"
#include "amcgen/synthesis/disturbance_bound.h"
#include "amcgen/synthesis/inner_loop.h"

namespace amcgen {
namespace {

using Eigen::MatrixXd;

std::vector<double> poly_mul(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  return c;
}

FilterChannels spec_filter(const Spec& spec) {
  FilterChannels f;
  f.num = spec.adaptive.filter_num;
  f.den = spec.adaptive.filter_den;
  return f;
}

FilterChannels uniform_filter(int order, double w, double zeta, int m) {
  const auto [num, den] = lowpass(order, w, zeta);
  FilterChannels f;
  for (int i = 0; i < m; ++i) {
    f.num.push_back(num);
    f.den.push_back(den);
  }
  return f;
}

// The filter order each channel needs so that C H_b^-1 is proper: the largest relative degree of H_b
// (H_b^-1's rows differentiate up to that order wherever Dec^-1 couples the channel to that output).
int required_order(const std::vector<int>& r) {
  int o = 1;
  for (int ri : r) o = std::max(o, ri);
  return o;
}

constexpr const char* kDiscreteMethod =
    "exact zero-order-hold predictor (16), adaptive law (18) stepped with the newest error";

// Step 1's check: A_bc = A_b - B_b K Hurwitz. Every later step of the adaptive design needs it: P of
// eq. (21) is positive definite, and the L1 norms of (23b), (23c) and the bounds are finite, only then.
Condition stabilising_check(const Eigen::MatrixXd& A_bc) {
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<MatrixXd>(A_bc, false).eigenvalues();
  std::string unstable;
  int count = 0;
  for (Eigen::Index i = 0; i < lambda.size(); ++i)
    if (lambda(i).real() >= 0.0) {
      unstable += fmt::format("{}{:.4g}{:+.4g}i", count ? ", " : "", lambda(i).real(), lambda(i).imag());
      ++count;
    }
  const double sa = spectral_abscissa(A_bc);
  return {"inner loop stabilises A_b - B_b K",
          "all",
          count == 0,
          count == 0
              ? fmt::format("every eigenvalue of A_bc has Re < 0 (spectral abscissa {:.4g})", sa)
              : fmt::format("A_bc has {} eigenvalue(s) with Re >= 0: {}; the inner loop u_b = -K eta_b must make "
                            "A_b - B_b K Hurwitz (choose another K, or method lqr)",
                            count, unstable),
          std::nullopt,
          std::nullopt};
}

// The steps that need A_bc Hurwitz, reported as not run (their figures NaN: null in design.json).
void not_run(AdaptiveDesign& d, const Spec& spec) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  d.P_residual = d.l1.eta_tilde_bound = nan;
  d.discrete.rate_hz = spec.implementation.rate_hz;
  d.discrete.method = kDiscreteMethod;
  d.discrete.spectral_radius = d.discrete.gamma_max = d.discrete.euler_spectral_radius = nan;
  d.discrete.time_delay_margin_s = nan;
  const std::string why = "not run: A_bc is not Hurwitz (inner loop stabilises A_b - B_b K fails)";
  d.checks.push_back({"Lyapunov equation (21), conditions (23), bounds (29)-(35)", "all", false,
                      why + ": P of eq. (21) is positive definite and the L1 norms are finite only for a Hurwitz A_bc",
                      std::nullopt, std::nullopt});
  d.checks.push_back({"discrete adaptation stable", "all", false, why, std::nullopt, std::nullopt});
  d.pass = false;
}

std::string radius_text(double rho) { return std::isfinite(rho) ? fmt::format("{:.6f}", rho) : "not finite"; }

// What a design is for: the report (every figure), or a search's feasibility test, which needs only
// the verdict (auto_filter's: some 40 candidate filters, where the time-delay margin took 90 % of
// the time).
enum class Purpose { report, verdict };

// Step 7's checks of the sampled law: its linearised error dynamics at the spec's Gamma, and the
// time-delay margin of the sampled loop, which exists only when that loop is stable (a Gamma far
// beyond gamma_max, 1e300 say, overflows the loop's matrices: no margin to compute).
void discrete_checks(AdaptiveDesign& d, const Spec& spec, Purpose purpose) {
  const DiscreteCheck& c = d.discrete;
  const std::string verdict =
      c.stable ? "< 1" : fmt::format(">= 1: UNSTABLE; adaptive.gamma must be below {:.4g}", c.gamma_max);
  d.checks.push_back(
      {"discrete adaptation stable", "all", c.stable,
       fmt::format("at {} Hz with Gamma = {}: spectral radius {} of the linearised error dynamics ({}); "
                   "stable for Gamma < {:.4g}. Naive explicit Euler of (16) and (18) would have spectral "
                   "radius {}{}",
                   c.rate_hz, d.Gamma, radius_text(c.spectral_radius), verdict, c.gamma_max,
                   radius_text(c.euler_spectral_radius), c.euler_spectral_radius >= 1.0 ? " (unstable: refused)" : ""),
       std::nullopt, std::nullopt});
  // For a verdict the margin matters only when it is required and every check before it holds.
  const bool decided = std::any_of(d.checks.begin(), d.checks.end(), [](const auto& k) { return !k.holds; });
  const bool margin =
      c.stable && (purpose == Purpose::report || (spec.requirements.time_delay_margin_s && !decided));
  d.discrete.time_delay_margin_s = margin ? time_delay_margin(*d.law, spec.hover_model.A, spec.hover_model.B)
                                          : std::numeric_limits<double>::quiet_NaN();
  if (!spec.requirements.time_delay_margin_s) return;
  const double req = *spec.requirements.time_delay_margin_s;
  if (!c.stable) {
    d.checks.push_back(
        {"time-delay margin", "all", false,
         fmt::format("not run: the sampled adaptive loop is unstable without delay (required {} s)", req), std::nullopt,
         std::nullopt});
    return;
  }
  d.checks.push_back({"time-delay margin", "all", d.discrete.time_delay_margin_s >= req,
                      fmt::format("the sampled adaptive loop, opened at the plant input one channel at a time, "
                                  "tolerates {:.4g} s of delay (required {} s)",
                                  d.discrete.time_delay_margin_s, req),
                      std::nullopt, std::nullopt});
}

void finish(AdaptiveDesign& d, const Spec& spec, Purpose purpose) {
  d.checks.insert(d.checks.end(), d.l1.conditions.begin(), d.l1.conditions.end());
  const double Ts = 1.0 / spec.implementation.rate_hz;
  d.discrete.rate_hz = spec.implementation.rate_hz;
  d.discrete.method = kDiscreteMethod;
  d.discrete.euler_spectral_radius = euler_spectral_radius(d.A_bc, d.P, d.Gamma, Ts, d.k_sp);
  if (d.l1.CK && d.l1.CF) {
    d.law = make_adaptive_law(d.K, d.A_bc, d.B_bc, d.P, d.Gamma, d.M, d.epsilon_mu, d.k_sp, *d.l1.CK, *d.l1.CF,
                              d.outputs, Ts);
    d.discrete.spectral_radius = adaptation_spectral_radius(*d.law, d.Gamma);
    d.discrete.stable = d.discrete.spectral_radius < 1.0;
    d.discrete.gamma_max = adaptation_gamma_max(*d.law);
    discrete_checks(d, spec, purpose);
  } else {
    d.checks.push_back({"discrete adaptation stable", "all", false,
                        "the control law (22) cannot be formed (K_des or C F missing): nothing to discretise",
                        std::nullopt, std::nullopt});
  }
  d.pass = true;
  for (const auto& c : d.checks) d.pass = d.pass && c.holds;
}

AdaptiveDesign design_with(const Spec& spec, const FilterChannels& filter, const std::vector<std::string>& outputs,
                           const DisturbanceBound& bound, const MatrixXd& K, Purpose purpose = Purpose::report) {
  AdaptiveDesign d;
  d.spec_file = spec.file;
  d.spec_name = spec.name;
  d.states = spec.hover_model.states;
  d.inputs = spec.hover_model.inputs;
  d.outputs = outputs;
  HoverModel hm = spec.hover_model;
  hm.outputs = outputs;
  const auto n = hm.A.rows(), m = hm.B.cols();
  d.K = K;
  d.A_bc = hm.A - hm.B * K;
  d.B_bc = hm.B;
  d.C_b = output_matrix(hm);
  const StateSpace closed = make_state_space(d.A_bc, d.B_bc, d.C_b, MatrixXd::Zero(d.C_b.rows(), m));
  d.M = bound.M;
  d.M_raw = bound.max_norm;
  d.q_worst = bound.q_worst;
  d.identified_on = to_string(spec.hover_model.identified_on);
  d.Gamma = spec.adaptive.gamma;
  d.epsilon_mu = spec.adaptive.epsilon_mu;
  d.k_sp = spec.adaptive.predictor_gain;
  d.filter = filter;
  d.checks.push_back(stabilising_check(d.A_bc));
  d.stabilising = d.checks.back().holds;
  if (!d.stabilising) not_run(d, spec);
  d.relative_degrees = relative_degrees(closed);
  try {
    d.decoupling = decoupling_matrix(closed);
  } catch (const std::exception&) {
  }
  d.zeros = transmission_zeros(closed);
  const DesiredGain kd = desired_gain(closed, outputs);
  d.K_des = kd.K_des;
  d.K_des_why = kd.K_des ? "H_b(0) is invertible" : kd.why;
  if (!d.stabilising) return d;
  const LyapunovResult ly = solve_continuous_lyapunov(d.A_bc, MatrixXd::Identity(n, n));
  d.P = ly.X;
  d.P_residual = ly.residual;
  d.l1 = check_l1_conditions(closed, d.K_des, filter, d.P, d.Gamma, d.M, d.inputs, d.outputs);
  finish(d, spec, purpose);
  return d;
}

// filter: auto: the widest common bandwidth (w, zeta) with every check passing, by NLopt on
// -w subject to the checks (a bounded derivative-free search over the feasible set).
FilterChannels auto_filter(const Spec& spec, const std::vector<std::string>& outputs, const DisturbanceBound& bound,
                           const MatrixXd& K) {
  HoverModel hm = spec.hover_model;
  hm.outputs = outputs;
  const StateSpace closed = make_state_space(hm.A - hm.B * K, hm.B, output_matrix(hm),
                                             MatrixXd::Zero(static_cast<Eigen::Index>(outputs.size()), hm.B.cols()));
  const int order = required_order(relative_degrees(closed));
  const int m = static_cast<int>(hm.B.cols());
  // The discrete filter must stay well below Nyquist: w <= 2 pi rate / 20 keeps its ZOH phase lag
  // under ~10 deg at the corner.
  const double w_max = 2.0 * M_PI * spec.implementation.rate_hz / 20.0;
  auto feasible = [&](double w, double z) {
    try {
      return design_with(spec, uniform_filter(order, w, z, m), outputs, bound, K, Purpose::verdict).pass;
    } catch (const std::exception&) {
      return false;
    }
  };
  double best_w = 0.0, best_z = 0.7;
  // Coarse scan then NLopt's bounded local search on the feasible boundary.
  for (double w = 1.0; w <= w_max; w *= 1.5)
    if (feasible(w, 0.7)) best_w = w;
  if (best_w > 0.0) {
    nlopt::opt opt(nlopt::LN_COBYLA, 2);
    opt.set_lower_bounds({best_w, 0.4});
    opt.set_upper_bounds({std::min(w_max, 1.5 * best_w), 1.0});
    opt.set_maxeval(30);
    opt.set_xtol_rel(1e-3);
    std::function<bool(double, double)> test = feasible;
    opt.set_max_objective(
        [](const std::vector<double>& x, std::vector<double>&, void* data) {
          auto& f = *static_cast<std::function<bool(double, double)>*>(data);
          return f(x[0], x[1]) ? x[0] : 0.0;
        },
        &test);
    std::vector<double> x = {best_w, 0.7};
    double val = 0.0;
    try {
      opt.optimize(x, val);
      if (val > best_w) {
        best_w = x[0];
        best_z = x[1];
      }
    } catch (const std::exception&) {
    }
  }
  return uniform_filter(order, best_w > 0.0 ? best_w : 1.0, best_z, m);
}

}  // namespace

std::pair<std::vector<double>, std::vector<double>> lowpass(int order, double w, double zeta) {
  std::vector<double> den = {1.0};
  int k = order;
  if (k % 2 == 1) {
    den = poly_mul(den, {1.0, w});
    --k;
  }
  for (; k > 0; k -= 2) den = poly_mul(den, {1.0, 2.0 * zeta * w, w * w});
  return {{std::pow(w, order)}, den};
}

AdaptiveDesign design_adaptive(const Spec& spec) {
  const MatrixXd K = inner_loop_gain(spec);
  const DisturbanceBound bound = disturbance_bound(spec);
  FilterChannels filter;
  bool tuned = false;
  if (spec.adaptive.filter_auto) {
    filter = auto_filter(spec, spec.hover_model.outputs, bound, K);
    tuned = true;
  } else {
    filter = spec_filter(spec);
  }
  AdaptiveDesign d = design_with(spec, filter, spec.hover_model.outputs, bound, K);
  d.filter_tuned = tuned;
  // The inner loop's margins at the plant input (Fig. 5) against the requirement.
  const InnerClosedLoop loop = inner_closed_loop(spec, K);
  const DiskMarginReport dm = disk_margins(loop.plant, K);
  const bool gain_ok = dm.multiloop.gain_db >= spec.requirements.disk_margin.gain_db;
  const bool phase_ok = dm.multiloop.phase_deg >= spec.requirements.disk_margin.phase_deg;
  d.margins = {{"multiloop", {{"alpha", dm.multiloop.alpha}, {"gain_db", dm.multiloop.gain_db},
                              {"phase_deg", dm.multiloop.phase_deg}, {"omega", to_json_number(dm.multiloop.omega)}}},
               {"required", {{"gain_db", spec.requirements.disk_margin.gain_db},
                             {"phase_deg", spec.requirements.disk_margin.phase_deg}}}};
  nlohmann::json lat = nlohmann::json::array();
  for (const auto& l : dm.loop_at_a_time)
    lat.push_back({{"alpha", l.alpha}, {"gain_db", l.gain_db}, {"phase_deg", l.phase_deg}});
  d.margins["loop_at_a_time"] = lat;
  d.checks.push_back({"inner-loop multiloop disk margin", "all", gain_ok && phase_ok,
                      fmt::format("+-{:.2f} dB and +-{:.1f} deg at the plant input (required {} dB, {} deg){}",
                                  dm.multiloop.gain_db, dm.multiloop.phase_deg, spec.requirements.disk_margin.gain_db,
                                  spec.requirements.disk_margin.phase_deg,
                                  d.stabilising ? "" : ": the nominal inner loop is unstable, so it has no margin"),
                      std::nullopt, std::nullopt});
  if (spec.requirements.spectral_abscissa_max) {
    const double sa = spectral_abscissa(d.A_bc);
    d.checks.push_back({"inner-loop spectral abscissa", "all", sa <= *spec.requirements.spectral_abscissa_max,
                        fmt::format("max Re lambda(A_bc) = {:.4f} (required <= {})", sa,
                                    *spec.requirements.spectral_abscissa_max),
                        std::nullopt, std::nullopt});
  }
  d.pass = true;
  for (const auto& c : d.checks) d.pass = d.pass && c.holds;
  return d;
}

std::optional<AdaptiveDesign> propose_fix(const Spec& spec, std::string* what) {
  const MatrixXd K = inner_loop_gain(spec);
  const DisturbanceBound bound = disturbance_bound(spec);
  // Keep the spec's choices where they are not the problem: first its outputs with a filter of the
  // order the relative degrees need, then output sets that replace a rate by the angle it integrates.
  std::vector<std::vector<std::string>> candidates = {spec.hover_model.outputs};
  std::vector<std::string> swapped = spec.hover_model.outputs;
  for (auto& o : swapped) {
    if (o == "r") o = "psi";
    if (o == "p") o = "phi";
    if (o == "q") o = "theta";
  }
  if (swapped != spec.hover_model.outputs) candidates.push_back(swapped);
  for (const auto& outs : candidates) {
    try {
      const FilterChannels f = auto_filter(spec, outs, bound, K);
      AdaptiveDesign d = design_with(spec, f, outs, bound, K);
      if (d.pass) {
        if (what) {
          std::string o;
          for (const auto& s : outs) o += (o.empty() ? "" : ", ") + s;
          *what = fmt::format("outputs [{}] with C(s) of order {} (w = {:.3g} rad/s): every condition holds", o,
                              static_cast<int>(f.den[0].size()) - 1, std::pow(f.num[0][0], 1.0 / (static_cast<double>(f.den[0].size()) - 1)));
        }
        return d;
      }
    } catch (const std::exception&) {
    }
  }
  return std::nullopt;
}

nlohmann::json design_json(const AdaptiveDesign& d) {
  nlohmann::json j;
  j["spec"] = {{"file", d.spec_file}, {"name", d.spec_name}};
  j["states"] = d.states;
  j["inputs"] = d.inputs;
  j["outputs"] = d.outputs;
  j["inner_loop"] = {{"K", to_json(d.K)}};
  j["closed_loop"] = {{"A_bc", to_json(d.A_bc)}, {"B_bc", to_json(d.B_bc)}, {"C_b", to_json(d.C_b)}};
  j["lyapunov"] = {{"P", to_json(d.P)}, {"residual", d.P_residual}};
  j["disturbance_bound"] = {{"M", d.M}, {"max_norm", d.M_raw}, {"q_worst", to_json_vector(d.q_worst)},
                            {"identified_on", d.identified_on}};
  j["adaptive"] = {{"gamma", d.Gamma}, {"epsilon_mu", d.epsilon_mu}, {"predictor_gain", d.k_sp}};
  j["structure"] = {{"relative_degrees", d.relative_degrees}, {"decoupling", to_json(d.decoupling)},
                    {"zeros", to_json(d.zeros)}};
  nlohmann::json ch = nlohmann::json::array();
  for (std::size_t i = 0; i < d.filter.num.size(); ++i) ch.push_back({{"num", d.filter.num[i]}, {"den", d.filter.den[i]}});
  j["filter"] = {{"channels", ch}, {"tuned", d.filter_tuned}};
  j["K_des"] = d.K_des ? to_json(*d.K_des) : nlohmann::json();
  j["K_des_why"] = d.K_des_why;
  nlohmann::json conds = nlohmann::json::array();
  for (const auto& c : d.checks) {
    nlohmann::json cj{{"name", c.name}, {"channel", c.channel}, {"holds", c.holds}, {"why", c.why}};
    if (c.l1_lower) cj["l1"] = {{"lower", *c.l1_lower}, {"upper", *c.l1_upper}};
    conds.push_back(cj);
  }
  j["conditions"] = conds;
  j["bounds"] = {{"eta_tilde_29", to_json_number(d.l1.eta_tilde_bound)},
                 {"zeta_gain_32", d.l1.bound_32_zeta_gain ? nlohmann::json(*d.l1.bound_32_zeta_gain) : nlohmann::json()},
                 {"mu_gain_32", d.l1.bound_32_mu_gain ? nlohmann::json(*d.l1.bound_32_mu_gain) : nlohmann::json()},
                 {"state_error_34", d.l1.bound_34 ? nlohmann::json(*d.l1.bound_34) : nlohmann::json()},
                 {"input_error_35", d.l1.bound_35 ? nlohmann::json(*d.l1.bound_35) : nlohmann::json()}};
  j["margins"] = d.margins;
  j["discrete"] = {{"rate_hz", d.discrete.rate_hz},       {"spectral_radius", d.discrete.spectral_radius},
                   {"stable", d.discrete.stable},          {"gamma_max", to_json_number(d.discrete.gamma_max)},
                   {"euler_spectral_radius", d.discrete.euler_spectral_radius}, {"method", d.discrete.method},
                   {"time_delay_margin_s", to_json_number(d.discrete.time_delay_margin_s)}};
  if (d.law) {
    const AdaptiveLaw& L = *d.law;
    auto ss = [](const StateSpace& s) {
      return nlohmann::json{{"A", to_json(s.A)}, {"B", to_json(s.B)}, {"C", to_json(s.C)}, {"D", to_json(s.D)}, {"Ts", s.Ts}};
    };
    j["implementation"] = {{"Ts", L.Ts}, {"Phi", to_json(MatrixXd(L.Phi))}, {"G_u", to_json(MatrixXd(L.G_u))},
                           {"G_mu", to_json(MatrixXd(L.G_mu))}, {"G_eta", to_json(MatrixXd(L.G_eta))},
                           {"CK_d", ss(filter_state_space(L.CK_d, L.Ts))},
                           {"CF_d", ss(filter_state_space(L.CF_d, L.Ts))},
                           {"outer_loop", {{"K_p", to_json_vector(L.outer.K_p)}, {"K_d", to_json_vector(L.outer.K_d)},
                                           {"K_psi", L.outer.K_psi}}}};
  }
  j["verdict"] = d.pass ? "pass" : "fail";
  return j;
}

std::string design_markdown(const AdaptiveDesign& d, const std::optional<AdaptiveDesign>& proposal,
                            const std::string& proposal_what) {
  std::ostringstream md;
  auto mat = [&](const MatrixXd& M) {
    std::ostringstream s;
    s << "```\n" << M.format(Eigen::IOFormat(5, 0, "  ", "\n", "", "")) << "\n```\n";
    return s.str();
  };
  std::string outs;
  for (const auto& o : d.outputs) outs += (outs.empty() ? "" : ", ") + o;
  md << "# Adaptive flight controller design: " << d.spec_name << "\n\n";
  md << "Spec: `" << d.spec_file << "`. Verdict: **" << (d.pass ? "PASS" : "FAIL") << "**.\n\n";
  md << "## Inner loop and closed loop (eq. (15))\n\nu_b = -K eta_b + u_ad with\n\n" << mat(d.K);
  md << "\nOutputs zeta_b = [" << outs << "]; relative degrees of H_b(s):";
  for (int r : d.relative_degrees) md << " " << r;
  md << ". Transmission zeros: " << (d.zeros.size() == 0 ? "none" : "") << "\n";
  for (Eigen::Index i = 0; i < d.zeros.size(); ++i) md << fmt::format(" {:.4g}{:+.4g}j", d.zeros(i).real(), d.zeros(i).imag());
  md << "\n\n## Lyapunov matrix (eq. (21))\n\n";
  if (d.stabilising)
    md << "P_bc (relative residual " << fmt::format("{:.2e}", d.P_residual) << "):\n\n" << mat(d.P);
  else
    md << "Not computed: A_bc is not Hurwitz, so A_bc^T P + P A_bc = -I has no positive definite solution.\n";
  md << fmt::format("\n## Disturbance bound\n\nM = {:.4f} (= 1.2 x {:.4f}, the largest |mu_m| with the joints at maximum "
                    "acceleration; worst pose q = [{}] rad).\n\n",
                    d.M, d.M_raw, [&] {
                      std::string s;
                      for (Eigen::Index i = 0; i < d.q_worst.size(); ++i) s += fmt::format("{}{:.3f}", i ? ", " : "", d.q_worst(i));
                      return s;
                    }());
  md << "## K_des (eq. (22))\n\n" << (d.K_des ? mat(*d.K_des) : std::string("does not exist: ") + d.K_des_why + "\n") << "\n";
  md << "## Filter C(s)\n\n";
  for (std::size_t i = 0; i < d.filter.num.size(); ++i) {
    std::string num, den;
    for (double c : d.filter.num[i]) num += fmt::format("{}{:.6g}", num.empty() ? "" : " ", c);
    for (double c : d.filter.den[i]) den += fmt::format("{}{:.6g}", den.empty() ? "" : " ", c);
    md << fmt::format("- channel {} ({}): num [{}], den [{}]\n", i + 1, i < d.inputs.size() ? d.inputs[i] : "", num, den);
  }
  md << (d.filter_tuned ? "\n(tuned by the design step: widest bandwidth with every check holding)\n" : "") << "\n";
  md << "## Conditions\n\n| condition | channel | holds | why |\n|---|---|---|---|\n";
  for (const auto& c : d.checks) md << "| " << c.name << " | " << c.channel << " | " << (c.holds ? "yes" : "**no**") << " | " << c.why << " |\n";
  md << "\n## Bounds\n\n";
  if (!d.stabilising) md << "Not computed: they need A_bc Hurwitz.\n";
  if (d.stabilising)
    md << fmt::format("- (29) ||eta_tilde|| <= sqrt(4 M^2 / (lambda_min(P) Gamma)) = {:.4g}\n", d.l1.eta_tilde_bound);
  if (d.l1.bound_32_zeta_gain) md << fmt::format("- (32) ||eta_r|| <= {:.4g} ||zeta_d|| + {:.4g} M\n", *d.l1.bound_32_zeta_gain, d.l1.bound_32_mu_gain.value_or(NAN));
  if (d.l1.bound_34) md << fmt::format("- (34) ||eta_r - eta|| <= {:.4g}\n", *d.l1.bound_34);
  if (d.l1.bound_35) md << fmt::format("- (35) ||u_r - u_ad|| <= {:.4g}\n", *d.l1.bound_35);
  md << "\n## Discrete implementation\n\n" << fmt::format(
      "At {} Hz: {}. The predictor's error feedback k_sp = {} 1/s (eq. (16) with -k_sp (eta_hat - eta); 0 is "
      "the paper's predictor, whose estimation modes are nearly undamped). Spectral radius of the linearised "
      "error dynamics {:.6f} ({}), largest stable Gamma {:.4g}; a naive explicit-Euler discretisation of (16) "
      "and (18) would have spectral radius {:.6f}.\n",
      d.discrete.rate_hz, d.discrete.method, d.k_sp, d.discrete.spectral_radius,
      d.discrete.stable ? "stable" : "UNSTABLE", d.discrete.gamma_max, d.discrete.euler_spectral_radius);
  md << "\n## Inner-loop disk margins\n\n```\n" << d.margins.dump(2) << "\n```\n";
  if (!d.pass) {
    md << "\n## Proposal\n\n";
    if (proposal) {
      md << proposal_what << ".\n\n| condition | channel | holds | why |\n|---|---|---|---|\n";
      for (const auto& c : proposal->checks)
        md << "| " << c.name << " | " << c.channel << " | " << (c.holds ? "yes" : "**no**") << " | " << c.why << " |\n";
    } else {
      md << "No passing output choice and filter was found.\n";
    }
  }
  return md.str();
}

}  // namespace amcgen
