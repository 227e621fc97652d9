#include "amcgen/synthesis/design_plots.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <limits>
#include <stdexcept>

#include "amcgen/model/file_io.h"
#include "amcgen/model/process.h"
#include "amcgen/numerics/disk_margin.h"
#include "amcgen/numerics/hinf_norm.h"
#include "amcgen/numerics/constants.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXcd;
using Eigen::MatrixXd;
using cplx = std::complex<double>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 180.0 / M_PI;

void check_omegas(const std::vector<double>& w, const char* who) {
  for (std::size_t k = 0; k < w.size(); ++k)
    if (!(w[k] >= 0.0) || !std::isfinite(w[k]))
      throw std::invalid_argument(fmt::format("{}: w[{}] = {} must be finite and >= 0", who, k, w[k]));
}

// The plant of eq. (15) rebuilt from the closed loop: A_b = A_bc + B_bc K, B_b = B_bc.
void check_design(const AdaptiveDesign& d, const char* who) {
  if (d.K.size() == 0 || d.A_bc.size() == 0)
    throw std::invalid_argument(fmt::format("{}: the design has no inner loop (K is {}x{}, A_bc {}x{})", who,
                                            d.K.rows(), d.K.cols(), d.A_bc.rows(), d.A_bc.cols()));
  const Index n = d.A_bc.rows();
  if (d.A_bc.cols() != n || d.B_bc.rows() != n || d.K.cols() != n || d.K.rows() != d.B_bc.cols())
    throw std::invalid_argument(fmt::format("{}: A_bc {}x{}, B_bc {}x{}, K {}x{} do not conform", who, d.A_bc.rows(),
                                            d.A_bc.cols(), d.B_bc.rows(), d.B_bc.cols(), d.K.rows(), d.K.cols()));
}

MatrixXd plant_A(const AdaptiveDesign& d) { return d.A_bc + d.B_bc * d.K; }

// L_i = K (sI - A_b)^-1 B_b as a system (m x m).
StateSpace loop_system(const AdaptiveDesign& d) {
  const Index m = d.K.rows();
  return make_state_space(plant_A(d), d.B_bc, d.K, MatrixXd::Zero(m, m));
}

StateSpace closed_system(const AdaptiveDesign& d, const char* who) {
  check_design(d, who);
  if (d.C_b.cols() != d.A_bc.rows() || d.C_b.rows() == 0)
    throw std::invalid_argument(fmt::format("{}: C_b is {}x{}, A_bc {}x{}", who, d.C_b.rows(), d.C_b.cols(),
                                            d.A_bc.rows(), d.A_bc.cols()));
  return make_state_space(d.A_bc, d.B_bc, d.C_b, MatrixXd::Zero(d.C_b.rows(), d.B_bc.cols()));
}

FrequencyData empty_data(const std::vector<double>& w, std::vector<std::string> names) {
  FrequencyData f;
  f.w = w;
  f.names = std::move(names);
  f.columns.assign(f.names.size(), std::vector<double>(w.size(), kNaN));
  return f;
}

// Descending polynomial coefficients without leading zeros; throws for an all-zero polynomial.
std::vector<double> trimmed(const std::vector<double>& c, const char* what, std::size_t channel) {
  auto first = std::find_if(c.begin(), c.end(), [](double x) { return x != 0.0; });
  if (first == c.end())
    throw std::invalid_argument(fmt::format("filter_bode: channel {} has a zero or empty {}", channel + 1, what));
  for (double x : c)
    if (!std::isfinite(x))
      throw std::invalid_argument(fmt::format("filter_bode: channel {} {} has a non-finite coefficient {}",
                                              channel + 1, what, x));
  return {first, c.end()};
}

cplx horner(const std::vector<double>& c, cplx s) {
  cplx v = 0.0;
  for (double x : c) v = v * s + x;
  return v;
}

// Roots as eigenvalues of the companion matrix of the monic polynomial.
Eigen::VectorXcd roots(const std::vector<double>& c) {
  const Index n = static_cast<Index>(c.size()) - 1;
  if (n <= 0) return Eigen::VectorXcd(0);
  MatrixXd comp = MatrixXd::Zero(n, n);
  for (Index j = 0; j < n; ++j) comp(0, j) = -c[static_cast<std::size_t>(j + 1)] / c[0];
  for (Index i = 1; i < n; ++i) comp(i, i - 1) = 1.0;
  return Eigen::EigenSolver<MatrixXd>(comp, false).eigenvalues();
}

// arg(jw - r), continuous in w: jw - r = -Re r + j (w - Im r) stays in the right half plane for
// Re r < 0 and in the left half plane for Re r > 0, where pi - atan(.) avoids the branch cut at
// +-pi that atan2 would cross at w = Im r.
double factor_phase(cplx r, double w) {
  if (r.real() > 0.0) return M_PI - std::atan((w - r.imag()) / r.real());
  return std::atan2(w - r.imag(), -r.real());
}



