#pragma once
// The controllers by name, for the command line and the batch runs: one place that knows which
// controllers exist and how each is built from the spec.
//
//   vehicle: basic     BasicVehicleController, u_b = -K eta_b + K_des zeta_{b,d} (Sec. 3.2)
//            adaptive  AdaptiveVehicleController, the L1-type augmentation of eqs. (16)-(23)
//   arm:     pid       JointPid with default_joint_pid_gains (Sec. 3.4.2's "ordinary" controller)
//            joint     the same PID: joint-space control of the planner's joint references
//            impedance ImpedanceController, the position-based impedance law of eqs. (38)-(39),
//                      with the spec's K_P, K_D or the tuned ones (impedance_design.h)
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "amcgen/control/controllers.h"
#include "amcgen/model/spec.h"
#include "amcgen/sim/simulator.h"

namespace amcgen {

std::vector<std::string> vehicle_controller_names();  ///< basic, adaptive
std::vector<std::string> arm_controller_names();      ///< pid, joint, impedance

/// The platform controller `name` for the spec, sampled at opts.rate_hz.
/// basic: K = inner_loop_gain(spec) (through inner_closed_loop) and K_des = desired_gain(closed, outputs).
/// Throws std::invalid_argument for an unknown name (listing the known ones), std::domain_error
/// carrying desired_gain's `why` when K_des does not exist (or the adaptive design's failed
/// checks), and whatever inner_closed_loop throws.
std::unique_ptr<VehicleController> make_vehicle_controller(const std::string& name, const Spec& spec,
                                                           const SimulationOptions& opts);

/// The arm controller `name` for the spec's arm, sampled at opts.rate_hz (> 0).
/// Throws std::invalid_argument for an unknown name or a non-positive rate; impedance: whatever
/// impedance_gains throws (std::domain_error when the tuning finds no feasible gains).
std::unique_ptr<ArmController> make_arm_controller(const std::string& name, const Spec& spec,
                                                   const SimulationOptions& opts);

}  // namespace amcgen
