#pragma once
// Structured H-infinity synthesis of the inner loop's static state feedback u_b = -K eta_b + u_ad
// (Sec. 3.2: "the structural controller parameters can be tuned by solving the H-infinity norm
// optimization problem satisfying the stability margin constraint", refs. [31], [33]).
//
// Closed loop of eq. (4) with K: A_bc = A - B K. Two disturbance entries define the channels:
// d_i at the plant input (u = -K eta + d_i) and mu_m at the states (eta' = A eta + B u + mu_m):
//
//   W_S:  S_i(s) = I - K (sI - A_bc)^-1 B          m x m  input sensitivity (I + K (sI - A)^-1 B)^-1
//   W_T:  T_i(s) = K (sI - A_bc)^-1 B              m x m  complementary input sensitivity I - S_i
//   W_u:  K (sI - A_bc)^-1                         m x n  control effort from mu_m (the KS channel)
//   W_e:  C_b (sI - A_bc)^-1                       p x n  output error zeta_b from mu_m
//
// Each weight is a SISO w(s) = num(s)/den(s) applied as w(s) I to the channel's outputs. The
// objective is the worst weighted channel,
//
//   J(K) = max_{weights k} || w_k(s) G_k(s) ||_inf,
//
// minimised subject to
//   - the multiloop disk margin at the plant input (balanced disk, sigma = 0; amcgen/disk_margin.h)
//     alpha(K) = 1 / sup_w mu(S_i(jw) - I/2) >= alpha_min, where alpha_min is the larger of
//     2 (g - 1)/(g + 1), g = 10^(gain_db/20), and 2 tan(phase_deg/2) (the disk that gives both);
//   - spectral_abscissa(A_bc) <= spectral_abscissa_max (when not given: <= -1e-6 /s, i.e. strictly
//     stable with room for hinf_norm's imaginary-axis test).
//
// References: P. Apkarian, D. Noll, "Nonsmooth H-infinity synthesis", IEEE TAC 51(1), 2006 (the
// structured, non-smooth formulation); P. Seiler, A. Packard, P. Gahinet, "An Introduction to
// Disk Margins", IEEE CSM 40(5), 2020; M. J. D. Powell, "A direct search optimization method
// that models the objective and constraint functions by linear interpolation", 1994 (COBYLA).
#include <Eigen/Dense>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "amcgen/model/spec.h"
#include "amcgen/numerics/disk_margin.h"
#include "amcgen/numerics/hinf_norm.h"
#include "amcgen/numerics/state_space.h"