std::string list(const std::vector<double>& v, const char* fmt_one) {
  if (v.empty()) return "none in the plotted range";
  std::string s;
  for (double x : v) s += (s.empty() ? "" : ", ") + fmt::format(fmt::runtime(fmt_one), x);
  return s;
}

// Index of the smallest (largest when `max`) non-NaN entry; -1 if there is none.
int extremum(const std::vector<double>& v, bool max) {
  int best = -1;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (std::isnan(v[k])) continue;
    if (best < 0 || (max ? v[k] > v[static_cast<std::size_t>(best)] : v[k] < v[static_cast<std::size_t>(best)]))
      best = static_cast<int>(k);
  }
  return best;
}

// Two decimals, without a "-0.00" for a value that rounds to zero.
std::string db(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{:.2f}", std::abs(x) < 0.005 ? 0.0 : x);
}

}  // namespace

LoopCrossovers loop_crossovers(const AdaptiveDesign& d, const std::vector<double>& w) {
  check_design(d, "loop_crossovers");
  for (std::size_t k = 0; k < w.size(); ++k)
    if (!(w[k] > 0.0) || !std::isfinite(w[k]) || (k > 0 && !(w[k] > w[k - 1])))
      throw std::invalid_argument(
          fmt::format("loop_crossovers: w must be positive, finite and increasing; w[{}] = {}", k, w[k]));
  FrequencyEvaluator L(loop_system(d));
  const Index m = d.K.rows();
  Eigen::JacobiSVD<MatrixXcd> svd(m, m);
  // log sigma_max (which = 0) or log sigma_min (which = 1) of L_i(jw): zero at a crossover.
  auto f = [&](double omega, int which) {
    svd.compute(L.response(omega));
    return std::log(svd.singularValues()(which == 0 ? 0 : m - 1));
  };
  LoopCrossovers out;
  for (int which = 0; which < 2; ++which) {
    std::vector<double>& found = which == 0 ? out.sigma_max : out.sigma_min;
    double prev = w.empty() ? 0.0 : f(w[0], which);
    for (std::size_t k = 1; k < w.size(); ++k) {
      const double cur = f(w[k], which);
      if ((prev < 0.0) != (cur < 0.0)) {
        // Bisection in log w keeps the bracket; 4 eps relative is the spacing of doubles near w.
        double lo = std::log(w[k - 1]), hi = std::log(w[k]);
        const bool lo_negative = prev < 0.0;
        while (std::exp(hi) - std::exp(lo) > 4.0 * kEps * std::exp(hi)) {
          const double mid = 0.5 * (lo + hi);
          if (mid <= lo || mid >= hi) break;
          ((f(std::exp(mid), which) < 0.0) == lo_negative ? lo : hi) = mid;
        }
        found.push_back(std::exp(0.5 * (lo + hi)));
      }
      prev = cur;
    }
  }
  return out;
}

std::vector<double> design_frequency_grid(const AdaptiveDesign& d, double w_min, double w_max, int points) {
  if (!(w_min > 0.0) || !(w_max > w_min) || !std::isfinite(w_max) || points < 2)
    throw std::invalid_argument(fmt::format(
        "design_frequency_grid: need 0 < w_min < w_max finite and points >= 2; got {}, {}, {}", w_min, w_max, points));
  std::vector<double> w(static_cast<std::size_t>(points));
  const double a = std::log10(w_min), b = std::log10(w_max);
  for (int k = 0; k < points; ++k)
    w[static_cast<std::size_t>(k)] = std::pow(10.0, a + (b - a) * k / (points - 1));
  w.front() = w_min;  // exact ends: pow(10, log10(x)) may differ from x in the last bit
  w.back() = w_max;
  std::vector<double> extra;
  const LoopCrossovers c = loop_crossovers(d, w);
  extra.insert(extra.end(), c.sigma_max.begin(), c.sigma_max.end());
  extra.insert(extra.end(), c.sigma_min.begin(), c.sigma_min.end());
  const auto it = d.margins.find("multiloop");
  if (it != d.margins.end() && it->contains("omega") && (*it)["omega"].is_number()) {
    const double wc = (*it)["omega"].get<double>();
    if (wc > w_min && wc < w_max) extra.push_back(wc);
  }
  w.insert(w.end(), extra.begin(), extra.end());
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  return w;
}

FrequencyData loop_singular_values(const AdaptiveDesign& d, const std::vector<double>& w) {
  check_design(d, "loop_singular_values");
  check_omegas(w, "loop_singular_values");
  FrequencyData out = empty_data(w, {"sigma_max(L_i)", "sigma_min(L_i)", "sigma_max(S_i)", "sigma_max(T_i)"});
  FrequencyEvaluator L(loop_system(d));
  const Index m = d.K.rows();
  const MatrixXcd I = MatrixXcd::Identity(m, m);
  MatrixXcd IL(m, m), S(m, m);
  Eigen::JacobiSVD<MatrixXcd> svd(m, m);
  Eigen::PartialPivLU<MatrixXcd> lu(m);
  for (std::size_t k = 0; k < w.size(); ++k) {
    const MatrixXcd& Lk = L.response(w[k]);
    svd.compute(Lk);
    out.columns[0][k] = svd.singularValues()(0);
    out.columns[1][k] = svd.singularValues()(m - 1);
    IL = I + Lk;
    svd.compute(IL);
    const double smin = svd.singularValues()(m - 1);
    if (smin == 0.0) {
      out.columns[2][k] = out.columns[3][k] = kInf;  // a closed-loop pole at jw
      continue;
    }
    out.columns[2][k] = 1.0 / smin;
    lu.compute(IL);
    S = lu.solve(I);
    IL = I - S;  // T_i = L_i (I + L_i)^-1 = I - S_i
    svd.compute(IL);
    out.columns[3][k] = svd.singularValues()(0);
  }
  return out;
}

