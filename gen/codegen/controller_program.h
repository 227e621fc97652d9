#pragma once
// The composite controller of Fig. 3 for one control period, as a Program (program.h): what
// `amcgen generate` emits as amc_step(). Written from the paper's equations, independently of the
// double-precision reference in design/amcgen/control/ that the generated code is checked against.
//
// Inputs (amc_input, in this order): the measurements of Sensors (p_n, Phi, v_b, w_b, q, qd), the
// platform reference (p_d, v_d, psi_d), the arm's joint reference (q_d, qd_d) and end-effector
// reference (p_e_d, pd_e_d, pdd_e_d), and four flags: `adaptive` (the L1 loop of Sec. 3.2, else
// the basic loop), `impedance` (eq. (38), else the joint PID), `arm_earth` (p_e_d and pd_e_d are an
// earth-frame target: the per-period drift compensation of the motion planner makes the body-frame
// reference; else they are body-frame already), `arm_ref_held` (the mission held its last reachable
// reference: passed through to status bit 6, as control/'s PeriodReference::held).
//
// One period:
//   1. every input finite? (else: no state changes, zero outputs, status bit non_finite_input)
//   2. the arm's body-frame reference:  ^b p_e,d = R^T (p_e,d - p_b),  ^b pd_e,d = R^T pd_e,d - v_b - w_b x ^b p_e,d
//   3. the platform: eta_b, the outer PD loop -> zeta_b,d; basic u = -K eta + K_des zeta_d (eq. (22), mu_hat = 0);
//      adaptive: eqs. (17), (18)-(20) with the radial clip, (22), (15), (16) (control/adaptive_controller.h)
//   4. the arm: the impedance law (38)-(39) in its bounded form with the damped least-squares J^#
//      (control/impedance.h) and the servos' virtual stops, or the joint PID
//   5. saturation: u_b to [-1, 1], tau to +-tau_max; non-finite result -> zero outputs, status bit
// States not used in the active mode are reset (the adaptive loop restarts its predictor from the
// measurement when it is switched on; the PID's integral restarts from 0).
#include <array>
#include <string>

#include "codegen/design_data.h"
#include "codegen/program.h"

namespace amcgen::codegen {

/// The declared ranges of the measurements and references (targets/<target>/target.yaml): the domain
/// in which the Q formats and error bounds hold. An input outside its range sets status bit
/// input_out_of_range (fixed32 saturates it).
struct InputRanges {
  double position_m = 16.0;       ///< |p_n|, |p_d|, |p_e,d| (earth)
  double velocity_mps = 10.0;     ///< |v_b|, |v_d|, |pd_e,d|
  double rate_radps = 10.0;       ///< |w_b|
  double yaw_rad = 6.3;           ///< |psi|, |psi_d| (roll and pitch: +-pi)
  double joint_margin_rad = 1.0;  ///< q in [q_min - margin, q_max + margin]
  double joint_rate_radps = 10.0; ///< |qd|, |qd_d|
  double accel_mps2 = 20.0;       ///< |pdd_e,d|
};

/// Status word bits (amc_output.status).
enum StatusBit : int {
  kNonFiniteInput = 0,
  kNonFiniteOutput = 1,
  kUbSaturated = 2,
  kTauSaturated = 3,
  kMuHatOnBoundary = 4,
  kArmDamped = 5,
  kArmRefHeld = 6,  ///< the input flag arm_ref_held: the mission held the last reachable arm reference
  kInputOutOfRange = 7,
};

/// Builds the step, with the analytic range of every signal (ranges.h; the states' declared ranges from
/// the design: state_bounds.h) and its fixed32 format (formats.h). Throws std::invalid_argument when the
/// design does not fit the generator's shape (9 states, 4 inputs, outputs among u, v, w, psi, r; a 3-DOF
/// arm) or a filter of the adaptive loop is not stable.
Program controller_program(const DesignData& d, const InputRanges& ranges);

}  // namespace amcgen::codegen
