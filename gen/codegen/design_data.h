#pragma once
// What the code generator reads from a passing design.json (the interface between design and
// generator, written by `amcgen design`): the sampled adaptive law of eqs. (15)-(22), the basic
// loop, the impedance law of eqs. (38)-(39) with the arm's parameters, the joint PID and the limits.
// Plain data: the generator never re-runs the design.
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace amcgen::codegen {

using Mat = std::vector<std::vector<double>>;  ///< row-major, rows x cols

struct Realisation {  ///< a discrete state-space system x' = A x + B u, y = C x + D u
  Mat A, B, C, D;
};

struct LinkData {
  double a = 0, alpha = 0, d = 0, theta_offset = 0, q_min = 0, q_max = 0;
  double mass = 0, tau_max = 0, qd_max = 0, armature = 0;
  std::array<double, 3> com{};
  std::array<std::array<double, 3>, 3> inertia{};
};

struct DesignData {
  std::string file;    ///< where it was read from
  std::string sha256;  ///< of the file's bytes: the design hash in every generated banner
  std::string text;    ///< the file's bytes (a package carries a copy)
  std::string name;    ///< the spec's name
  std::string spec_text;  ///< the spec it was designed from (design.json "spec.text"), for the plant of the test vectors
  double Ts = 0.0, rate_hz = 0.0, gravity = 9.81;

  // Platform (Sec. 3.2). eta = [u v w p q r phi theta psi], u_b 4 inputs, zeta_b = C_b eta.
  std::vector<std::string> states, inputs, outputs;
  std::vector<int> output_index;  ///< into states, per output
  Mat K, K_des, P, Phi, G_u, G_mu;
  Mat G_eta;  ///< the predictor's error feedback (implementation.G_eta; zero when absent: an older design.json)
  double Gamma = 0, M = 0, epsilon_mu = 0;
  Realisation CK_d, CF_d;
  std::array<double, 3> K_p{}, K_d{};
  double K_psi = 0.0;

  // Arm (Sec. 3.3).
  double base_rotation_z = 0.0;
  std::array<double, 3> base_offset{};
  std::vector<LinkData> links;
  std::array<std::array<double, 3>, 3> K_P{}, K_D{};
  double dls_w0 = 0.0, dls_lambda_max = 0.0, stop_stiffness = 0.0;
  std::array<double, 3> pid_K_p{}, pid_K_i{}, pid_K_d{};
};

/// A well-formed design.json whose verdict is "fail": no code is generated from it (exit status 1).
class DesignFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads design.json. Throws amcgen::InputError (file, line, key) when the file is unreadable, is not
/// JSON, or a key is missing or has the wrong shape or a non-finite value; DesignFailed, naming the
/// failed checks, when its verdict is not "pass".
DesignData read_design(const std::string& path);

}  // namespace amcgen::codegen