FrequencyData closed_loop_singular_values(const AdaptiveDesign& d, const std::vector<double>& w) {
  const StateSpace H = closed_system(d, "closed_loop_singular_values");
  check_omegas(w, "closed_loop_singular_values");
  const Index r = std::min(H.outputs(), H.inputs());
  std::vector<std::string> names;
  for (Index i = 1; i <= r; ++i) names.push_back(fmt::format("sigma_{}(H_b)", i));
  FrequencyData out = empty_data(w, std::move(names));
  FrequencyEvaluator ev(H);
  Eigen::JacobiSVD<MatrixXcd> svd(H.outputs(), H.inputs());
  for (std::size_t k = 0; k < w.size(); ++k) {
    svd.compute(ev.response(w[k]));
    for (Index i = 0; i < r; ++i) out.columns[static_cast<std::size_t>(i)][k] = svd.singularValues()(i);
  }
  return out;
}

FrequencyData filter_bode(const FilterChannels& filter, const std::vector<double>& w) {
  if (filter.num.size() != filter.den.size())
    throw std::invalid_argument(fmt::format("filter_bode: {} numerators, {} denominators", filter.num.size(),
                                            filter.den.size()));
  check_omegas(w, "filter_bode");
  const std::size_t channels = filter.num.size();
  std::vector<std::string> names;
  for (std::size_t i = 1; i <= channels; ++i) {
    names.push_back(fmt::format("mag_db_{}", i));
    names.push_back(fmt::format("phase_deg_{}", i));
  }
  FrequencyData out = empty_data(w, std::move(names));
  for (std::size_t i = 0; i < channels; ++i) {
    const std::vector<double> num = trimmed(filter.num[i], "numerator", i);
    const std::vector<double> den = trimmed(filter.den[i], "denominator", i);
    const Eigen::VectorXcd z = roots(num), p = roots(den);
    const double sign_phase = num[0] / den[0] < 0.0 ? M_PI : 0.0;
    std::vector<double>& mag = out.columns[2 * i];
    std::vector<double>& phase = out.columns[2 * i + 1];
    for (std::size_t k = 0; k < w.size(); ++k) {
      const cplx s(0.0, w[k]);
      mag[k] = 20.0 * std::log10(std::abs(horner(num, s)) / std::abs(horner(den, s)));
      double ph = sign_phase;
      for (Index j = 0; j < z.size(); ++j) ph += factor_phase(z(j), w[k]);
      for (Index j = 0; j < p.size(); ++j) ph -= factor_phase(p(j), w[k]);
      phase[k] = ph * kDeg;
    }
    if (!w.empty()) {
      // The branch: the phase at the lowest frequency in (-180, 180].
      const double shift = 360.0 * std::ceil((phase[0] - 180.0) / 360.0);
      for (double& ph : phase) ph -= shift;
    }
  }
  return out;
}

FrequencyData filter_hb_inverse_singular_values(const AdaptiveDesign& d, const std::vector<double>& w) {
  const StateSpace H = closed_system(d, "filter_hb_inverse_singular_values");
  check_omegas(w, "filter_hb_inverse_singular_values");
  const Index m = H.inputs();
  if (H.outputs() != m || static_cast<Index>(d.filter.num.size()) != m || d.filter.den.size() != d.filter.num.size())
    throw std::invalid_argument(fmt::format(
        "filter_hb_inverse_singular_values: H_b is {}x{} and C(s) has {} channels; need a square H_b and one "
        "channel per input", H.outputs(), m, d.filter.num.size()));
  std::vector<std::vector<double>> num, den;
  for (std::size_t i = 0; i < d.filter.num.size(); ++i) {
    num.push_back(trimmed(d.filter.num[i], "numerator", i));
    den.push_back(trimmed(d.filter.den[i], "denominator", i));
  }
  FrequencyData out = empty_data(w, {"sigma_max(C_H_b^-1)", "sigma_min(C_H_b^-1)"});
  FrequencyEvaluator ev(H);
  MatrixXcd G(m, m);
  Eigen::JacobiSVD<MatrixXcd> svd(m, m);
  for (std::size_t k = 0; k < w.size(); ++k) {
    const cplx s(0.0, w[k]);
    G = ev.response(w[k]);
    // H_b C^-1 scales column j of H_b by 1 / c_j(jw).
    for (Index j = 0; j < m; ++j) {
      const std::size_t c = static_cast<std::size_t>(j);
      G.col(j) *= horner(den[c], s) / horner(num[c], s);
    }
    svd.compute(G);
    const double smax = svd.singularValues()(0), smin = svd.singularValues()(m - 1);
    out.columns[0][k] = smin > 0.0 ? 1.0 / smin : kInf;
    out.columns[1][k] = smax > 0.0 ? 1.0 / smax : kInf;
  }
  return out;
}

