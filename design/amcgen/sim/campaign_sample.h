#pragma once
// The robustness campaign's draws (issue 12 item 6): run i of a campaign with seed S perturbs the plant
// the controller was designed for, with every number drawn from a counter-based generator keyed by
// (S, i, stream) (splitmix64, Steele, Lea & Flood, "Fast splittable pseudorandom number generators",
// OOPSLA 2014). Nothing is drawn in sequence, so run i is the same whatever the sharding and can be
// flown alone; each parameter has its own stream, so adding one does not move the others.
//
// The controller is designed once on the nominal spec; only the plant changes (CampaignRanges):
//   payload       a point mass at the end effector (the origin of the last link's frame Sigma_n)
//   link masses   each link's mass and inertia scaled by one factor (a denser or lighter link)
//   hover model   each non-zero aerodynamic entry of eq. (5)'s A_b, B_b scaled by its own factor
//                 (hover_entry_perturbed: the Euler kinematics rows and the gravity coupling are physics)
//   input delay   the actuators' delay (SimulationOptions::input_delay_s)
//   sensor noise  scenario 1's noise levels (campaign_noise) scaled, with the run's own noise seed
//   wall          the stiffness k of eq. (14), log-uniform over two decades
//   joint motion  the random joint motion's amplitude, with the run's own joint seed
// The vehicle's aerodynamics keep the identified trim and M_id: the thrust that held the nominal
// vehicle holds the perturbed one only as far as the controller makes up the difference.
#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <utility>

#include "amcgen/model/arm_model.h"
#include "amcgen/model/spec.h"
#include "amcgen/sim/scenario.h"
#include "amcgen/sim/simulator.h"

namespace amcgen {

/// The ranges of the issue. Uniform unless noted.
struct CampaignRanges {
  double payload_max_kg = 0.5;              ///< U[0, max]: the paper's max_grasp_mass (Sec. 2.1)
  double link_mass_rel = 0.20;              ///< each link: mass and inertia times U[1 - rel, 1 + rel]
  double hover_rel = 0.10;                  ///< each perturbed entry of A_b, B_b times U[1 - rel, 1 + rel]
  double delay_max_s = 0.010;               ///< U[0, max]
  double noise_scale_max = 2.0;             ///< campaign_noise times U[0, max]
  double k_wall_lo = 1e3, k_wall_hi = 1e5;  ///< N/m, log-uniform
  double joint_amplitude_lo = 0.2, joint_amplitude_hi = 0.8;  ///< fraction of each joint's half range
};

/// One run's perturbation. Factors are 1 where nothing is perturbed.
struct CampaignSample {
  std::uint64_t seed = 0, run = 0;
  double payload_kg = 0.0;
  std::array<double, kMaxArmDof> link_mass_factor{};
  Eigen::Matrix<double, 9, 9> A_factor = Eigen::Matrix<double, 9, 9>::Ones();
  Eigen::Matrix<double, 9, 4> B_factor = Eigen::Matrix<double, 9, 4>::Ones();
  double input_delay_s = 0.0;
  double noise_scale = 0.0;
  std::uint64_t noise_seed = 0;
  double k_wall = 0.0;  ///< N/m
  double joint_amplitude = 0.0;
  std::uint64_t joint_seed = 0;
};

/// splitmix64(splitmix64(splitmix64(seed) + run) + stream): the counter-based generator above.
std::uint64_t counter_u64(std::uint64_t seed, std::uint64_t run, std::uint64_t stream);
/// counter_u64's top 53 bits as a double in [0, 1).
double counter_uniform(std::uint64_t seed, std::uint64_t run, std::uint64_t stream);

/// Whether entry (i, j) of A_b (is_B false) or B_b (is_B true) is perturbed: non-zero, in the rows of
/// u, v, w, p, q, r (rows 6-8 are the Euler kinematics Phi' = omega of eq. (1) at hover), and in A_b not
/// in the attitude columns (u' = -g theta, v' = g phi: gravity, which the plant's multibody model
/// supplies itself, vehicle_model.h).
bool hover_entry_perturbed(const Eigen::MatrixXd& M, int i, int j, bool is_B);

/// Run `run` of the campaign with `seed`, its factors set for the spec's arm and hover model
/// (link_mass_factor beyond the arm's dof and unperturbed entries stay 1).
CampaignSample draw_sample(std::uint64_t seed, std::uint64_t run, const Spec& spec, const CampaignRanges& r = {});

/// The runs [first, last) of shard k of n of `runs`: first = floor((k - 1) runs / n), last = floor(k runs / n),
/// so the n shards partition 0 .. runs - 1 exactly. Throws std::invalid_argument unless 1 <= k <= n.
std::pair<std::uint64_t, std::uint64_t> shard_runs(std::uint64_t runs, int k, int n);

/// Scenario 1's sensor noise (design/scenarios/hover-random.yaml) times scale: position 2 mm, attitude
/// 0.1 deg, rates 0.5 deg/s, velocity 0.01 m/s, joints 0.1 deg (standard deviations), with `seed`.
NoiseSpec campaign_noise(double scale, std::uint64_t seed);

/// The spec's arm with the sample's link factors (mass and inertia) and its payload lumped into the last
/// link: mass m + m_p, centre of mass m c / (m + m_p), inertia by the parallel-axis theorem about it.
ArmModel perturbed_arm(const ArmModel& arm, const CampaignSample& s);

/// The run's plant: make_plant(spec, q0)'s aerodynamics and trim (the vehicle as identified), with the
/// perturbed arm's multibody body and the sample's A_b, B_b factors.
Plant perturbed_plant(const Spec& spec, const std::array<double, kMaxArmDof>& q0, const CampaignSample& s);

/// The scenario flown in the run: its noise replaced by campaign_noise, a random joint motion's amplitude
/// and seed by the sample's, a wall's stiffness by the sample's k_wall.
Scenario perturbed_scenario(const Scenario& sc, const CampaignSample& s);

}  // namespace amcgen
