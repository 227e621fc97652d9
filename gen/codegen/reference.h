#pragma once
// The double-precision reference (design/amcgen/control/, written from the equations independently of
// the templates) built from the same design.json as a generated package, and stepped on the package's
// input vectors: the oracle of `amcgen equiv`.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "amcgen/control/composite_controller.h"
#include "codegen/design_data.h"
#include "codegen/program.h"

namespace amcgen::codegen {

/// The generated step's inputs and outputs as control/'s structs (by the program's signal names).
struct ProgramIo {
  explicit ProgramIo(const Program& p);
  /// Sensors and the period's reference from an input vector (program.inputs order); the mode flags
  /// into `adaptive` and `impedance`.
  void to_reference(const std::vector<double>& in, Sensors& s, PeriodReference& r, bool& adaptive, bool& impedance) const;
  /// The input vector of (s, r) with the given modes.
  std::vector<double> from_reference(const Sensors& s, const PeriodReference& r, bool adaptive, bool impedance) const;
  /// The position of an input in the vector; throws std::logic_error for an unknown name.
  std::size_t index(const std::string& name) const;
  std::size_t inputs = 0;

 private:
  std::map<std::string, std::size_t> index_;
  double at(const std::vector<double>& in, const std::string& name) const;
};

class ReferenceStepper {
 public:
  ReferenceStepper(const DesignData& d, const Program& p);
  ~ReferenceStepper();
  /// Fresh controllers: the reference's amc_init().
  void reset();
  /// One period on an input vector. The modes come from the vector's flags and must stay the same from
  /// one reset() to the next (the reference holds one controller of each kind; the generated code resets
  /// the states of an inactive mode instead). Returns the outputs in program.outputs order.
  std::vector<double> step(const std::vector<double>& in, std::uint32_t& status);
  /// The state in program.states order (started, eta_hat, mu_hat, x_ck, x_cf, pid_integral).
  std::vector<double> states() const;
  /// The composite controller of a mode, for flying it in the simulator.
  PeriodController& controller(bool adaptive, bool impedance);
  const ProgramIo& io() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace amcgen::codegen
