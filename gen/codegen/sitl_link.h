#pragma once
// Software in the loop: the package's flight application, cross-compiled for the target and run under its
// emulator (qemu-arm for the Navio2), flown by the host simulator in lock-step as a PeriodController.
// The link listens on a TCP port of 127.0.0.1, starts PKG/build/target/amc_flight --sitl PORT --log LOG,
// and per control period sends the input vector of amc_step_f64 (the measurements, the host planner's
// reference, the mode flags; ProgramIo::from_reference) and reads back what the application applied
// (templates/runtime/sitl_hal.hpp gives the protocol). The mission runs on the host (the simulator's
// MotionPlanner), so the application flies exactly the native flight's references; what runs in the
// application is the watchdog, the generated controller, the mixer and the log. With a mission file the
// application flies its on-board mission instead (amc_flight --mission: the reference and a sweep's
// addition to u_b are the application's; the host's planner still runs for its own log's reference).
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "amcgen/control/composite_controller.h"

namespace amcgen::codegen {

class SitlLink : public PeriodController {
 public:
  /// Starts the application of PKG's target build (throws std::runtime_error telling the user to
  /// `amcgen build PKG --for target` when it is missing, or when the application does not connect
  /// within 30 s or announces other input or output counts than the package's, or when
  /// the application exits before connecting (a bad mission file; its reason on stderr).
  SitlLink(const std::string& pkg, bool adaptive, bool impedance, const std::string& log_path,
           const std::string& mission_path = "");
  ~SitlLink() override;
  /// One period in lock-step. Throws std::runtime_error when the application has gone.
  ControlOutput step(const Sensors& s, const PeriodReference& r) override;

  /// Ends the flight and returns the application's summary (its last stdout line, JSON: periods,
  /// overruns, safe_periods, log_records, tick_us_mean, ...).
  nlohmann::json finish();
  long safe_periods() const { return safe_periods_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long safe_periods_ = 0;
};

}  // namespace amcgen::codegen