FrequencyData disk_margin_vs_frequency(const AdaptiveDesign& d, const std::vector<double>& w) {
  check_design(d, "disk_margin_vs_frequency");
  check_omegas(w, "disk_margin_vs_frequency");
  const Index n = d.A_bc.rows(), m = d.K.rows();
  const StateSpace P = make_state_space(plant_A(d), d.B_bc, MatrixXd::Identity(n, n), MatrixXd::Zero(n, m));
  const DiskMarginCurve curve = disk_margin_curve(P, d.K, w, 0.0);
  std::vector<std::string> names = {"alpha_multiloop", "gain_db_multiloop", "phase_deg_multiloop"};
  auto loop_name = [&](Index i) {
    return static_cast<std::size_t>(i) < d.inputs.size() ? d.inputs[static_cast<std::size_t>(i)]
                                                          : fmt::format("{}", i + 1);
  };
  for (Index i = 0; i < m; ++i) names.push_back("gain_db_" + loop_name(i));
  for (Index i = 0; i < m; ++i) names.push_back("phase_deg_" + loop_name(i));
  FrequencyData out = empty_data(w, std::move(names));
  for (std::size_t k = 0; k < w.size(); ++k) {
    const DiskMargin ml = disk_from_alpha(curve.multiloop_alpha[k], 0.0);
    out.columns[0][k] = curve.multiloop_alpha[k];
    out.columns[1][k] = ml.gain_db;
    out.columns[2][k] = ml.phase_deg;
    for (Index i = 0; i < m; ++i) {
      const std::size_t c = static_cast<std::size_t>(i);
      const DiskMargin l = disk_from_alpha(curve.loop_alpha[c][k], 0.0);
      out.columns[3 + c][k] = l.gain_db;
      out.columns[3 + static_cast<std::size_t>(m) + c][k] = l.phase_deg;
    }
  }
  return out;
}

std::string dat_text(const FrequencyData& data, const std::string& title) {
  if (data.columns.size() != data.names.size())
    throw std::invalid_argument(
        fmt::format("dat_text: {} columns but {} names", data.columns.size(), data.names.size()));
  for (std::size_t j = 0; j < data.columns.size(); ++j)
    if (data.columns[j].size() != data.w.size())
      throw std::invalid_argument(fmt::format("dat_text: column {} ({}) has {} values, w has {}", j, data.names[j],
                                              data.columns[j].size(), data.w.size()));
  fmt::memory_buffer out;
  auto it = std::back_inserter(out);
  fmt::format_to(it, "# {}\n# w", title);
  for (const auto& n : data.names) fmt::format_to(it, " {}", n);
  fmt::format_to(it, "\n");
  for (std::size_t k = 0; k < data.w.size(); ++k) {
    fmt::format_to(it, "{:.9g}", data.w[k]);
    for (const auto& c : data.columns) fmt::format_to(it, " {:.9g}", c[k]);
    fmt::format_to(it, "\n");
  }
  return std::string(out.data(), out.size());
}

namespace {

// One figure: a gnuplot body drawing from the .dat files in `datadir` into `outfile`.
struct Figure {
  std::string name, body;
  int width = 900, height = 600;
};

std::string preamble(const Figure& f) {
  return fmt::format(
      "# {0} of amcgen design; run in this folder as: gnuplot {0}.gp\n"
      "if (!exists('outfile')) outfile = '../{0}.png'\n"
      "if (!exists('datadir')) datadir = '.'\n"
      "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {{\n"
      "  set terminal pngcairo size {1},{2} font 'Sans,9'\n"
      "}} else {{\n"
      "  set terminal png size {1},{2}\n"
      "}}\n"
      "set output outfile\nset termoption noenhanced\nset grid\nset logscale x\nset format x '%g'\n"
      "set key top right font ',8'\nset xlabel 'frequency (rad/s)'\n",
      f.name, f.width, f.height);
}

std::string vertical_lines(const std::vector<double>& at) {
  std::string s;
  for (double x : at)
    s += fmt::format("set arrow from {:.9g}, graph 0 to {:.9g}, graph 1 nohead dt 3 lc rgb 'gray40'\n", x, x);
  return s;
}

// Draws a figure; "" on success, else the reason (and no PNG is left).
std::string draw(const Figure& f, const std::string& dir, const std::string& gnuplot_exe) {
  namespace fs = std::filesystem;
  const std::string plots = (fs::path(dir) / "plots").string();
  const std::string script = (fs::path(plots) / (f.name + ".gp")).string();
  const std::string png = (fs::path(dir) / (f.name + ".png")).string();
  write_file_atomic(script, preamble(f) + f.body + "set output\n");
  return render_gnuplot(gnuplot_exe, script, png, plots);
}

std::string dat(const std::string& name) { return fmt::format("(datadir.'/{}.dat')", name); }

// The "## Plots" section being written: each figure's PNG line (or why it is missing) and what to
// read off it; .dat files go to DIR/plots.
struct PlotsSection {
  const std::string& dir;
  const std::string& gnuplot_exe;
  std::vector<std::string>* warnings;
  std::string plots;  // DIR/plots
  std::string md;

