#include "amcgen/synthesis/l1_conditions.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "amcgen/numerics/l1_norm.h"
#include "amcgen/numerics/polynomial_ss.h"
#include "amcgen/numerics/structure.h"

namespace amcgen {
namespace {

using Eigen::MatrixXd;

std::string name_of(const std::vector<std::string>& names, std::size_t i, const char* fallback) {
  return i < names.size() ? names[i] : fmt::format("{}{}", fallback, i + 1);
}

// Relative degree of a SISO num/den (leading zeros of num ignored).
int tf_relative_degree(const std::vector<double>& num, const std::vector<double>& den) {
  std::size_t a = 0, b = 0;
  while (a < num.size() && num[a] == 0.0) ++a;
  while (b < den.size() && den[b] == 0.0) ++b;
  if (a == num.size()) return std::numeric_limits<int>::max();
  return static_cast<int>(den.size() - b) - static_cast<int>(num.size() - a);
}

Condition l1_condition(const std::string& name, const std::string& channel, const StateSpace& sys,
                       const std::string& what) {
  Condition c{name, channel, false, "", std::nullopt, std::nullopt};
  // A pole this close to the imaginary axis relative to ||A|| is a structural one perturbed by the
  // realisation's round-off (e.g. the inverse of a zero at s = 0, moved by cancellations of size
  // cond(T) eps ||A||): 1e-6 ||A|| is above that and far below any physical decay rate of these loops.
  const Eigen::VectorXcd p = poles(sys);
  Eigen::Index worst = 0;
  const double sa = p.size() ? p.real().maxCoeff(&worst) : -1.0;
  const double margin = 1e-6 * std::max(1.0, sys.A.norm());
  if (sa > -margin) {
    c.why = fmt::format("{} is {} (pole {:.4g}{:+.4g}j): its L1 norm is infinite", what,
                        sa > margin ? "unstable" : "not asymptotically stable", p(worst).real(), p(worst).imag());
    return c;
  }
  const L1Bracket b = l1_norm(sys);
  c.holds = true;
  c.l1_lower = b.lower;
  c.l1_upper = b.upper;
  c.why = fmt::format("{} is proper and stable; its L1 norm is in [{:.6g}, {:.6g}]", what, b.lower, b.upper);
  return c;
}

// (23a), structurally per channel: c_i(s) strictly proper, stable, c_i(0) = 1. Returns the
// relative degrees rho_i.
std::vector<int> filter_conditions(const FilterChannels& filter, std::size_t m,
                                   const std::vector<std::string>& in_names, std::vector<Condition>& conds) {
  std::vector<int> rho(m, 0);
  for (std::size_t i = 0; i < m; ++i) {
    const std::string ch = name_of(in_names, i, "u");
    const auto& num = filter.num[i];
    const auto& den = filter.den[i];
    rho[i] = tf_relative_degree(num, den);
    conds.push_back({"(23a) C(s) strictly proper", ch, rho[i] >= 1,
                     fmt::format("c_{}(s) has relative degree {}{}", i + 1, rho[i],
                                 rho[i] >= 1 ? "" : ": not strictly proper"),
                     std::nullopt, std::nullopt});
    const StateSpace ci = transfer_function(num, den);
    const bool st = is_stable(ci);
    conds.push_back({"(23a) C(s) stable", ch, st,
                     st ? "all poles in the open left half plane" : "c_i(s) has a pole in the closed right half plane",
                     std::nullopt, std::nullopt});
    const double dc = freqresp(ci, 0.0)(0, 0).real();
    const bool unit = std::abs(dc - 1.0) <= 64 * std::numeric_limits<double>::epsilon() * (1.0 + std::abs(dc));
    conds.push_back(
        {"(23a) C(0) = I", ch, unit, fmt::format("c_{}(0) = {:.12g}", i + 1, dc), std::nullopt, std::nullopt});
  }
  return rho;
}

// H_b minimum phase: its transmission zeros (listed in *zeros_text) in the open left half plane.
bool minimum_phase_condition(const StateSpace& closed, std::string& zeros_text, std::vector<Condition>& conds) {
  const Eigen::VectorXcd z = transmission_zeros(closed);
  const bool mp = is_minimum_phase(closed);
  std::string& zs = zeros_text;
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    zs += fmt::format("{}{:.4g}{:+.4g}j", zs.empty() ? "" : ", ", z(i).real(), z(i).imag());
  }
  conds.push_back({"H_b(s) minimum phase", "all", mp,
                   z.size() == 0 ? "H_b(s) has no finite transmission zeros: H_b^-1(s) is a polynomial matrix"
                                 : fmt::format("transmission zeros {}{}", zs,
                                               mp ? " (open left half plane)"
                                                  : ": one is on or right of the imaginary axis (within round-off), so "
                                                    "H_b^-1 is not stable"),
                   std::nullopt, std::nullopt});
  return mp;
}

// "u r=3, v r=3, ...": the relative degrees r_j of H_b's outputs.
std::string output_degrees(const std::vector<int>& r, const std::vector<std::string>& out_names) {
  std::string s;
  for (std::size_t j = 0; j < r.size(); ++j)
    s += fmt::format("{}{} r={}", j ? ", " : "", name_of(out_names, j, "y"), r[j]);
  return s;
}

// (23b) per row: row i of the exact product C H_b^-1 proper, decided from its polynomial part.
void filter_inverse_row_conditions(const StateSpace& closed, const PolynomialSS& CH, const std::vector<int>& rho,
                                   const std::vector<std::string>& in_names,
                                   const std::vector<std::string>& out_names, std::vector<Condition>& conds) {
  const auto m = closed.inputs();
  const std::vector<int> r = relative_degrees(closed);
  std::vector<int> all;
  for (int j = 0; j < m; ++j) all.push_back(j);
  for (std::size_t i = 0; i < static_cast<std::size_t>(m); ++i) {
    PolynomialSS row = CH;
    row.sp = subsystem(CH.sp, {static_cast<int>(i)}, all);
    for (auto& Pk : row.poly) Pk = Eigen::MatrixXd(Pk.row(static_cast<Eigen::Index>(i)));
    const ProperResult rp = to_proper(row, false);
    const std::string ch = name_of(in_names, i, "u");
    conds.push_back({"(23b) C(s) H_b^-1(s) proper", ch, rp.proper,
                     rp.proper ? fmt::format("row {} of C H_b^-1 is {} (c_{} has relative degree {}, H_b's outputs {})",
                                             i + 1, rp.strictly_proper ? "strictly proper" : "proper", i + 1, rho[i],
                                             output_degrees(r, out_names))
                               : fmt::format("row {} of C H_b^-1 grows like s^{}: c_{} has relative degree {} but "
                                             "H_b^-1 differentiates up to {} times; raise the filter's order",
                                             i + 1, rp.degree, i + 1, rho[i], rho[i] + rp.degree),
                     std::nullopt, std::nullopt});
  }
}

// (23b) as a whole: ||C H_b^-1||_L1 finite, and the L1 norms of C H_b^-1 C_b and
// H_bu_eta C H_b^-1 C_b for the bounds (34), (35).
void filter_inverse_norm_condition(const StateSpace& closed, const ProperResult& CHp, bool mp,
                                   const std::string& nmp_why, L1Analysis& out) {
  const auto n = closed.states(), m = closed.inputs();
  if (CHp.proper && !mp) {
    out.conditions.push_back({"(23b) ||C(s) H_b^-1(s)||_L1 finite", "all", false, nmp_why, std::nullopt, std::nullopt});
  } else if (CHp.proper) {
    out.conditions.push_back(l1_condition("(23b) ||C(s) H_b^-1(s)||_L1 finite", "all", CHp.sys, "C(s) H_b^-1(s)"));
    const StateSpace Cb = static_gain(closed.C);
    const StateSpace CHCb = series(Cb, CHp.sys);
    out.l1_CHinvCb = is_stable(CHCb) ? std::optional<double>(l1_norm(CHCb).upper) : std::nullopt;
    const StateSpace Hu = make_state_space(closed.A, closed.B, MatrixXd::Identity(n, n), MatrixXd::Zero(n, m));
    const StateSpace HuCHCb = series(CHCb, Hu);
    out.l1_HuCHinvCb = is_stable(HuCHCb) ? std::optional<double>(l1_norm(HuCHCb).upper) : std::nullopt;
  } else {
    out.conditions.push_back({"(23b) ||C(s) H_b^-1(s)||_L1 finite", "all", false,
                              "C H_b^-1 is improper: the L1 norm of an improper system is infinite (not integrated)",
                              std::nullopt, std::nullopt});
  }
}

// (23c): C F realised as one proper system, then ||H_beta (I - B C F)||_L1 finite.
void disturbance_condition(const StateSpace& closed, const PolynomialSS& CH, bool mp, const std::string& nmp_why,
                           L1Analysis& out) {
  const auto n = closed.states(), m = closed.inputs();
  auto& conds = out.conditions;
  const PolynomialSS CbHeta = to_polynomial(make_state_space(closed.A, MatrixXd::Identity(n, n), closed.C,
                                                             MatrixXd::Zero(closed.outputs(), n)));
  const ProperResult CFp = to_proper(multiply(CH, CbHeta));
  if (!CFp.proper) {
    conds.push_back({"(23c) C(s) F(s) proper", "all", false,
                     fmt::format("C F grows like s^{}: raise the filter's order", CFp.degree), std::nullopt,
                     std::nullopt});
    conds.push_back({"(23c) ||H_beta (I - B C F)||_L1 finite", "all", false, "C F is improper", std::nullopt,
                     std::nullopt});
  } else if (!mp) {
    conds.push_back({"(23c) C(s) F(s) proper", "all", true, "C F is proper", std::nullopt, std::nullopt});
    conds.push_back({"(23c) ||H_beta (I - B C F)||_L1 finite", "all", false, nmp_why, std::nullopt, std::nullopt});
  } else {
    conds.push_back({"(23c) C(s) F(s) proper", "all", true,
                     fmt::format("C F is {} ({} states after minimal realisation)",
                                 CFp.strictly_proper ? "strictly proper" : "proper", CFp.sys.states()),
                     std::nullopt, std::nullopt});
    out.CF = CFp.sys;
    const StateSpace Heta = make_state_space(closed.A, MatrixXd::Identity(n, n), MatrixXd::Identity(n, n),
                                             MatrixXd::Zero(n, n));
    const StateSpace HetaB = make_state_space(closed.A, closed.B, MatrixXd::Identity(n, n), MatrixXd::Zero(n, m));
    StateSpace minus = series(CFp.sys, HetaB);
    minus.C = -minus.C;
    minus.D = -minus.D;
    const StateSpace G = minimal_realisation(parallel(Heta, minus));
    Condition c = l1_condition("(23c) ||H_beta (I - B C F)||_L1 finite", "all", G, "H_beta (I - B_bc C F)");
    if (c.l1_upper) out.l1_HetaICF = c.l1_upper;
    conds.push_back(std::move(c));
  }
}

// Everything that needs H_b^-1: minimum phase, (23b) and (23c).
void inverse_conditions(const StateSpace& closed, const StateSpace& C, const std::vector<int>& rho,
                        const std::vector<std::string>& in_names, const std::vector<std::string>& out_names,
                        L1Analysis& out) {
  std::optional<PolynomialSS> Hinv;
  try {
    Hinv = inverse(closed);
  } catch (const std::exception& e) {
    out.conditions.push_back(
        {"H_b(s) invertible with a vector relative degree", "all", false, e.what(), std::nullopt, std::nullopt});
  }
  if (!Hinv) return;
  std::string zs;
  const bool mp = minimum_phase_condition(closed, zs, out.conditions);
  const std::string nmp_why =
      fmt::format("H_b(s) has the transmission zero(s) {}, not all in the open left half plane, so H_b^-1(s) has "
                  "them as poles and C(s) (stable, C(0) = I) cannot cancel them: the L1 norm is infinite (decided "
                  "structurally, not integrated)", zs);
  // (23b): C H_b^-1, decided row by row from the exact product's polynomial part.
  const PolynomialSS CH = multiply(to_polynomial(C), *Hinv);
  const ProperResult CHp = to_proper(CH);
  filter_inverse_row_conditions(closed, CH, rho, in_names, out_names, out.conditions);
  filter_inverse_norm_condition(closed, CHp, mp, nmp_why, out);
  disturbance_condition(closed, CH, mp, nmp_why, out);
}

// C K_des, the bound (29) and the gains of the bounds (32), (34), (35).
void l1_bounds(const StateSpace& closed, const std::optional<MatrixXd>& K_des, const StateSpace& C, const MatrixXd& P,
            double Gamma, double M, L1Analysis& out) {
  const auto n = closed.states(), m = closed.inputs();
  if (K_des) {
    out.CK = minimal_realisation(series(static_gain(*K_des), C));
    const StateSpace Hu = make_state_space(closed.A, closed.B, MatrixXd::Identity(n, n), MatrixXd::Zero(n, m));
    const StateSpace HuCK = series(*out.CK, Hu);
    if (is_stable(HuCK)) out.l1_HuCK = l1_norm(HuCK).upper;
  }
  const double lmin = Eigen::SelfAdjointEigenSolver<MatrixXd>(P).eigenvalues().minCoeff();
  out.eta_tilde_bound = lmin > 0.0 && Gamma > 0.0 ? std::sqrt(4.0 * M * M / (lmin * Gamma))
                                                  : std::numeric_limits<double>::infinity();
  if (out.l1_HuCK) out.bound_32_zeta_gain = out.l1_HuCK;
  if (out.l1_HetaICF) out.bound_32_mu_gain = *out.l1_HetaICF;
  if (out.l1_HuCHinvCb) out.bound_34 = *out.l1_HuCHinvCb * out.eta_tilde_bound;
  if (out.l1_CHinvCb) out.bound_35 = *out.l1_CHinvCb * out.eta_tilde_bound;
}

}  // namespace

