#include "codegen/simulated_ranges.h"

#include <algorithm>
#include <cmath>

#include "codegen/formats.h"
#include "codegen/interpret.h"

namespace amcgen::codegen {

std::vector<double> simulated_magnitudes(const Program& p, const std::vector<VectorSet>& vectors) {
  std::vector<double> m(p.signals.size(), 0.0);
  Interpreter<double> I(p);
  for (const VectorSet& set : vectors)
    for (const VectorRecord& rec : set.records) {
      if (rec.kind == 'R') I.init();
      if (rec.kind == 'S') I.set_states(rec.values);
      if (rec.kind != 'I') continue;
      I.step(rec.values);
      if (I.status() & 0x3u) continue;  // a refused step (non-finite): its values are not the controller's
      const std::vector<double>& v = I.values();
      for (const Op& op : p.ops) {
        const double x = std::fabs(v[static_cast<std::size_t>(op.y)]);
        if (std::isfinite(x)) m[static_cast<std::size_t>(op.y)] = std::max(m[static_cast<std::size_t>(op.y)], x);
      }
    }
  return m;
}

void narrow_to_simulated(Program& p, const std::vector<VectorSet>& vectors, double margin) {
  const std::vector<double> m = simulated_magnitudes(p, vectors);
  std::vector<bool> constant(p.signals.size(), false);
  for (const Op& op : p.ops)
    if (op.kind == OpKind::sum && op.terms.empty()) constant[static_cast<std::size_t>(op.y)] = true;
  for (std::size_t i = 0; i < p.signals.size(); ++i) {
    Signal& s = p.signals[i];
    if (s.kind != SignalKind::temp || s.type != SignalType::real || constant[i] || !(m[i] > 0.0)) continue;
    const double b = margin * m[i];
    if (b >= s.range.max_abs()) continue;
    s.range.lo = std::max(s.range.lo, -b);
    s.range.hi = std::min(s.range.hi, b);
  }
  assign_formats(p);
}

}  // namespace amcgen::codegen
