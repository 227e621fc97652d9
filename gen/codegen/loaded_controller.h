#pragma once
// A generated package's host build flown in the simulator in place of the reference: the module
// PKG/build/host/amc_controller.so loaded with dlopen and called through its C ABI (amc_step_f64), as
// any other program or language would (issue 10, item 7, closed loop).
#include <memory>
#include <string>
#include <vector>

#include "amcgen/control/composite_controller.h"
#include "codegen/reference.h"

namespace amcgen::codegen {

class LoadedController : public PeriodController {
 public:
  /// Loads PKG's host build (throws std::runtime_error telling the user to `amcgen build PKG --for host`
  /// when it is missing) for the modes given (adaptive: the L1 loop, else the basic loop; impedance:
  /// the impedance arm, else the joint PID).
  LoadedController(const std::string& pkg, bool adaptive, bool impedance);
  ~LoadedController() override;
  /// Back to amc_init()'s state, as a newly loaded controller: many flights on one load (the campaign
  /// flies two legs per run; loading regenerates the package's program, ~0.6 s).
  void reset();
  ControlOutput step(const Sensors& s, const PeriodReference& r) override;
  /// mu_hat from the package's state, as the reference's diagnostics.
  Diagnostics diagnostics() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace amcgen::codegen
