#include "codegen/model_run.h"

#include <stdexcept>

#include "codegen/interpret.h"

namespace amcgen::codegen {

namespace {

template <class Real>
std::vector<Real> to_real(const std::vector<double>& x) {
  return std::vector<Real>(x.begin(), x.end());
}
template <class Real>
std::vector<double> to_double(const std::vector<Real>& x) {
  return std::vector<double>(x.begin(), x.end());
}

template <class Real>
ModelRun run(const Program& p, const VectorSet& v) {
  Interpreter<Real> I(p);
  ModelRun r;
  for (const VectorRecord& rec : v.records) {
    if (rec.kind == 'R') I.init();
    if (rec.kind == 'S') I.set_states(to_real<Real>(rec.values));
    if (rec.kind != 'I') continue;
    I.step(to_real<Real>(rec.values));
    r.outputs.push_back(to_double(I.outputs()));
    r.states.push_back(to_double(I.states()));
    r.status.push_back(I.status());
  }
  return r;
}

}  // namespace

ModelRun run_model(const Program& p, Numeric n, const VectorSet& v) {
  switch (n) {
    case Numeric::float64: return run<double>(p, v);
    case Numeric::float32: return run<float>(p, v);
    case Numeric::fixed32: break;
  }
  throw std::logic_error("run_model: fixed32 needs fixed_interpret.h");
}

std::vector<double> package_view(const Program& p, Numeric n, const std::vector<double>& in) {
  (void)p;
  if (n == Numeric::float32) return to_double(to_real<float>(in));
  if (n == Numeric::float64) return in;
  throw std::logic_error("package_view: fixed32 needs fixed_interpret.h");
}

}  // namespace amcgen::codegen
