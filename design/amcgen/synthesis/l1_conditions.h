#pragma once
// The conditions (23) on the filter C(s) and the bounds (29), (32), (34), (35) of the paper's
// adaptive design (Sec. 3.2), each decided structurally first and then, where it is a norm,
// computed as a certified L1 bracket.
//
//   (23a) C(s) strictly proper and stable with C(0) = I
//   (23b) ||C(s) H_b^-1(s)||_L1 finite:     C H_b^-1 proper (relative degrees) and stable (H_b's
//                                           transmission zeros in the open left half plane)
//   (23c) ||H_beta(s) (I - B_bc C(s) F(s))||_L1 finite, F = H_b^-1 C_b H_beta, H_beta = (sI - A_bc)^-1
//   (29)  ||eta_tilde|| <= sqrt(4 M^2 / (lambda_min(P) Gamma))
//   (32)  ||eta_r|| <= ||H_bu_eta C K_des||_L1 ||zeta_d|| + ||H_beta (I - B C F)||_L1 M
//   (34)  ||eta_r - eta|| <= ||H_bu_eta C H_b^-1 C_b||_L1 * (29)
//   (35)  ||u_r - u_ad|| <= ||C H_b^-1 C_b||_L1 * (29)
// C(s) F(s) is realised as one proper, minimal system (polynomial_ss.h), never as an improper factor.
#include <optional>
#include <string>
#include <vector>

#include "amcgen/numerics/state_space.h"

namespace amcgen {

struct Condition {
  std::string name;     ///< e.g. "(23b) ||C H_b^-1||_L1 finite"
  std::string channel;  ///< an input/output name, or "all"
  bool holds = false;
  std::string why;      ///< plain words
  std::optional<double> l1_lower, l1_upper;
};

struct FilterChannels {
  std::vector<std::vector<double>> num, den;  ///< one SISO c_i(s) per input, descending powers of s
};

struct L1Analysis {
  std::vector<Condition> conditions;
  bool all_hold = false;
  std::optional<StateSpace> CK;  ///< C(s) K_des, proper and minimal (when K_des exists)
  std::optional<StateSpace> CF;  ///< C(s) F(s), proper and minimal (when it exists)
  double eta_tilde_bound = 0.0;  ///< (29)
  std::optional<double> l1_HuCK, l1_HetaICF, l1_HuCHinvCb, l1_CHinvCb;  ///< upper ends of the brackets
  std::optional<double> bound_32_zeta_gain, bound_32_mu_gain, bound_34, bound_35;
};

/// closed = (A_bc, B_bc, C_b, 0) of eq. (15); K_des from desired_gain (may be empty);
/// P of eq. (21); Gamma, M of eqs. (18), (26). names: input names then output names for messages.
L1Analysis check_l1_conditions(const StateSpace& closed, const std::optional<Eigen::MatrixXd>& K_des,
                               const FilterChannels& filter, const Eigen::MatrixXd& P, double Gamma, double M,
                               const std::vector<std::string>& input_names = {},
                               const std::vector<std::string>& output_names = {});

/// The diagonal C(s) of the channels.
StateSpace filter_system(const FilterChannels& filter);

}  // namespace amcgen
