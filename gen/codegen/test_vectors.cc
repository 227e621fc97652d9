#include "codegen/test_vectors.h"

#include <cmath>
#include <limits>
#include <random>

#include "amcgen/control/planner.h"
#include "amcgen/sim/scenario.h"
#include "amcgen/sim/simulator.h"
#include "codegen/reference.h"

namespace amcgen::codegen {
namespace {

// Flies the reference controller and records what the step saw: the period's input vector, and the
// reference's state every `window` steps for the re-synchronisation.
class Recorder : public PeriodController {
 public:
  Recorder(ReferenceStepper& ref, bool adaptive, bool impedance, VectorSet& out, int window, double t_end)
      : ref_(ref), a_(adaptive), i_(impedance), out_(out), window_(window), t_end_(t_end) {}
  ControlOutput step(const Sensors& s, const PeriodReference& r) override {
    if (s.t <= t_end_) {
      if (k_ > 0 && k_ % window_ == 0) out_.records.push_back({'S', ref_.states()});
      out_.records.push_back({'I', ref_.io().from_reference(s, r, a_, i_)});
      ++k_;
    }
    return ref_.controller(a_, i_).step(s, r);
  }

 private:
  ReferenceStepper& ref_;
  bool a_, i_;
  VectorSet& out_;
  int window_;
  double t_end_;
  long k_ = 0;
};

VectorSet recorded(const Spec& spec, ReferenceStepper& ref, const std::string& scenario, bool adaptive,
                   bool impedance, const VectorOptions& o) {
  VectorSet v;
  v.name = scenario + (adaptive ? "-adaptive" : "-basic") + (impedance ? "-impedance" : "-pid");
  v.records.push_back({'R', {}});
  ref.reset();
  const Scenario sc = load_scenario(scenario);
  SimulationOptions opt = simulation_options(spec, sc);
  opt.duration = std::min(opt.duration, o.record_s + 0.5 / opt.rate_hz);
  const Plant plant = make_plant(spec, sc.q0);
  MotionPlanner planner(spec.arm, planner_config(sc, spec.arm));
  Recorder rec(ref, adaptive, impedance, v, o.window, o.record_s);
  simulate(plant, sc, planner, rec, opt);
  return v;
}

// A hovering vehicle with the arm in its working range, perturbed: the base of the random and edge sets.
struct Hover {
  Sensors s;
  PeriodReference r;
};

Hover hover_point(const Spec& spec) {
  Hover h;
  h.s.p_n = Eigen::Vector3d(0.0, 0.0, -1.0);
  const double q0[3] = {0.0, 1.2, -1.4};
  for (std::size_t i = 0; i < 3; ++i) {
    const ArmLink& L = spec.arm.links[i];
    h.s.q[i] = std::clamp(q0[i], L.q_min, L.q_max);
    h.r.q_d[i] = h.s.q[i];
  }
  h.r.vehicle.p_d = h.s.p_n;
  h.r.frame = ArmTargetFrame::body;
  h.r.p_e_d = Eigen::Vector3d(0.0, 0.15, 0.25);
  return h;
}

class Steps {
 public:
  Steps(ReferenceStepper& ref, VectorSet& v, int window, bool adaptive, bool impedance)
      : ref_(ref), v_(v), window_(window), a_(adaptive), i_(impedance) {
    v_.records.push_back({'R', {}});
    ref_.reset();
  }
  void add(const Sensors& s, const PeriodReference& r) { add_vector(ref_.io().from_reference(s, r, a_, i_)); }
  void add_vector(const std::vector<double>& in) {
    if (k_ > 0 && k_ % window_ == 0) v_.records.push_back({'S', ref_.states()});
    v_.records.push_back({'I', in});
    std::uint32_t status = 0;
    ref_.step(in, status);  // keeps the reference's state in step for the next re-synchronisation
    ++k_;
  }
  const ProgramIo& io() const { return ref_.io(); }

