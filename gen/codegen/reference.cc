#include "codegen/reference.h"

#include <stdexcept>

#include "amcgen/control/adaptive_controller.h"
#include "amcgen/control/basic_controller.h"
#include "amcgen/control/impedance.h"
#include "amcgen/control/joint_pid.h"

namespace amcgen::codegen {

ProgramIo::ProgramIo(const Program& p) : inputs(p.inputs.size()) {
  for (std::size_t i = 0; i < p.inputs.size(); ++i) index_[p[p.inputs[i]].name] = i;
}

std::size_t ProgramIo::index(const std::string& name) const {
  const auto it = index_.find(name);
  if (it == index_.end()) throw std::logic_error("ProgramIo: the program has no input " + name);
  return it->second;
}

double ProgramIo::at(const std::vector<double>& in, const std::string& name) const { return in[index(name)]; }

namespace {
std::string nm(const char* base, int i) { return std::string(base) + "_" + std::to_string(i); }
}  // namespace

void ProgramIo::to_reference(const std::vector<double>& in, Sensors& s, PeriodReference& r, bool& adaptive,
                             bool& impedance) const {
  s = Sensors();
  r = PeriodReference();
  for (int i = 0; i < 3; ++i) {
    const auto j = static_cast<std::size_t>(i);
    s.p_n(i) = at(in, nm("p_n", i));
    s.Phi(i) = at(in, nm("Phi", i));
    s.v_b(i) = at(in, nm("v_b", i));
    s.w_b(i) = at(in, nm("w_b", i));
    s.q[j] = at(in, nm("q", i));
    s.qd[j] = at(in, nm("qd", i));
    r.vehicle.p_d(i) = at(in, nm("p_d", i));
    r.vehicle.v_d(i) = at(in, nm("v_d", i));
    r.q_d[j] = at(in, nm("q_d", i));
    r.qd_d[j] = at(in, nm("qd_d", i));
    r.p_e_d(i) = at(in, nm("p_e_d", i));
    r.pd_e_d(i) = at(in, nm("pd_e_d", i));
    r.pdd_e_d(i) = at(in, nm("pdd_e_d", i));
  }
  r.vehicle.psi_d = at(in, "psi_d");
  r.frame = at(in, "arm_earth") != 0.0 ? ArmTargetFrame::earth : ArmTargetFrame::body;
  r.held = at(in, "arm_ref_held") != 0.0;
  adaptive = at(in, "adaptive") != 0.0;
  impedance = at(in, "impedance") != 0.0;
}

std::vector<double> ProgramIo::from_reference(const Sensors& s, const PeriodReference& r, bool adaptive,
                                              bool impedance) const {
  std::vector<double> in(inputs, 0.0);
  auto set = [&](const std::string& name, double x) { in[index(name)] = x; };
  for (int i = 0; i < 3; ++i) {
    const auto j = static_cast<std::size_t>(i);
    set(nm("p_n", i), s.p_n(i));
    set(nm("Phi", i), s.Phi(i));
    set(nm("v_b", i), s.v_b(i));
    set(nm("w_b", i), s.w_b(i));
    set(nm("q", i), s.q[j]);
    set(nm("qd", i), s.qd[j]);
    set(nm("p_d", i), r.vehicle.p_d(i));
    set(nm("v_d", i), r.vehicle.v_d(i));
    set(nm("q_d", i), r.q_d[j]);
    set(nm("qd_d", i), r.qd_d[j]);
    set(nm("p_e_d", i), r.p_e_d(i));
    set(nm("pd_e_d", i), r.pd_e_d(i));
    set(nm("pdd_e_d", i), r.pdd_e_d(i));
  }
  set("psi_d", r.vehicle.psi_d);
  set("arm_earth", r.frame == ArmTargetFrame::earth ? 1.0 : 0.0);
  set("arm_ref_held", r.held ? 1.0 : 0.0);
  set("adaptive", adaptive ? 1.0 : 0.0);
  set("impedance", impedance ? 1.0 : 0.0);
  return in;
}

namespace {

Eigen::MatrixXd matrix(const Mat& m) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(m.size()), m.empty() ? 0 : static_cast<Eigen::Index>(m[0].size()));
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) M(i, j) = m[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  return M;
}

template <int MaxIn>
DiscreteFilter<MaxIn> filter(const Realisation& r) {
  DiscreteFilter<MaxIn> f;
  f.A = matrix(r.A);
  f.B = matrix(r.B);
  f.C = matrix(r.C);
  f.D = matrix(r.D);
  return f;
}

OuterLoopGains outer(const DesignData& d) {
  OuterLoopGains g;
  for (int i = 0; i < 3; ++i) {
    g.K_p(i) = d.K_p[static_cast<std::size_t>(i)];
    g.K_d(i) = d.K_d[static_cast<std::size_t>(i)];
  }
  g.K_psi = d.K_psi;
  return g;
}

AdaptiveLaw adaptive_law(const DesignData& d) {
  AdaptiveLaw L;
  L.Ts = d.Ts;
  L.K = matrix(d.K);
  L.P = matrix(d.P);
  L.Gamma = d.Gamma;
  L.M = d.M;
  L.epsilon_mu = d.epsilon_mu;
  L.Phi = matrix(d.Phi);
  L.G_u = matrix(d.G_u);
  L.G_mu = matrix(d.G_mu);
  L.G_eta = matrix(d.G_eta);
  L.CK_d = filter<kMaxOutputs>(d.CK_d);
  L.CF_d = filter<kMaxEta>(d.CF_d);
  L.outputs = output_list(d.outputs);
  L.outer = outer(d);
  return L;
}

