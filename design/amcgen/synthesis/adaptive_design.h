#pragma once
// `amcgen design`: the adaptive flight controller of Sec. 3.2 designed and verified from a spec.
//
//  1. inner loop K (import | lqr | hinf), A_bc = A_b - B_b K, B_bc = B_b, C_b (eq. (15)), checked Hurwitz
//     ("inner loop stabilises A_b - B_b K"; when it fails, steps 2, 6 and 7 are reported as not run)
//  2. P_bc from A_bc^T P + P A_bc = -I (eq. (21)) with its residual
//  3. the disturbance bound M (Sec. 3.2; disturbance_bound.h)
//  4. structure of H_b(s): relative degrees, decoupling matrix, zeros; K_des (eq. (22))
//  5. C(s) from the spec, or `auto`: each channel's order from the relative degrees, bandwidth and
//     damping tuned (widest bandwidth with the L1 conditions holding and the sampled adaptation stable)
//  6. conditions (23) and bounds (29), (32), (34), (35) (l1_conditions.h)
//  7. the discrete implementation at the target rate (adaptive_controller.h): spectral radius of the
//     linearised error dynamics, the largest stable Gamma, and the refusal of naive Euler
//  8. the inner loop's disk margins at the plant input against the requirement
// The result is design.json (the interface to the code generator) and design.md.
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "amcgen/control/adaptive_controller.h"
#include "amcgen/model/spec.h"
#include "amcgen/synthesis/l1_conditions.h"

namespace amcgen {

struct DiscreteCheck {
  double rate_hz = 0.0;
  double spectral_radius = 0.0;  ///< of the linearised error dynamics with the spec's Gamma
  bool stable = false;
  double gamma_max = 0.0;        ///< largest Gamma with spectral radius < 1
  double euler_spectral_radius = 0.0;  ///< naive explicit Euler of (16) and (18), for comparison
  std::string method;
  double time_delay_margin_s = 0.0;  ///< of the sampled adaptive loop at the plant input
  bool closed_loop_stable = false;   ///< the linearised sampled loop (plant + predictor + law + filter)
};

struct AdaptiveDesign {
  std::string spec_file, spec_name;
  std::vector<std::string> states, inputs, outputs;
  Eigen::MatrixXd K, A_bc, B_bc, C_b;
  bool stabilising = false;  ///< A_bc Hurwitz; otherwise P, the L1 analysis and the law are not computed
  Eigen::MatrixXd P;
  double P_residual = 0.0;
  double M = 0.0, M_raw = 0.0;
  Eigen::VectorXd q_worst;
  std::string identified_on;  ///< hover_model.identified_on: the body mu_m's accelerations are of
  double Gamma = 0.0, epsilon_mu = 0.0;
  double k_sp = 0.0;  ///< 1/s, adaptive.predictor_gain: the predictor's error feedback (adaptive_analysis.h)
  std::vector<int> relative_degrees;
  Eigen::MatrixXd decoupling;
  Eigen::VectorXcd zeros;
  std::optional<Eigen::MatrixXd> K_des;
  std::string K_des_why;
  FilterChannels filter;
  bool filter_tuned = false;
  L1Analysis l1;
  DiscreteCheck discrete;
  std::optional<AdaptiveLaw> law;  ///< the sampled controller, when every piece exists
  nlohmann::json margins;          ///< inner loop disk margins and the requirement
  std::vector<Condition> checks;   ///< everything decided, in order (L1 conditions, discrete, margins)
  bool pass = false;
};

/// Third-order (or order k) filter w^k / ((s + w)(s^2 + 2 zeta w s + w^2)...) with unit DC gain:
/// a real pole and complex pairs sharing w (k odd), or pairs only (k even).
std::pair<std::vector<double>, std::vector<double>> lowpass(int order, double w, double zeta);

/// Designs and verifies; never throws for a design that fails a check (the result says why), throws
/// InputError / std::invalid_argument only for input that cannot be designed at all.
AdaptiveDesign design_adaptive(const Spec& spec);

/// When the design fails: a changed output choice and/or filter that passes, with its own design
/// (outputs from u, v, w, psi, r, phi, theta; filters from relative degrees). Empty if none found.
std::optional<AdaptiveDesign> propose_fix(const Spec& spec, std::string* what);

/// design.json (keys are a contract with the generator: inner_loop.K, closed_loop.A_bc, closed_loop.B_bc,
/// lyapunov.P, lyapunov.residual, disturbance_bound.M, filter.channels, K_des, K_des_why, conditions,
/// discrete {rate_hz, spectral_radius, stable, gamma_max}, verdict, ...).
nlohmann::json design_json(const AdaptiveDesign& d);

/// design.md: every matrix, condition and bound in plain words.
std::string design_markdown(const AdaptiveDesign& d, const std::optional<AdaptiveDesign>& proposal,
                            const std::string& proposal_what);

}  // namespace amcgen