 private:
  ReferenceStepper& ref_;
  VectorSet& v_;
  int window_;
  bool a_, i_;
  long k_ = 0;
};

VectorSet random_set(const Spec& spec, ReferenceStepper& ref, bool adaptive, bool impedance, const VectorOptions& o) {
  VectorSet v;
  v.name = std::string("random") + (adaptive ? "-adaptive" : "-basic") + (impedance ? "-impedance" : "-pid");
  Steps st(ref, v, o.window, adaptive, impedance);
  std::mt19937 rng(o.seed + (adaptive ? 10u : 0u) + (impedance ? 1u : 0u));
  std::normal_distribution<double> n01(0.0, 1.0);
  const Hover h0 = hover_point(spec);
  Hover h = h0;
  for (long k = 0; k < o.random_steps; ++k) {
    // A random walk of the measurements around hover (filtered so that rates and angles stay plausible),
    // and references that jump now and then.
    auto walk = [&](Eigen::Vector3d& x, const Eigen::Vector3d& centre, double sd) {
      for (int i = 0; i < 3; ++i) x(i) = centre(i) + 0.98 * (x(i) - centre(i)) + sd * n01(rng);
    };
    walk(h.s.p_n, h0.s.p_n, 0.02);
    walk(h.s.Phi, Eigen::Vector3d::Zero(), 0.01);
    walk(h.s.v_b, Eigen::Vector3d::Zero(), 0.02);
    walk(h.s.w_b, Eigen::Vector3d::Zero(), 0.03);
    for (std::size_t i = 0; i < 3; ++i) {
      const ArmLink& L = spec.arm.links[i];
      h.s.q[i] = std::clamp(h.s.q[i] + 0.01 * n01(rng), L.q_min, L.q_max);
      h.s.qd[i] = 0.9 * h.s.qd[i] + 0.05 * n01(rng);
    }
    if (k % 400 == 0) {
      h.r.vehicle.p_d = h0.s.p_n + Eigen::Vector3d(0.3 * n01(rng), 0.3 * n01(rng), 0.1 * n01(rng));
      h.r.vehicle.psi_d = 0.2 * n01(rng);
      h.r.p_e_d = h0.r.p_e_d + Eigen::Vector3d(0.02 * n01(rng), 0.02 * n01(rng), 0.02 * n01(rng));
      for (std::size_t i = 0; i < 3; ++i) h.r.q_d[i] = h.s.q[i] + 0.1 * n01(rng);
    }
    st.add(h.s, h.r);
  }
  return v;
}

VectorSet edge_set(const Spec& spec, ReferenceStepper& ref, const VectorOptions& o) {
  VectorSet v;
  v.name = "edge-adaptive-impedance";
  Steps st(ref, v, o.window, true, true);
  const Hover h0 = hover_point(spec);
  // Actuator saturation: a platform reference 6 m away and an end-effector reference 1 m out.
  for (int k = 0; k < 100; ++k) {
    Hover h = h0;
    h.r.vehicle.p_d += Eigen::Vector3d(6.0, -6.0, 2.0);
    h.r.p_e_d += Eigen::Vector3d(0.5, 1.0, 0.0);
    st.add(h.s, h.r);
  }
  // mu_hat onto the projection boundary: a measured velocity the predictor cannot follow.
  for (int k = 0; k < 300; ++k) {
    Hover h = h0;
    h.s.v_b = Eigen::Vector3d(3.0, -3.0, 1.0);
    h.s.w_b = Eigen::Vector3d(1.0, 1.0, -1.0);
    st.add(h.s, h.r);
  }
  // The straight elbow (q3 = 0: det J = 0) and next to it, where J^# is damped, moving through it.
  for (int k = 0; k < 200; ++k) {
    Hover h = h0;
    const double q3 = (k < 50) ? 0.0 : (k < 100 ? 1e-4 : (k < 150 ? -1e-3 : 2e-2 * std::sin(0.05 * k)));
    h.s.q = {0.1, 1.0, std::clamp(q3, spec.arm.links[2].q_min, spec.arm.links[2].q_max)};
    h.s.qd = {0.2, -0.3, 0.5};
    st.add(h.s, h.r);
  }
  // NaN and +-Inf in a measurement, one period each, between ordinary periods.
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const std::vector<std::pair<std::string, double>> bad = {{"p_n_0", nan}, {"w_b_1", inf}, {"q_2", -inf},
                                                           {"psi_d", nan}, {"qd_0", inf}, {"p_e_d_2", nan}};
  std::vector<double> in = st.io().from_reference(h0.s, h0.r, true, true);
  for (const auto& [name, value] : bad) {
    for (int k = 0; k < 5; ++k) st.add(h0.s, h0.r);
    std::vector<double> x = in;
    x[st.io().index(name)] = value;
    st.add_vector(x);
  }
  return v;
}

}  // namespace

std::vector<VectorSet> make_test_vectors(const Spec& spec, const DesignData& d, const Program& p, const VectorOptions& o) {
  ReferenceStepper ref(d, p);
  std::vector<VectorSet> sets;
  sets.push_back(recorded(spec, ref, "flight", true, true, o));
  sets.push_back(recorded(spec, ref, "contact", true, true, o));
  sets.push_back(recorded(spec, ref, "hover-swing", false, false, o));
  sets.push_back(random_set(spec, ref, true, true, o));
  sets.push_back(random_set(spec, ref, false, false, o));
  sets.push_back(edge_set(spec, ref, o));
  return sets;
}

}  // namespace amcgen::codegen
