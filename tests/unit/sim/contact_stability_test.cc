#include "amcgen/sim/contact_stability.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>

#include "amcgen/control/adaptive_controller.h"
#include "amcgen/control/impedance.h"
#include "amcgen/synthesis/adaptive_design.h"
#include "amcgen/synthesis/impedance_design.h"
#include "default_spec.h"

namespace amcgen {
namespace {

using test::spec;  // design/specs/ducted_fan_am.yaml

struct Loop {
  Scenario sc;
  SimulationOptions opt;
  Plant plant;
  std::unique_ptr<VehicleController> vehicle;
  std::unique_ptr<ArmController> arm;
};

// The default design's adaptive law and impedance gains, designed once per test executable.
const AdaptiveLaw& law() {
  static const AdaptiveLaw l = *design_adaptive(spec()).law;
  return l;
}
// The same design with the paper's predictor (adaptive.predictor_gain = 0: no error feedback in eq. (16)).
const AdaptiveLaw& paper_law() {
  static const AdaptiveLaw l = [] {
    Spec s = spec();
    s.adaptive.predictor_gain = 0.0;
    return *design_adaptive(s).law;
  }();
  return l;
}
const ImpedanceGains& gains() {
  static const ImpedanceGains g = impedance_gains(spec());
  return g;
}

Loop loop_of(const Scenario& sc, const AdaptiveLaw& vehicle_law) {
  Loop l{sc, simulation_options(spec(), sc), make_plant(spec(), sc.q0), nullptr, nullptr};
  l.vehicle = std::make_unique<AdaptiveVehicleController>(vehicle_law);
  l.arm = std::make_unique<ImpedanceController>(spec().arm, gains(), spec().frames.gravity);
  return l;
}

ContactStability analyse(const Scenario& sc, const AdaptiveLaw& vehicle_law = law()) {
  Loop l = loop_of(sc, vehicle_law);
  return contact_stability(l.plant, l.sc, *l.vehicle, *l.arm, l.opt);
}

SimulationResult fly(const Scenario& sc, const AdaptiveLaw& vehicle_law = law()) {
  Loop l = loop_of(sc, vehicle_law);
  return simulate(l.plant, l.sc, *l.vehicle, *l.arm, l.opt);
}

Scenario scenario_from(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("amcgen_contact_stability_" + name + ".yaml");
  std::ofstream(path) << text;
  Scenario sc = load_scenario(path.string());
  std::filesystem::remove(path);
  return sc;
}

// The wall's force on the end effector, by a DFT of the logged f_y over [t0, t1) (mean removed, Hann
// window): the frequency (Hz) of the largest peak between 1 and 30 Hz (scanned in 0.01 Hz steps), the
// RMS, and the DFT's magnitude at `at_hz` (when given).
struct Oscillation {
  double frequency_hz = 0.0, rms = 0.0, magnitude_at = 0.0;
};
Oscillation oscillation(const SimulationResult& r, double t0, double t1, double at_hz = 0.0) {
  std::vector<double> t, f;
  for (const LogRow& row : r.log)
    if (row.t >= t0 && row.t < t1) {
      t.push_back(row.t);
      f.push_back(row.f_ext_n.y());
    }
  double mean = 0.0;
  for (double x : f) mean += x / static_cast<double>(f.size());
  Oscillation o;
  for (double& x : f) {
    x -= mean;
    o.rms += x * x / static_cast<double>(f.size());
  }
  o.rms = std::sqrt(o.rms);
  const double pi = 3.14159265358979323846;
  for (std::size_t i = 0; i < f.size(); ++i)
    f[i] *= 0.5 - 0.5 * std::cos(2.0 * pi * static_cast<double>(i) / static_cast<double>(f.size() - 1));
  auto magnitude = [&](double hz) {
    // Uniform samples: the phasor advances by a constant rotation per sample.
    const std::complex<double> step = std::exp(std::complex<double>(0.0, -2.0 * pi * hz * (t[1] - t[0])));
    std::complex<double> sum = 0.0, phasor = std::exp(std::complex<double>(0.0, -2.0 * pi * hz * t[0]));
    for (double x : f) {
      sum += x * phasor;
      phasor *= step;
    }
    return std::abs(sum);
  };
  double best = -1.0;
  for (double hz = 1.0; hz <= 30.0; hz += 0.01)
    if (magnitude(hz) > best) {
      best = magnitude(hz);
      o.frequency_hz = hz;
    }
  if (at_hz > 0.0) o.magnitude_at = magnitude(at_hz);
  return o;
}

// The operating point is the equilibrium of two springs in series along the wall normal: the
// impedance's K_P pulls the end effector toward its earth-fixed reference delta behind the wall (the
// planner's drift compensation keeps that reference fixed however the platform sits), the wall pushes
// with k_w, so |f| = k_w K_P delta / (k_w + K_P) and the penetration is |f| / k_w.
TEST(ContactStability, OperatingPointIsTheSeriesSpringEquilibriumOfImpedanceAndWall) {
  const Scenario sc = load_scenario("contact", spec().file);
  const ContactStability r = analyse(sc);
  ASSERT_TRUE(r.found) << r.why;
  const double k_p = gains().K_P(1, 1), k_w = spec().environment.k_wall;
  const double delta = sc.end_effector->target_b.y() - sc.wall->y;  // the platform's reference is at y = 0
  const double F = k_w * k_p * delta / (k_w + k_p);
  // Newton stops at |F(x) - x| <= 1e-10 per period; the force follows to ~1e-10 * k_w.
  EXPECT_NEAR(r.op.f_wall_n.norm(), F, 1e-5 * F);
  EXPECT_NEAR(r.op.penetration_m, F / k_w, 1e-5 * F / k_w);
  EXPECT_LE(r.op.residual, 1e-10 * 10.0);
  EXPECT_EQ(r.Phi.rows(), static_cast<Eigen::Index>(r.names.size()));
}

// The prediction confirmed by the simulation, with the paper's predictor (no error feedback): the eased
// scenario 3 (approach-contact.yaml) holds its contact for its 30 s, but the check finds a mode of 13.1 Hz
// with |z| > 1, and the flown contact force oscillates at that frequency with a growing amplitude once the
// first impact's transient has decayed. Tolerances: 0.1 Hz is half the 5 s window's resolution; the growth
// over 3 s of a signal that also holds the decaying modes and the nonlinear coupling is asked within 50 %
// of Re s.
TEST(ContactStability, PredictedGrowingModeIsTheOscillationTheSimulationShows) {
  const Scenario sc = load_scenario("approach-contact", spec().file);
  const ContactStability r = analyse(sc, paper_law());
  ASSERT_TRUE(r.found) << r.why;
  EXPECT_FALSE(r.stable) << r.why;
  ASSERT_FALSE(r.modes.empty());
  const ContactMode& m = r.modes.front();
  EXPECT_GT(std::abs(m.z), 1.0);
  const SimulationResult sim = fly(sc, paper_law());
  ASSERT_FALSE(sim.diverged) << sim.diverged_why;
  const Oscillation late = oscillation(sim, 25.0, 30.0);
  EXPECT_NEAR(late.frequency_hz, m.frequency_hz, 0.1);
  const double sigma = std::log(oscillation(sim, 29.0, 30.0).rms / oscillation(sim, 26.0, 27.0).rms) / 3.0;
  EXPECT_GT(sigma, 0.0);
  EXPECT_NEAR(sigma, m.s.real(), 0.5 * m.s.real());
}

// Where the mode comes from, with the paper's predictor: hovering with the arm at a body-frame joint
// reference the same 13 Hz mode (the adaptive law's predictor and adaptation, its frequency ~ sqrt(Gamma))
// is stable, if barely; with the arm's reference held fixed in the earth frame (the planner's drift
// compensation) it grows, with or without a wall. The predictor's error feedback of the default design
// damps it in both.
TEST(ContactStability, EarthFrameArmReferenceDestabilisesTheEstimatorMode) {
  const Scenario held = scenario_from("held",
                                      "name: held\nduration: 10\n"
                                      "initial: {position: [0, 0, -1], psi_deg: 0, q_deg: [0, 60, -30]}\n");
  const Scenario earth = scenario_from("earth",
                                       "name: earth\nduration: 10\n"
                                       "initial: {position: [0, 0, -1], psi_deg: 0, q_deg: [0, 90, 0]}\n"
                                       "end_effector: {start_b: [0, 0, 0.39], target_b: [0, 0.145, 0.2], "
                                       "t_start: 1, t_ramp: 4}\n");
  const ContactStability a = analyse(held, paper_law()), b = analyse(earth, paper_law());
  ASSERT_TRUE(a.found) << a.why;
  ASSERT_TRUE(b.found) << b.why;
  EXPECT_TRUE(a.stable) << a.why;
  EXPECT_FALSE(b.stable) << b.why;
  EXPECT_NEAR(b.modes.front().frequency_hz, a.modes.front().frequency_hz, 0.5);
  const ContactStability damped = analyse(earth);
  ASSERT_TRUE(damped.found) << damped.why;
  EXPECT_TRUE(damped.stable) << damped.why;
}

// The default design (predictor error feedback k_sp = 7 1/s) on the same eased scenario 3: the check finds
// every mode decaying, and the flight agrees: the contact force's component at the paper law's growing
// 13.1 Hz mode shrinks from one late window to the next instead of growing (no sensor noise in this
// scenario), and ends below a tenth of the paper law's (that mode decays at about k_sp / 2 = 3.5 1/s here:
// after 25 s of contact nothing of it is left but what the nonlinear coupling feeds it).
TEST(ContactStability, DefaultDesignHoldsTheContactAndTheSimulationAgrees) {
  const Scenario sc = load_scenario("approach-contact", spec().file);
  const ContactStability r = analyse(sc), growing = analyse(sc, paper_law());
  ASSERT_TRUE(r.found) << r.why;
  ASSERT_TRUE(growing.found) << growing.why;
  EXPECT_TRUE(r.stable) << r.why;
  EXPECT_LT(r.rho, 1.0);
  ASSERT_FALSE(r.modes.empty());
  EXPECT_LT(r.modes.front().s.real(), 0.0);
  const double hz = growing.modes.front().frequency_hz;
  const SimulationResult sim = fly(sc), paper = fly(sc, paper_law());
  ASSERT_FALSE(sim.diverged) << sim.diverged_why;
  ASSERT_FALSE(paper.diverged) << paper.diverged_why;
  const double early = oscillation(sim, 26.0, 27.0, hz).magnitude_at, late = oscillation(sim, 29.0, 30.0, hz).magnitude_at;
  EXPECT_LT(late, early);
  EXPECT_LT(late, 0.1 * oscillation(paper, 29.0, 30.0, hz).magnitude_at);
}

// Scenario 3 at the paper's geometry (reference 1 cm behind the wall, stop 0.2 m short of it): the
// steady push needs more of the roll range than the platform-hold limit leaves, and the flight loses
// the contact (the simulation diverges after repeated impacts).
TEST(ContactStability, PaperGeometryOfScenario3NeedsMoreAuthorityThanThePlatformHolds) {
  const Scenario sc = load_scenario("approach-contact-paper", spec().file);
  ASSERT_NEAR(sc.approach->target_n.y() - sc.wall->y, 0.01, 1e-12);
  ASSERT_EQ(sc.approach->distance, 0.2);
  const ContactStability r = analyse(sc);
  ASSERT_TRUE(r.found) << r.why;
  EXPECT_FALSE(r.holds_input) << r.why;
  EXPECT_GT(r.u_max, kHoldInputFraction);
  const SimulationResult sim = fly(sc);
  EXPECT_TRUE(sim.diverged || sim.contact.impacts > 1);
}

// The refusals come before any controller runs: a static law stands in for the design.
struct Idle : VehicleController {
  Eigen::Vector4d update(const Sensors&, const VehicleReference&) override { return Eigen::Vector4d::Zero(); }
  void revert() override {}
};

TEST(ContactStability, RefusesALoopWithoutAnOperatingPoint) {
  const Scenario sc = load_scenario("contact", spec().file);
  const Plant plant = make_plant(spec(), sc.q0);
  SimulationOptions opt = simulation_options(spec(), sc);
  Idle vehicle;
  ImpedanceController arm(spec().arm, ImpedanceGains{}, spec().frames.gravity);
  SimulationOptions delayed = opt;
  delayed.input_delay_s = 0.005;
  EXPECT_THROW(contact_stability(plant, sc, vehicle, arm, delayed), std::invalid_argument);
  const Scenario moving = load_scenario("hover-swing", spec().file);
  EXPECT_THROW(contact_stability(plant, moving, vehicle, arm, opt), std::invalid_argument);
  opt.plant = PlantModel::identified;
  EXPECT_THROW(contact_stability(plant, sc, vehicle, arm, opt), std::invalid_argument);
}

}  // namespace
}  // namespace amcgen