namespace amcgen {

/// The synthesis problem: plant (A, B), the output selection C_b used by W_e, weights and bounds.
struct HinfProblem {
  Eigen::MatrixXd A;    ///< n x n
  Eigen::MatrixXd B;    ///< n x m
  Eigen::MatrixXd C_b;  ///< p x n (only read when W_e is given)
  std::map<std::string, TransferFunctionSpec> weights;  ///< names from hinf_weight_names(), >= 1
  DiskMarginSpec margins;                               ///< required multiloop disk margin
  std::optional<double> spectral_abscissa_max;          ///< < 0 when given
};

struct HinfOptions {
  /// Extra starting gains (m x n each), tried after the built-in starts.
  std::vector<Eigen::MatrixXd> extra_starts;
  int max_evaluations = 600;  ///< per COBYLA run (one run per start and grid round)
  int rounds = 2;              ///< grid/D-scaling refinement rounds per start
  /// The search asks for alpha >= alpha_min (1 + alpha_safety) on its grid so that peaks
  /// between grid points rarely take the certified margin below alpha_min.
  double alpha_safety = 0.01;
  double norm_rel_tol = 1e-10;  ///< hinf_norm's bracket tolerance for the certification
};

/// What became of one start.
struct HinfStart {
  std::string name;
  double initial_norm = 0.0;      ///< certified J at the start (+inf if unstable)
  bool initial_feasible = false;  ///< the start itself meets the constraints
  double final_norm = 0.0;        ///< certified J after the search (+inf if it ended unstable)
  bool feasible = false;          ///< the searched gain meets the constraints (certified)
  DiskMargin multiloop{};         ///< certified margin of the searched gain
  double spectral_abscissa = 0.0;
  int evaluations = 0;
};

struct HinfSynthesis {
  bool feasible = false;
  /// Empty when feasible; otherwise names the unmet constraint and the best values reached.
  std::string why;
  Eigen::MatrixXd K;  ///< m x n: the best feasible gain (or, when infeasible, the least violating)
  /// Certified bracket norm_lower <= J(K) <= norm_upper (hinf_norm per weight, max over weights).
  double norm_lower = 0.0, norm_upper = 0.0;
  std::string worst_weight;                      ///< the weight attaining J(K)
  std::map<std::string, HinfNorm> weighted_norms;  ///< || w_k G_k ||_inf per weight
  DiskMargin multiloop{};                        ///< disk_margins(P, K).multiloop, P = (A, B, I, 0)
  double alpha_min = 0.0;                        ///< the disk size the constraint asks for
  double spectral_abscissa = 0.0;                ///< max Re lambda(A - B K)
  int start = -1;                                ///< index into starts of the winner
  std::string start_name;
  int evaluations = 0;  ///< closed-loop grid evaluations over all starts and rounds
  std::vector<HinfStart> starts;
};

/// alpha_min = max(2 (g - 1)/(g + 1), 2 tan(phase/2)), g = 10^(gain_db/20): the smallest balanced
/// disk whose gain interval covers +-gain_db and whose phase margin covers +-phase_deg
/// (inverting disk_from_alpha at sigma = 0). Throws std::invalid_argument unless gain_db > 0 and
/// 0 < phase_deg < 90.
double hinf_alpha_min(const DiskMarginSpec& margins);

/// The weighted channel w_k(s) G_k(s) of weight `name` (file comment) for the gain K, as a
/// state-space system (the channel's realisation on A_bc in series with diag(w_k, ..., w_k)).
/// Throws std::invalid_argument for an unknown name (listing the allowed ones), a weight that is
/// not in p, or mismatched dimensions.
StateSpace hinf_weighted_channel(const HinfProblem& p, const Eigen::MatrixXd& K, const std::string& name);

/// The objective on a frequency grid, the quantity the search minimises:
///   J_grid(K) = max_k max_{w in omega} |w_k(jw)| sigma_max(G_k(jw))  <=  J(K)
/// (omega in rad/s, >= 0, +inf allowed). Cost O(n^3 + N (n^2 (m + n) + m^3)) for N frequencies.
/// Throws std::invalid_argument as hinf_weighted_channel, or for a negative or NaN frequency;
/// std::domain_error when a frequency is a closed-loop pole.
double hinf_grid_objective(const HinfProblem& p, const Eigen::MatrixXd& K, const std::vector<double>& omega);

/// The search grid: w = 0, then 6 points a decade from 1e-2 to 10^2.5 rad/s (the hover model's
/// closed-loop poles lie within 0.1 to 30 rad/s; peaks outside join the grid during the search).
std::vector<double> hinf_default_grid();

/// Structured static state-feedback H-infinity synthesis (file comment for J and the constraints).
///
/// Method. Starts: (0) "lqr": lqr(A, B, I_n, I_m).K, the LQR gain with unit weights; (1) "lqr R=0.1":
/// R = 0.1 I (faster); (2) "lqr R=10": R = 10 I (slower); (3) "lqr perturbed": start 0 with every
/// entry multiplied by 1 + 0.2 N(0, 1) (std::mt19937 seed 5489); then options.extra_starts. From
/// each start, rounds of: D-scalings d(w) of mu's upper bound computed at the current K on the grid
/// (mu_diagonal_upper_bound); then NLopt LN_COBYLA on x = [vec K; t] minimising t subject to
///   |w_k(jw)| sigma_max(G_k(jw)) <= t  and  alpha_min (1 + alpha_safety) sigma_max(D S_i~ D^-1) <= 1
/// at every grid frequency (S_i~ = S_i - I/2; a fixed D gives an upper bound on mu, so the
/// constraint is conservative), and the spectral-abscissa bound (the epigraph form turns the
/// non-smooth max into smooth constraints that COBYLA's linear models follow). Each round's gain is
/// certified: J(K) by hinf_norm per weight (bracket), alpha by disk_margins, and the frequencies
/// where they peak join the grid for the next round. Every start and every certified round is a
/// candidate; the winner is the feasible candidate with the smallest certified J (the unmodified
/// starts included, so the result is never worse than the LQR start when that is feasible).
/// When none is feasible the result holds the candidate with the largest margin and `why`.
///
/// Cost: each grid evaluation is O(n^3 + N n^2 (n + m)) (~0.4 ms at -O1 for n = 9, m = 4, N = 29, most
/// of it in the small Hermitian eigenvalue problems); a synthesis on the paper's model (4 starts,
/// ~5000 evaluations, ~12 certifications at ~60 ms each for disk_margins) takes 2.5-4 s at -O1.
///
/// Throws std::invalid_argument for mismatched dimensions, non-finite entries, no weights, an
/// unknown weight name (the message lists the allowed ones), bad margins or a non-negative
/// spectral_abscissa_max; std::domain_error when (A, B) is not stabilisable (no LQR start).
HinfSynthesis hinf_synthesis(const HinfProblem& p, const HinfOptions& options = {});

/// The problem a spec states: A, B, C_b of hover_model, inner_loop.weights, the margin the larger
/// (per component) of inner_loop.margins and requirements.disk_margin, and
/// requirements.spectral_abscissa_max. Throws std::invalid_argument unless method is hinf.
HinfProblem hinf_problem(const Spec& spec);

/// hinf_synthesis(hinf_problem(spec)), memoised: results are kept in a process-wide cache (guarded
/// by a mutex) keyed on the exact bits of A, B, C_b, the weights and the bounds, so the repeated
/// calls of one design (inner_loop_gain is called several times) synthesise once.
HinfSynthesis hinf_synthesis(const Spec& spec);

}  // namespace amcgen
