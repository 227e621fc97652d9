#pragma once
// The reference implementation of the sampled adaptive flight controller (paper Sec. 3.2, Fig. 4),
// in double precision, written from the equations and independent of any code template: the
// oracle that generated code is checked against.
//
// At each sample k (period Ts) with the measured eta[k]:
//   eta_tilde = eta_hat[k] - eta[k]                                               eq. (17)
//   mu_hat[k] = mu_hat[k-1] + Ts Gamma Proj(mu_hat[k-1], -P eta_tilde), |mu_hat| <= M   eq. (18)-(20)
//   u_ad[k]   = (C K_des)_d zeta_d - (C F)_d mu_hat                               eq. (22)
//   u_b[k]    = -K eta[k] + u_ad[k]                                               eq. (15)
//   eta_hat[k+1] = Phi eta_hat[k] + G_u u_ad[k] + G_mu mu_hat[k] + G_eta eta[k]   eq. (16), exact ZOH
// where (C K_des)_d and (C F)_d are the zero-order-hold discretisations of the proper, minimal
// realisations of C(s) K_des and C(s) F(s), and zeta_d comes from the outer PD loop. The predictor (16)
// carries the error feedback -k_sp (eta_hat - eta): Phi, G_u, G_mu and G_eta are the exact ZOH of
// (A_bc - k_sp I, [B_bc, I, k_sp I]) with eta held over the period (synthesis/adaptive_analysis.h);
// k_sp = 0 (G_eta = 0) is the paper's predictor.
// The design-time parts (the discretisation, the stability and delay-margin analyses of this
// sampled law) are synthesis/adaptive_analysis.h.
//
// Flight code: run-time sizes with fixed capacities (no heap), checked once at construction.
#include <Eigen/Dense>

#include "amcgen/control/basic_controller.h"
#include "amcgen/control/controllers.h"
#include "amcgen/control/projection.h"

namespace amcgen {

constexpr int kMaxEta = kMaxMu;      ///< states n of eta_b
constexpr int kMaxInputs = 4;        ///< inputs m of u_b
constexpr int kMaxFilterStates = 32; ///< states of each filter realisation (4 channels of order <= 8)

template <int Rows, int Cols>
using CapMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, Rows, Cols>;
using EtaVector = MuVector;
using InputVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxInputs, 1>;
using FilterState = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxFilterStates, 1>;

/// A discrete realisation x[k+1] = A x[k] + B v[k], y[k] = C x[k] + D v[k] with at most MaxIn inputs
/// and kMaxInputs outputs.
template <int MaxIn>
struct DiscreteFilter {
  CapMatrix<kMaxFilterStates, kMaxFilterStates> A;
  CapMatrix<kMaxFilterStates, MaxIn> B;
  CapMatrix<kMaxInputs, kMaxFilterStates> C;
  CapMatrix<kMaxInputs, MaxIn> D;
};

/// Everything the per-step law needs, as plain matrices (n states, m inputs, the design's outputs).
struct AdaptiveLaw {
  double Ts = 0.0;                        ///< s
  CapMatrix<kMaxInputs, kMaxEta> K;       ///< m x n inner loop
  CapMatrix<kMaxEta, kMaxEta> P;          ///< n x n, eq. (21)
  double Gamma = 0.0, M = 0.0, epsilon_mu = 0.0;
  CapMatrix<kMaxEta, kMaxEta> Phi;        ///< n x n predictor, exact ZOH of (A_bc - k_sp I, [B_bc, I, k_sp I])
  CapMatrix<kMaxEta, kMaxInputs> G_u;     ///< n x m
  CapMatrix<kMaxEta, kMaxEta> G_mu;       ///< n x n
  CapMatrix<kMaxEta, kMaxEta> G_eta;      ///< n x n, the error feedback's k_sp eta input (0 without it)
  DiscreteFilter<kMaxOutputs> CK_d;       ///< (C K_des)_d: zeta_d -> u_ad
  DiscreteFilter<kMaxEta> CF_d;           ///< (C F)_d: mu_hat -> u_ad
  OutputList outputs;                     ///< zeta_d's outputs, in order
  OuterLoopGains outer;
};

/// The law's step and its state. update() flies the 9-state, 4-input law; step() takes any sizes
/// within the capacities (for hand-computed tests and code equivalence).
class AdaptiveVehicleController : public VehicleController {
 public:
  /// Throws std::invalid_argument if the law's sizes disagree or exceed the capacities, a matrix is
  /// not finite, Ts <= 0, Gamma < 0, or M, epsilon_mu are not positive. A law of other than 9 states and
  /// 4 inputs is accepted for step(); its update() returns a NaN command (kStatusNonFiniteOutput upstream).
  explicit AdaptiveVehicleController(AdaptiveLaw law);
  Eigen::Vector4d update(const Sensors& s, const VehicleReference& r) override;
  void revert() override { state_ = previous_; }
  std::uint32_t status() const override { return status_; }
  /// mu_hat (n entries).
  Diagnostics diagnostics() const override { return state_.mu_hat; }
  /// [eta_hat; mu_hat; x_ck; x_cf]; set_state() also marks the predictor started.
  ControllerState state() const override;
  void set_state(const ControllerState& x) override;

  /// One step on an explicit eta (n) and zeta_d (outputs), no outer loop: u_b (m).
  InputVector step(const EtaVector& eta, const ZetaVector& zeta_d);
  const EtaVector& eta_hat() const { return state_.eta_hat; }
  const EtaVector& mu_hat() const { return state_.mu_hat; }
  const FilterState& x_ck() const { return state_.x_ck; }  ///< (C K_des)_d's state
  const FilterState& x_cf() const { return state_.x_cf; }  ///< (C F)_d's state
  bool started() const { return state_.started; }          ///< the predictor has taken its first measurement
  const AdaptiveLaw& law() const { return law_; }

 private:
  struct State {
    EtaVector eta_hat, mu_hat;
    FilterState x_ck, x_cf;
    bool started = false;
  };
  AdaptiveLaw law_;
  State state_, previous_;
  std::uint32_t status_ = 0;
  bool flies_ = false;  // 9 states, 4 inputs
};

}  // namespace amcgen