ArmModel arm_model(const DesignData& d) {
  ArmModel a;
  a.base_rotation_z = d.base_rotation_z;
  a.base_offset = Eigen::Vector3d(d.base_offset[0], d.base_offset[1], d.base_offset[2]);
  for (const LinkData& L : d.links) {
    ArmLink k;
    k.a = L.a;
    k.alpha = L.alpha;
    k.d = L.d;
    k.theta_offset = L.theta_offset;
    k.q_min = L.q_min;
    k.q_max = L.q_max;
    k.mass = L.mass;
    k.com = Eigen::Vector3d(L.com[0], L.com[1], L.com[2]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) k.inertia(i, j) = L.inertia[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    k.tau_max = L.tau_max;
    k.qd_max = L.qd_max;
    k.armature = L.armature;
    a.links.push_back(k);
  }
  return a;
}

ImpedanceGains gains(const DesignData& d) {
  ImpedanceGains g;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      g.K_P(i, j) = d.K_P[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      g.K_D(i, j) = d.K_D[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    }
  return g;
}

JointPidGains pid_gains(const DesignData& d) {
  JointPidGains g;
  for (std::size_t i = 0; i < 3; ++i) {
    g.K_p[i] = d.pid_K_p[i];
    g.K_i[i] = d.pid_K_i[i];
    g.K_d[i] = d.pid_K_d[i];
  }
  return g;
}

}  // namespace

struct ReferenceStepper::Impl {
  const DesignData& d;
  ProgramIo io;
  ArmModel arm;
  std::unique_ptr<AdaptiveVehicleController> adaptive;
  std::unique_ptr<BasicVehicleController> basic;
  std::unique_ptr<ImpedanceController> impedance;
  std::unique_ptr<JointPid> pid;
  std::unique_ptr<CompositeController> composite[2][2];  // [adaptive][impedance]

  Impl(const DesignData& dd, const Program& p) : d(dd), io(p), arm(arm_model(dd)) { reset(); }
  void reset() {
    adaptive = std::make_unique<AdaptiveVehicleController>(adaptive_law(d));
    basic = std::make_unique<BasicVehicleController>(matrix(d.K), matrix(d.K_des), d.outputs, outer(d));
    DlsOptions dls;
    dls.w0 = d.dls_w0;
    dls.lambda_max = d.dls_lambda_max;
    impedance = std::make_unique<ImpedanceController>(arm, gains(d), d.gravity, dls);
    pid = std::make_unique<JointPid>(pid_gains(d), 3, d.Ts);
    for (int a = 0; a < 2; ++a)
      for (int i = 0; i < 2; ++i)
        composite[a][i] = std::make_unique<CompositeController>(
            arm, a ? static_cast<VehicleController&>(*adaptive) : static_cast<VehicleController&>(*basic),
            i ? static_cast<ArmController&>(*impedance) : static_cast<ArmController&>(*pid));
  }
};

ReferenceStepper::ReferenceStepper(const DesignData& d, const Program& p) : impl_(std::make_unique<Impl>(d, p)) {
  if (d.stop_stiffness != ImpedanceController::kStopStiffness)
    throw std::invalid_argument("the reference's servo stop stiffness differs from the design's");
}
ReferenceStepper::~ReferenceStepper() = default;

void ReferenceStepper::reset() { impl_->reset(); }

std::vector<double> ReferenceStepper::step(const std::vector<double>& in, std::uint32_t& status) {
  Sensors s;
  PeriodReference r;
  bool a = false, i = false;
  impl_->io.to_reference(in, s, r, a, i);
  const ControlOutput o = impl_->composite[a][i]->step(s, r);
  status = o.status;
  std::vector<double> y;
  for (int k = 0; k < 4; ++k) y.push_back(o.u_b(k));
  for (std::size_t k = 0; k < 3; ++k) y.push_back(o.tau[k]);
  return y;
}

PeriodController& ReferenceStepper::controller(bool adaptive, bool impedance) {
  return *impl_->composite[adaptive][impedance];
}
const ProgramIo& ReferenceStepper::io() const { return impl_->io; }

std::vector<double> ReferenceStepper::states() const {
  const AdaptiveVehicleController& A = *impl_->adaptive;
  std::vector<double> x;
  x.push_back(A.started() ? 1.0 : 0.0);
  for (Eigen::Index i = 0; i < A.eta_hat().size(); ++i) x.push_back(A.eta_hat()(i));
  for (Eigen::Index i = 0; i < A.mu_hat().size(); ++i) x.push_back(A.mu_hat()(i));
  for (Eigen::Index i = 0; i < A.x_ck().size(); ++i) x.push_back(A.x_ck()(i));
  for (Eigen::Index i = 0; i < A.x_cf().size(); ++i) x.push_back(A.x_cf()(i));
  for (std::size_t i = 0; i < 3; ++i) x.push_back(impl_->pid->integral()[i]);
  return x;
}

}  // namespace amcgen::codegen