StateSpace filter_system(const FilterChannels& f) {
  std::vector<StateSpace> ch;
  for (std::size_t i = 0; i < f.num.size(); ++i) ch.push_back(transfer_function(f.num[i], f.den[i]));
  return diagonal(ch);
}

L1Analysis check_l1_conditions(const StateSpace& closed, const std::optional<MatrixXd>& K_des,
                               const FilterChannels& filter, const MatrixXd& P, double Gamma, double M,
                               const std::vector<std::string>& in_names, const std::vector<std::string>& out_names) {
  L1Analysis out;
  const StateSpace C = filter_system(filter);
  const std::vector<int> rho =
      filter_conditions(filter, static_cast<std::size_t>(closed.inputs()), in_names, out.conditions);
  // K_des is part of the control law (22).
  out.conditions.push_back({"K_des exists", "all", K_des.has_value(),
                            K_des ? "H_b(0) = C_b A_bc^-1 B_bc is invertible" : "H_b(0) is singular (see K_des_why)",
                            std::nullopt, std::nullopt});
  inverse_conditions(closed, C, rho, in_names, out_names, out);
  l1_bounds(closed, K_des, C, P, Gamma, M, out);
  out.all_hold = std::all_of(out.conditions.begin(), out.conditions.end(), [](const Condition& c) { return c.holds; });
  return out;
}

}  // namespace amcgen