  void write_dat(const std::string& name, const FrequencyData& data, const std::string& title) const {
    write_file_atomic((std::filesystem::path(plots) / (name + ".dat")).string(), dat_text(data, title));
  }
  void note(const std::string& what) {
    if (warnings) warnings->push_back(what);
    md += fmt::format("(not drawn: {})\n\n", what);
  }
  // A figure: its PNG line, or why it is missing, then what to read off it.
  void figure(const Figure& f, const std::string& sentence) {
    const std::string why = draw(f, dir, gnuplot_exe);
    if (why.empty())
      md += fmt::format("![]({}.png)\n\n", f.name);
    else
      note(why);
    md += sentence + "\n\n";
  }
};

// design_frequency_grid, or, when L_i has a pole on the plotted axis, the plain grid (which may
// still miss it).
std::vector<double> plot_grid(const AdaptiveDesign& d, std::vector<std::string>* warnings) {
  std::vector<double> w;
  try {
    w = design_frequency_grid(d);
  } catch (const std::logic_error& e) {
    if (warnings) warnings->push_back(fmt::format("plots: no crossovers: {}", e.what()));
    for (int k = 0; k < 400; ++k) w.push_back(std::pow(10.0, -2.0 + 5.0 * k / 399.0));
  }
  return w;
}

// ---- (1) Loop at the plant input.

Figure loop_figure(const LoopCrossovers& c) {
  Figure f{"loop_singular_values", "", 900, 600};
  f.body = "set title 'Loop at the plant input: L_i = K (jwI - A_b)^-1 B_b'\nset ylabel 'singular value (dB)'\n";
  f.body += vertical_lines(c.sigma_max) + vertical_lines(c.sigma_min);
  const std::string file = dat("loop_singular_values");
  f.body += fmt::format(
      "plot {0} using 1:(20*log10($2)) with lines lw 2 lc 1 title 'sigma_max(L_i)', \\\n"
      "     {0} using 1:(20*log10($3)) with lines lw 2 lc 2 title 'sigma_min(L_i)', \\\n"
      "     {0} using 1:(20*log10($4)) with lines lw 1.2 lc 3 title 'sigma_max(S_i)', \\\n"
      "     {0} using 1:(20*log10($5)) with lines lw 1.2 lc 4 dt 2 title 'sigma_max(T_i)', \\\n"
      "     0 with lines lc rgb 'black' dt 2 notitle\n",
      file);
  return f;
}

// Crossovers and the peaks of sigma_max(S_i), sigma_max(T_i) on the grid.
std::string loop_sentence(const FrequencyData& L, const LoopCrossovers& c, const std::vector<double>& w) {
  const int ks = extremum(L.columns[2], true), kt = extremum(L.columns[3], true);
  std::string s = fmt::format(
      "Crossover: sigma_max(L_i) crosses 0 dB at {} rad/s and sigma_min(L_i) at {} rad/s (dotted lines); "
      "between them the loop gain depends on the input direction.",
      list(c.sigma_max, "{:.4g}"), list(c.sigma_min, "{:.4g}"));
  if (ks >= 0 && kt >= 0)
    s += fmt::format(" Peak input sensitivity sigma_max(S_i) = {:.4g} ({} dB) at {:.4g} rad/s, peak "
                     "sigma_max(T_i) = {:.4g} ({} dB) at {:.4g} rad/s, on the plotted grid.",
                     L.columns[2][static_cast<std::size_t>(ks)], db(20.0 * std::log10(L.columns[2][static_cast<std::size_t>(ks)])),
                     w[static_cast<std::size_t>(ks)], L.columns[3][static_cast<std::size_t>(kt)],
                     db(20.0 * std::log10(L.columns[3][static_cast<std::size_t>(kt)])), w[static_cast<std::size_t>(kt)]);
  return s;
}

void plot_loop(PlotsSection& out, const AdaptiveDesign& d, const std::vector<double>& w) {
  try {
    const FrequencyData L = loop_singular_values(d, w);
    const LoopCrossovers c = loop_crossovers(d, w);
    out.write_dat("loop_singular_values", L, "singular values of L_i = K (jw I - A_b)^-1 B_b, S_i, T_i (linear)");
    const Figure f = loop_figure(c);
    out.figure(f, loop_sentence(L, c, w));
  } catch (const std::logic_error& e) {  // evaluation failed; write errors propagate
    out.note(fmt::format("loop_singular_values: {}", e.what()));
  }
}

// ---- (2) Closed loop H_b of eq. (15).

Figure closed_loop_figure(const FrequencyData& H) {
  Figure f{"closed_loop_singular_values", "", 900, 600};
  f.body = "set title 'Closed loop of eq. (15): H_b = C_b (jwI - A_bc)^-1 B_bc'\nset ylabel 'singular value (dB)'\n";
  f.body += "plot ";
  for (std::size_t i = 0; i < H.names.size(); ++i)
    f.body += fmt::format("{}{} using 1:(20*log10(${})) with lines lw 1.5 lc {} title '{}'", i ? ", \\\n     " : "",
                          dat("closed_loop_singular_values"), i + 2, i + 1, H.names[i]);
  f.body += "\n";
  return f;
}

// The DC gain H_b(0) = -C_b A_bc^-1 B_bc of eq. (22) and what the low end of the plot says about it.
std::string closed_loop_sentence(const AdaptiveDesign& d, double w_lo) {
  std::string s;
  try {
    const FrequencyData H0 = closed_loop_singular_values(d, {0.0});
    const double smax = H0.columns.front()[0], smin = H0.columns.back()[0];
    s = fmt::format("DC gain: the singular values of H_b(0) = -C_b A_bc^-1 B_bc run from {:.4g} down to {:.4g} "
                    "(condition number {:.4g}); ",
                    smax, smin, smin > 0.0 ? smax / smin : kInf);
  } catch (const std::domain_error&) {
    s = "DC gain: A_bc is singular, so H_b(0) does not exist; ";
  }
  s += fmt::format("a sigma_min that keeps falling towards w = {:g} rad/s means H_b(0) is singular and K_des of "
                   "eq. (22) does not exist; the roll-off above crossover shows the relative degrees.",
                   w_lo);
  return s;
}

void plot_closed_loop(PlotsSection& out, const AdaptiveDesign& d, const std::vector<double>& w) {
  try {
    const FrequencyData H = closed_loop_singular_values(d, w);
    out.write_dat("closed_loop_singular_values", H, "singular values of H_b = C_b (jw I - A_bc)^-1 B_bc (linear)");
    const Figure f = closed_loop_figure(H);
    out.figure(f, closed_loop_sentence(d, w.front()));
  } catch (const std::logic_error& e) {  // evaluation failed; write errors propagate
    out.note(fmt::format("closed_loop_singular_values: {}", e.what()));
  }
}

// ---- (3) The filter C(s), channel by channel, and C H_b^-1 of condition (23b).

// Channel names: the design's input names, else 1-based numbers.
std::vector<std::string> filter_channel_names(const AdaptiveDesign& d) {
  std::vector<std::string> channel;
  for (std::size_t i = 0; i < d.filter.num.size(); ++i)
    channel.push_back(i < d.inputs.size() ? d.inputs[i] : fmt::format("{}", i + 1));
  return channel;
}

// Filter bandwidths: where each channel's magnitude first falls 3 dB below its value at the
// lowest frequency, linear in log w between the bracketing points.
std::string filter_bandwidth_sentence(const FrequencyData& C, const std::vector<std::string>& channel,
                                      const std::vector<double>& w) {
  std::string s = "Filter bandwidths (-3 dB below the magnitude at the lowest frequency):";
  for (std::size_t i = 0; i < channel.size(); ++i) {
    const std::vector<double>& mag = C.columns[2 * i];
    double bw = kNaN;
    for (std::size_t k = 1; k < w.size(); ++k)
      if (mag[k] < mag[0] - 10.0 * std::log10(2.0)) {
        // Linear in log w between the bracketing points.
        const double t = (mag[0] - 10.0 * std::log10(2.0) - mag[k - 1]) / (mag[k] - mag[k - 1]);
        bw = std::exp(std::log(w[k - 1]) + t * (std::log(w[k]) - std::log(w[k - 1])));
        break;
      }
    s += fmt::format(" {} {}", channel[i],
                     std::isnan(bw) ? "above the plotted range" : fmt::format("{:.4g} rad/s", bw));
    s += i + 1 < channel.size() ? "," : ".";
  }
  return s;
}

// The peak of sigma_max(C H_b^-1) and whether it levels off (proper) or keeps rising.
std::string filter_inverse_sentence(const FrequencyData& CH, const std::vector<double>& w) {
  const int k = extremum(CH.columns[0], true);
  if (k < 0) return "";
  const double w_hi = w.back();
  const std::size_t kk = static_cast<std::size_t>(k);
  std::string s = fmt::format(" sigma_max(C H_b^-1) peaks at {:.4g} ({} dB) at {:.4g} rad/s", CH.columns[0][kk],
                              db(20.0 * std::log10(CH.columns[0][kk])), w[kk]);
  // A proper C H_b^-1 levels off; an improper one grows by >= 20 dB a decade. Half of that over
  // the top decade of the grid tells them apart.
  const auto top = std::lower_bound(w.begin(), w.end(), w_hi / 10.0);
  const double slope = 20.0 * std::log10(CH.columns[0].back() /
                                         CH.columns[0][static_cast<std::size_t>(top - w.begin())]) /
                       std::log10(w_hi / *top);
  s += slope > 10.0
           ? fmt::format(" and still rises by {:.0f} dB a decade at {:g} rad/s: C H_b^-1 is not proper, so "
                         "(23b) fails.", slope, w_hi)
           : fmt::format(" and levels off at {} dB: the gain from the output disturbance to the adaptive "
                         "input that cancels it.", db(20.0 * std::log10(CH.columns[0].back())));
  return s;
}

Figure filter_figure(const std::vector<std::string>& channel, bool with_inverse) {
  Figure f{"filter_bode", "", 900, with_inverse ? 950 : 700};
  f.body = fmt::format("set multiplot layout {},1 title 'Low-pass filter C(s) of the adaptive law'\n",
                       with_inverse ? 3 : 2);
  for (int panel = 0; panel < 2; ++panel) {
    f.body += panel == 0 ? "set ylabel 'magnitude (dB)'\n" : "set ylabel 'phase (deg)'\n";
    f.body += "plot ";
    for (std::size_t i = 0; i < channel.size(); ++i)
      f.body += fmt::format("{}{} using 1:{} with lines lw 1.5 lc {} dt {} title 'c_{} ({})'", i ? ", \\\n     " : "",
                            dat("filter_bode"), 2 * i + 2 + static_cast<std::size_t>(panel), i + 1, i + 1, i + 1,
                            channel[i]);
    f.body += "\n";
  }
  if (with_inverse)
    f.body += fmt::format(
        "set ylabel 'C H_b^-1 singular value (dB)'\n"
        "plot {0} using 1:(20*log10($2)) with lines lw 1.5 lc 1 title 'sigma_max(C H_b^-1)', \\\n"
        "     {0} using 1:(20*log10($3)) with lines lw 1.5 lc 2 title 'sigma_min(C H_b^-1)'\n",
        dat("filter_hb_inverse_singular_values"));
  f.body += "unset multiplot\n";
  return f;
}

void plot_filter(PlotsSection& out, const AdaptiveDesign& d, const std::vector<double>& w) {
  try {
    const FrequencyData C = filter_bode(d.filter, w);
    out.write_dat("filter_bode", C, "Bode magnitude (dB) and phase (deg) of each filter channel c_i(jw)");
    const std::vector<std::string> channel = filter_channel_names(d);
    std::string s = filter_bandwidth_sentence(C, channel, w);
    bool with_inverse = false;
    try {
      const FrequencyData CH = filter_hb_inverse_singular_values(d, w);
      out.write_dat("filter_hb_inverse_singular_values", CH, "singular values of C(jw) H_b(jw)^-1 (linear)");
      with_inverse = true;
      s += filter_inverse_sentence(CH, w);
    } catch (const std::logic_error& e) {
      if (out.warnings) out.warnings->push_back(fmt::format("filter_hb_inverse_singular_values: {}", e.what()));
    }
    out.figure(filter_figure(channel, with_inverse), s);
  } catch (const std::logic_error& e) {  // evaluation failed; write errors propagate
    out.note(fmt::format("filter_bode: {}", e.what()));
  }
}

// ---- (4) Disk margins vs frequency against the requirement (Fig. 5).

// The multiloop minimum on the grid and the required margins (NaN where absent).
struct MarginSummary {
  double req_gain = kNaN, req_phase = kNaN;
  int kmin = -1;  // grid index of the smallest multiloop alpha, -1 if none
  double g_min = kNaN, p_min = kNaN, w_min = kNaN;
};

MarginSummary margin_summary(const AdaptiveDesign& d, const FrequencyData& M, const std::vector<double>& w) {
  MarginSummary r;
  if (d.margins.contains("required")) {
    r.req_gain = d.margins["required"].value("gain_db", kNaN);
    r.req_phase = d.margins["required"].value("phase_deg", kNaN);
  }
  r.kmin = extremum(M.columns[0], false);
  r.g_min = r.kmin >= 0 ? M.columns[1][static_cast<std::size_t>(r.kmin)] : kNaN;
  r.p_min = r.kmin >= 0 ? M.columns[2][static_cast<std::size_t>(r.kmin)] : kNaN;
  r.w_min = r.kmin >= 0 ? w[static_cast<std::size_t>(r.kmin)] : kNaN;
  return r;
}

Figure margin_figure(const FrequencyData& M, const MarginSummary& ms, std::size_t m) {
  // Gains reach +inf where alpha >= 2: the view stops a little above the requirement and the minimum.
  double gain_top = std::isfinite(ms.req_gain) ? 3.0 * ms.req_gain : 20.0;
  if (std::isfinite(ms.g_min)) gain_top = std::max(gain_top, 1.5 * ms.g_min);
  Figure f{"disk_margin", "", 900, 800};
  f.body = "set multiplot layout 2,1 title 'Disk margins at the plant input (balanced disk; cf. paper Fig. 5)'\n";
  if (ms.kmin >= 0) f.body += vertical_lines({ms.w_min});
  for (int panel = 0; panel < 2; ++panel) {
    const double req = panel == 0 ? ms.req_gain : ms.req_phase;
    f.body += panel == 0 ? fmt::format("set ylabel 'disk gain margin (+-dB)'\nset yrange [0:{:.6g}]\n", gain_top)
                         : "set ylabel 'disk phase margin (+-deg)'\nset yrange [0:180]\n";
    f.body += fmt::format("plot {} using 1:{} with lines lw 2.5 lc rgb 'black' title 'multiloop'", dat("disk_margin"),
                          panel == 0 ? 3 : 4);
    for (std::size_t i = 0; i < m; ++i)
      f.body += fmt::format(", \\\n     {} using 1:{} with lines lw 1.2 lc {} title 'loop {}'", dat("disk_margin"),
                            5 + i + (panel == 0 ? 0 : m), i + 1, M.names[3 + i].substr(8));
    if (std::isfinite(req))
      f.body += fmt::format(", \\\n     {:.9g} with lines lw 1.5 lc rgb 'red' dt 2 title 'required'", req);
    f.body += "\n";
  }
  f.body += "unset multiplot\n";
  return f;
}

// The minimum multiloop margin against the requirement, where the design's critical frequency
// lies, and the loop-at-a-time minima.
std::string margin_sentence(const AdaptiveDesign& d, const FrequencyData& M, const MarginSummary& ms,
                            const std::vector<double>& w, std::size_t m) {
  if (ms.kmin < 0) return "";
  std::string s = fmt::format("Minimum margin: the multiloop disk margin is smallest at {:.4g} rad/s (dotted line), "
                              "+-{} dB and +-{:.1f} deg",
                              ms.w_min, db(ms.g_min), ms.p_min);
  if (std::isfinite(ms.req_gain) && std::isfinite(ms.req_phase))
    s += fmt::format(", against the required +-{:g} dB and +-{:g} deg ({})", ms.req_gain, ms.req_phase,
                     ms.g_min >= ms.req_gain && ms.p_min >= ms.req_phase ? "met" : "**not met**");
  s += ".";
  const auto ml = d.margins.find("multiloop");
  if (ml != d.margins.end() && ml->contains("omega")) {
    const auto& om = (*ml)["omega"];
    if (!om.is_number())
      s += " The design's critical frequency is not finite (the margin is attained as w -> 0 or w -> inf).";
    else if (!(om.get<double>() >= w.front() && om.get<double>() <= w.back()))
      s += fmt::format(" The design's critical frequency {:.4g} rad/s lies outside the plotted range, so the "
                       "plotted minimum can exceed the design's margin.", om.get<double>());
  }
  s += " Loop-at-a-time minima:";
  for (std::size_t i = 0; i < m; ++i) {
    const int k = extremum(M.columns[3 + m + i], false);
    if (k < 0) continue;
    s += fmt::format(" {} +-{} dB / +-{:.1f} deg at {:.4g} rad/s{}", M.names[3 + i].substr(8),
                     db(M.columns[3 + i][static_cast<std::size_t>(k)]),
                     M.columns[3 + m + i][static_cast<std::size_t>(k)], w[static_cast<std::size_t>(k)],
                     i + 1 < m ? ";" : ".");
  }
  return s;
}

void plot_margins(PlotsSection& out, const AdaptiveDesign& d, const std::vector<double>& w) {
  try {
    const FrequencyData M = disk_margin_vs_frequency(d, w);
    out.write_dat("disk_margin", M, "balanced disk margins at the plant input: multiloop alpha, gain (dB), phase (deg); "
                                    "then loop-at-a-time gain (dB) and phase (deg)");
    const std::size_t m = static_cast<std::size_t>(d.K.rows());
    const MarginSummary ms = margin_summary(d, M, w);
    const Figure f = margin_figure(M, ms, m);
    out.figure(f, margin_sentence(d, M, ms, w, m));
  } catch (const std::logic_error& e) {  // evaluation failed; write errors propagate
    out.note(fmt::format("disk_margin: {}", e.what()));
  }
}

}  // namespace

std::string write_design_plots(const AdaptiveDesign& d, const std::string& dir, const std::string& gnuplot_exe,
                               std::vector<std::string>* warnings) {
  check_design(d, "write_design_plots");
  PlotsSection out{dir, gnuplot_exe, warnings, (std::filesystem::path(dir) / "plots").string(),
                   "\n## Plots\n\nFrequency responses of the design on a log grid (data in `plots/*.dat`, "
                   "gnuplot scripts in `plots/*.gp`).\n\n"};
  std::error_code ec;
  std::filesystem::create_directories(out.plots, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", out.plots, ec.message()));
  const std::vector<double> w = plot_grid(d, warnings);
  plot_loop(out, d, w);
  plot_closed_loop(out, d, w);
  plot_filter(out, d, w);
  plot_margins(out, d, w);
  return out.md;
}

}  // namespace amcgen
