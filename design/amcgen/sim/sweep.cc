#include "amcgen/sim/sweep.h"

#include <cmath>
#include <string>

namespace amcgen {

double SweepSpec::end() const {
  const double n = static_cast<double>(channels.size());
  return channels.empty() ? start : start + n * duration + (n - 1.0) * gap;
}

const std::vector<std::string>& sweep_channel_names() {
  static const std::vector<std::string> names = {"alt", "rol", "pit", "yaw"};
  return names;
}

Eigen::Vector4d sweep_input(const SweepSpec& s, double t) {
  Eigen::Vector4d d = Eigen::Vector4d::Zero();
  const double slot = s.duration + s.gap;
  const double from_start = t - s.start;
  if (from_start < 0.0 || s.channels.empty()) return d;
  const auto k = static_cast<std::size_t>(std::floor(from_start / slot));
  const double tau = from_start - static_cast<double>(k) * slot;
  if (k >= s.channels.size() || tau > s.duration) return d;
  const double T_lead = 4.0 * M_PI / s.omega_lo, T_log = s.duration - T_lead;
  const double ratio = s.omega_hi / s.omega_lo;
  const double phi = tau <= T_lead
                         ? s.omega_lo * tau
                         : s.omega_lo * T_lead +
                               s.omega_lo * T_log * (std::pow(ratio, (tau - T_lead) / T_log) - 1.0) / std::log(ratio);
  d(s.channels[k]) = s.amplitude[k] * std::sin(phi);
  return d;
}

}  // namespace amcgen
