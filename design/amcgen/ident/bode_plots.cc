#include "amcgen/ident/bode_plots.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "amcgen/model/file_io.h"
#include "amcgen/model/process.h"

namespace amcgen {
namespace {

namespace fs = std::filesystem;

// The .dat text of one input: w, then per fitted state: data dB, data deg, gamma^2, model dB, model deg.
std::string bode_dat(const HoverFit& fit, const FrequencyResponse& fr, const std::vector<int>& states, int input) {
  std::vector<double> last(states.size(), 0.0);
  std::string s = "# w then per state: |H| dB, arg H deg, gamma^2, |T| dB, arg T deg\n";
  for (std::size_t k = 0; k < fr.omega.size(); ++k) {
    const Eigen::MatrixXcd T = model_response(fit.A, fit.B, fr, k);
    s += fmt::format("{:.9g}", fr.omega[k]);
    for (std::size_t c = 0; c < states.size(); ++c) {
      const std::complex<double> h = fr.H[k](states[c], input), t = T(states[c], input);
      double ph = std::arg(t) * 180.0 / M_PI;
      if (k > 0) ph -= 360.0 * std::round((ph - last[c]) / 360.0);  // unwrap along w
      last[c] = ph;
      s += fmt::format(" {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}", 20.0 * std::log10(std::abs(h)),
                       ph + std::arg(h / t) * 180.0 / M_PI, fr.coherence[k](states[c], input),
                       20.0 * std::log10(std::abs(t)), ph);
    }
    s += "\n";
  }
  return s;
}

std::string bode_gp(const HoverModel& model, const std::vector<int>& states, const std::string& name,
                    double coherence_min) {
  const int rows = static_cast<int>(states.size());
  std::string s = fmt::format(
      "# {0} of amcgen identify; run in this folder as: gnuplot {0}.gp\n"
      "if (!exists('outfile')) outfile = '../{0}.png'\n"
      "if (!exists('datadir')) datadir = '.'\n"
      "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {{\n  set terminal pngcairo size 1200,{1} font 'Sans,9'\n"
      "}} else {{\n  set terminal png size 1200,{1}\n}}\n"
      "set output outfile\nset termoption noenhanced\nset grid\nset logscale x\nset format x '%g'\n"
      "set key top right font ',8'\nset multiplot layout {2},3 title 'Frequency responses to {3}: data (points), "
      "fitted model (line)'\n",
      name, 60 + 220 * rows, rows, name.substr(5));
  for (int r = 0; r < rows; ++r) {
    const std::string st = model.states[static_cast<std::size_t>(states[static_cast<std::size_t>(r)])];
    const int c0 = 2 + 5 * r;
    const std::string file = fmt::format("(datadir.'/{}.dat')", name);
    s += fmt::format(
        "set ylabel '{} (dB)'\nset yrange [*:*]\nplot {} u 1:{} w p pt 7 ps 0.5 t 'data', '' u 1:{} w l lw 2 t "
        "'model'\n",
        st, file, c0, c0 + 3);
    s += fmt::format("set ylabel '{} (deg)'\nplot {} u 1:{} w p pt 7 ps 0.5 t 'data', '' u 1:{} w l lw 2 t 'model'\n",
                     st, file, c0 + 1, c0 + 4);
    s += fmt::format(
        "set ylabel '{} gamma^2'\nset yrange [0:1.05]\nplot {} u 1:{} w lp pt 7 ps 0.4 t 'coherence', {:g} w l dt 2 "
        "lc rgb 'gray40' t 'threshold'\n",
        st, file, c0 + 2, coherence_min);
  }
  return s + "unset multiplot\nset output\n";
}

std::string draw(const std::string& dir, const std::string& name, const std::string& gnuplot_exe) {
  const std::string plots = (fs::path(dir) / "plots").string();
  return render_gnuplot(gnuplot_exe, (fs::path(plots) / (name + ".gp")).string(),
                        (fs::path(dir) / (name + ".png")).string(), plots);
}

}  // namespace

std::string write_bode_plots(const HoverModel& model, const HoverFit& fit, const FrequencyResponse& fr,
                             double coherence_min, const std::string& dir, std::vector<std::string>* warnings,
                             const std::string& gnuplot_exe) {
  const std::string plots = (fs::path(dir) / "plots").string();
  std::error_code ec;
  fs::create_directories(plots, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", plots, ec.message()));
  std::string md =
      "## Bode plots\n\nPer input, the responses of the fitted state-input pairs: the data H = G_xu G_uu^-1 "
      "(composite windows, points), the fitted model (line) and the partial coherence (threshold dashed). "
      "Data and scripts in `plots/`.\n\n";
  for (std::size_t j = 0; j < model.inputs.size(); ++j) {
    std::vector<int> states;
    for (const ChannelFit& c : fit.channels)
      if (c.input == static_cast<int>(j)) states.push_back(c.state);
    if (states.empty()) continue;
    const std::string name = "bode_" + model.inputs[j];
    write_file_atomic((fs::path(plots) / (name + ".dat")).string(), bode_dat(fit, fr, states, static_cast<int>(j)));
    write_file_atomic((fs::path(plots) / (name + ".gp")).string(), bode_gp(model, states, name, coherence_min));
    const std::string why = draw(dir, name, gnuplot_exe);
    if (why.empty()) {
      md += fmt::format("![{0}]({0}.png)\n\n", name);
    } else {
      md += fmt::format("(not drawn: {})\n\n", why);
      if (warnings) warnings->push_back(why);
    }
  }
  return md;
}

}  // namespace amcgen
