#include "codegen/model_run.h"

#include <stdexcept>

#include "codegen/fixed_interpret.h"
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

ModelRun run_fixed(const Program& p, const VectorSet& v) {
  FixedInterpreter I(p);
  ModelRun r;
  for (const VectorRecord& rec : v.records) {
    if (rec.kind == 'R') I.init();
    if (rec.kind == 'S') I.set_states(to_raw(p, p.states, rec.values));
    if (rec.kind != 'I') continue;
    I.step(to_raw(p, p.inputs, rec.values));
    r.outputs.push_back(to_double(p, p.outputs, I.outputs()));
    r.states.push_back(to_double(p, p.states, I.states()));
    r.status.push_back(I.status());
  }
  return r;
}

}  // namespace

ModelRun run_model(const Program& p, Numeric n, const VectorSet& v) {
  switch (n) {
    case Numeric::float64: return run<double>(p, v);
    case Numeric::float32: return run<float>(p, v);
    case Numeric::fixed32: return run_fixed(p, v);
  }
  throw std::logic_error("run_model: unknown numeric type");
}


}  // namespace amcgen::codegen
