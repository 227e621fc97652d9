#include "codegen/loaded_controller.h"

#include <dlfcn.h>

#include <filesystem>
#include <stdexcept>

#include "codegen/build.h"
#include "codegen/generate.h"
#include "codegen/package.h"

namespace amcgen::codegen {

namespace fs = std::filesystem;

struct LoadedController::Impl {
  void* handle = nullptr;
  unsigned (*state_size)() = nullptr;
  void (*init)(void*) = nullptr;
  void (*step)(void*, const double*, double*, std::uint32_t*) = nullptr;
  void (*get_state)(const void*, double*) = nullptr;
  std::vector<unsigned char> state;  // an amc_state
  Program program;
  std::unique_ptr<ProgramIo> io;
  std::vector<std::size_t> mu_hat;  // positions of mu_hat in the state
  bool adaptive = false, impedance = false;

  template <class F>
  void sym(F& f, const char* name) {
    f = reinterpret_cast<F>(dlsym(handle, name));
    if (!f) throw std::runtime_error(std::string("the controller module has no ") + name);
  }
};

LoadedController::LoadedController(const std::string& pkg, bool adaptive, bool impedance)
    : impl_(std::make_unique<Impl>()) {
  const PackageBuild b = existing_build(pkg, BuildFor::host);
  impl_->handle = dlopen(fs::absolute(b.module).c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!impl_->handle) throw std::runtime_error(std::string("cannot load ") + b.module + ": " + dlerror());
  impl_->sym(impl_->state_size, "amc_state_size");
  impl_->sym(impl_->init, "amc_init");
  impl_->sym(impl_->step, "amc_step_f64");
  impl_->sym(impl_->get_state, "amc_state_get_f64");
  // The package's interface: the program it was generated from (its design.json).
  const DesignData d = read_design((fs::path(pkg) / "design.json").string());
  const nlohmann::json man = nlohmann::json::parse(read_file_bytes((fs::path(pkg) / "manifest.json").string()));
  impl_->program = generate_sources(d, load_target(man.at("target").get<std::string>()),
                                    numeric_from_name(man.at("numeric").get<std::string>()))
                       .program;
  impl_->io = std::make_unique<ProgramIo>(impl_->program);
  for (std::size_t i = 0; i < impl_->program.states.size(); ++i)
    if (impl_->program[impl_->program.states[i]].name.rfind("mu_hat_", 0) == 0) impl_->mu_hat.push_back(i);
  reset();
  impl_->adaptive = adaptive;
  impl_->impedance = impedance;
}

void LoadedController::reset() {
  impl_->state.assign(impl_->state_size(), 0);
  impl_->init(impl_->state.data());
}

LoadedController::~LoadedController() {
  if (impl_ && impl_->handle) dlclose(impl_->handle);
}

ControlOutput LoadedController::step(const Sensors& s, const PeriodReference& r) {
  const std::vector<double> in = impl_->io->from_reference(s, r, impl_->adaptive, impl_->impedance);
  std::vector<double> y(impl_->program.outputs.size());
  std::uint32_t status = 0;
  impl_->step(impl_->state.data(), in.data(), y.data(), &status);
  ControlOutput o;
  for (int k = 0; k < 4; ++k) o.u_b(k) = y[static_cast<std::size_t>(k)];
  for (std::size_t k = 0; k < 3; ++k) o.tau[k] = y[4 + k];
  o.status = status;
  return o;
}

Diagnostics LoadedController::diagnostics() const {
  if (!impl_->adaptive) return Diagnostics();
  std::vector<double> x(impl_->program.states.size());
  impl_->get_state(impl_->state.data(), x.data());
  Diagnostics d(static_cast<Eigen::Index>(impl_->mu_hat.size()));
  for (std::size_t i = 0; i < impl_->mu_hat.size(); ++i) d(static_cast<Eigen::Index>(i)) = x[impl_->mu_hat[i]];
  return d;
}

}  // namespace amcgen::codegen
