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
//   eta_hat[k+1] = Phi eta_hat[k] + G_u u_ad[k] + G_mu mu_hat[k]                  eq. (16), exact ZOH
// where (C K_des)_d and (C F)_d are the zero-order-hold discretisations of the proper, minimal
// realisations of C(s) K_des and C(s) F(s), and zeta_d comes from the outer PD loop.
// The adaptive law uses the newest error (mu_hat[k] from eta_tilde[k]): its linearised error
// dynamics are  [e; m][k+1] = [[Phi - Ts Gamma G_mu P, G_mu], [-Ts Gamma P, I]] [e; m][k],
// whose spectral radius decides stability at the rate (adaptation_spectral_radius).
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "amcgen/control/basic_controller.h"
#include "amcgen/control/controllers.h"
#include "amcgen/numerics/state_space.h"

namespace amcgen {

struct AdaptiveLaw {
  double Ts = 0.0;
  Eigen::MatrixXd K;          ///< m x n inner loop
  Eigen::MatrixXd P;          ///< n x n, eq. (21)
  double Gamma = 0.0, M = 0.0, epsilon_mu = 0.0;
  Eigen::MatrixXd Phi, G_u, G_mu;  ///< predictor, exact ZOH of (A_bc, [B_bc, I])
  StateSpace CK_d;            ///< (C K_des)_d: zeta_d -> u_ad
  StateSpace CF_d;            ///< (C F)_d: mu_hat -> u_ad
  std::vector<std::string> outputs;
  OuterLoopGains outer;
};

/// Discretises the continuous design at Ts. CK and CF must be proper continuous systems.
AdaptiveLaw make_adaptive_law(const Eigen::MatrixXd& K, const Eigen::MatrixXd& A_bc, const Eigen::MatrixXd& B_bc,
                              const Eigen::MatrixXd& P, double Gamma, double M, double epsilon_mu,
                              const StateSpace& CK, const StateSpace& CF, std::vector<std::string> outputs,
                              double Ts, OuterLoopGains outer = {});

/// Spectral radius of the linearised discrete error dynamics above for a given Gamma.
double adaptation_spectral_radius(const AdaptiveLaw& law, double Gamma);
/// The largest Gamma with spectral radius < 1 (bisection to 1e-6 relative; +inf if none up to 1e12).
double adaptation_gamma_max(const AdaptiveLaw& law);
/// The same error dynamics with explicit Euler for both (16) and (18) (the naive discretisation),
/// for the refusal check.
double euler_spectral_radius(const Eigen::MatrixXd& A_bc, const Eigen::MatrixXd& P, double Gamma, double Ts);

/// Time-delay margin (s) of the sampled adaptive loop broken at the plant input: plant (A_b, B_b)
/// discretised by ZOH at Ts, the controller linearised (projection inactive, zeta_d = 0). Each input
/// channel i is opened with the others closed, l_i = L_ii - L_io (I + L_oo)^-1 L_oi with L the
/// loop transfer, and tau_i = PM_i / w_c at every gain crossover of l_i (the smallest counts);
/// the result is min_i tau_i (+inf when none crosses). The closed loop must be stable without delay.
/// Crossovers are found on a log grid of 4000 points from 1e-3 rad/s to Nyquist and refined by
/// bisection to 1e-10 relative.
double time_delay_margin(const AdaptiveLaw& law, const Eigen::MatrixXd& A_b, const Eigen::MatrixXd& B_b);

class AdaptiveVehicleController : public VehicleController {
 public:
  explicit AdaptiveVehicleController(AdaptiveLaw law);
  Eigen::Vector4d update(const Sensors& s, const VehicleReference& r) override;
  /// mu_hat (n entries).
  Eigen::VectorXd diagnostics() const override { return mu_hat_; }

  /// One step on an explicit eta and zeta_d (no outer loop): for hand-computed tests and code equivalence.
  Eigen::VectorXd step(const Eigen::VectorXd& eta, const Eigen::VectorXd& zeta_d);
  const Eigen::VectorXd& eta_hat() const { return eta_hat_; }
  const Eigen::VectorXd& mu_hat() const { return mu_hat_; }

 private:
  AdaptiveLaw law_;
  Eigen::VectorXd eta_hat_, mu_hat_, x_ck_, x_cf_;
  bool started_ = false;
};

}  // namespace amcgen
