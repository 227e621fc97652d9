#include "amcgen/control/adaptive_controller.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "amcgen/control/mat_vec.h"

namespace amcgen {
namespace {

std::string dims(Eigen::Index r, Eigen::Index c) { return std::to_string(r) + "x" + std::to_string(c); }

template <class Mat>
void check_matrix(const Mat& A, Eigen::Index rows, Eigen::Index cols, const char* name) {
  if (A.rows() != rows || A.cols() != cols)
    throw std::invalid_argument(std::string("AdaptiveVehicleController: ") + name + " is " + dims(A.rows(), A.cols()) +
                                ", expected " + dims(rows, cols));
  if (!A.allFinite()) throw std::invalid_argument(std::string("AdaptiveVehicleController: ") + name + " is not finite");
}

template <int MaxIn>
void check_filter(const DiscreteFilter<MaxIn>& f, Eigen::Index inputs, Eigen::Index m, const char* name) {
  const Eigen::Index nx = f.A.rows();
  const std::string s = name;
  check_matrix(f.A, nx, nx, (s + ".A").c_str());
  check_matrix(f.B, nx, inputs, (s + ".B").c_str());
  check_matrix(f.C, m, nx, (s + ".C").c_str());
  check_matrix(f.D, m, inputs, (s + ".D").c_str());
}

}  // namespace

AdaptiveVehicleController::AdaptiveVehicleController(AdaptiveLaw law) : law_(std::move(law)) {
  const Eigen::Index n = law_.Phi.rows(), m = law_.G_u.cols(), o = law_.outputs.size;
  if (!(std::isfinite(law_.Ts) && law_.Ts > 0.0) || !(std::isfinite(law_.Gamma) && law_.Gamma >= 0.0))
    throw std::invalid_argument("AdaptiveVehicleController: needs Ts > 0 and Gamma >= 0, got " +
                                std::to_string(law_.Ts) + " and " + std::to_string(law_.Gamma));
  check_projection_parameters(law_.M, law_.epsilon_mu, "AdaptiveVehicleController");
  check_matrix(law_.K, m, n, "K");
  check_matrix(law_.P, n, n, "P");
  check_matrix(law_.Phi, n, n, "Phi");
  check_matrix(law_.G_u, n, m, "G_u");
  check_matrix(law_.G_mu, n, n, "G_mu");
  check_matrix(law_.G_eta, n, n, "G_eta");
  check_filter(law_.CK_d, o, m, "CK_d");
  check_filter(law_.CF_d, n, m, "CF_d");
  flies_ = n == 9 && m == 4;
  state_.eta_hat = EtaVector::Zero(n);
  state_.mu_hat = EtaVector::Zero(n);
  state_.x_ck = FilterState::Zero(law_.CK_d.A.rows());
  state_.x_cf = FilterState::Zero(law_.CF_d.A.rows());
  previous_ = state_;
}

InputVector AdaptiveVehicleController::step(const EtaVector& eta, const ZetaVector& zeta_d) {
  previous_ = state_;
  State& x = state_;
  // Eq. (15) assumes eta_b(0) = 0 for the predictor; starting it at the first measurement instead
  // keeps eta_tilde(0) = 0 when the vehicle does not start at trim.
  if (!x.started) {
    x.eta_hat = eta;
    x.started = true;
  }
  const EtaVector eta_tilde = x.eta_hat - eta;                                               // (17)
  bool on_boundary = false;
  x.mu_hat = adaptive_step(x.mu_hat, mat_vec<kMaxEta>(law_.P, eta_tilde, -1.0), law_.Ts, law_.Gamma, law_.M,
                           law_.epsilon_mu, &on_boundary);                                   // (18)
  status_ = on_boundary ? kStatusMuHatOnBoundary : 0u;
  // (22): u_ad = (C_k x_ck + D_k zeta_d) - (C_f x_cf + D_f mu_hat), each product in mat_vec.h's order.
  const InputVector u_ad = (mat_vec<kMaxInputs>(law_.CK_d.C, x.x_ck) + mat_vec<kMaxInputs>(law_.CK_d.D, zeta_d)) -
                           (mat_vec<kMaxInputs>(law_.CF_d.C, x.x_cf) + mat_vec<kMaxInputs>(law_.CF_d.D, x.mu_hat));
  FilterState x_ck = mat_vec<kMaxFilterStates>(law_.CK_d.A, x.x_ck);
  mat_vec_add(law_.CK_d.B, zeta_d, 1.0, x_ck);
  FilterState x_cf = mat_vec<kMaxFilterStates>(law_.CF_d.A, x.x_cf);
  mat_vec_add(law_.CF_d.B, x.mu_hat, 1.0, x_cf);
  x.x_ck = x_ck;
  x.x_cf = x_cf;
  EtaVector eta_hat = mat_vec<kMaxEta>(law_.Phi, x.eta_hat);                                 // (16)
  mat_vec_add(law_.G_u, u_ad, 1.0, eta_hat);
  mat_vec_add(law_.G_mu, x.mu_hat, 1.0, eta_hat);
  mat_vec_add(law_.G_eta, eta, 1.0, eta_hat);  // the error feedback k_sp (eta - eta_hat), its eta half
  x.eta_hat = eta_hat;
  return mat_vec<kMaxInputs>(law_.K, eta, -1.0) + u_ad;                                      // (15)
}

ControllerState AdaptiveVehicleController::state() const {
  const State& x = state_;
  const Eigen::Index n = x.eta_hat.size(), a = x.x_ck.size(), b = x.x_cf.size();
  ControllerState v(2 * n + a + b);
  v << x.eta_hat, x.mu_hat, x.x_ck, x.x_cf;
  return v;
}

void AdaptiveVehicleController::set_state(const ControllerState& v) {
  State& x = state_;
  const Eigen::Index n = x.eta_hat.size(), a = x.x_ck.size(), b = x.x_cf.size();
  if (v.size() != 2 * n + a + b) return;
  x.eta_hat = v.segment(0, n);
  x.mu_hat = v.segment(n, n);
  x.x_ck = v.segment(2 * n, a);
  x.x_cf = v.segment(2 * n + a, b);
  x.started = true;
  previous_ = x;
}

Eigen::Vector4d AdaptiveVehicleController::update(const Sensors& s, const VehicleReference& r) {
  if (!flies_) return Eigen::Vector4d::Constant(std::numeric_limits<double>::quiet_NaN());
  const ZetaVector zeta_d = outer_loop(law_.outputs, law_.outer, s, r);
  const EtaVector eta = measured_eta(s, r.psi_d);
  return step(eta, zeta_d).head<4>();
}

}  // namespace amcgen
