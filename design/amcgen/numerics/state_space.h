#pragma once
// State-space systems and their interconnections.
//
//   continuous:  x' = A x + B u,          y = C x + D u            (Ts == 0)
//   discrete:    x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]  (Ts > 0, seconds)
//
// Dimensions: A n x n, B n x m, C p x n, D p x m. n may be 0 (a static gain D).
// All functions are free functions over the plain struct; they throw
// std::invalid_argument naming the offending dimensions or values.
#include <Eigen/Dense>
#include <complex>
#include <vector>

namespace amcgen {

struct StateSpace {
  Eigen::MatrixXd A, B, C, D;
  double Ts = 0.0;  ///< sample time in seconds; 0 means continuous time

  Eigen::Index states() const { return A.rows(); }
  Eigen::Index inputs() const { return B.cols(); }
  Eigen::Index outputs() const { return C.rows(); }
  bool discrete() const { return Ts > 0.0; }
};

/// Builds a system and checks it: A square, B/C/D conformant, all entries finite, Ts >= 0.
/// Throws std::invalid_argument("state_space: B has 3 rows, A has 4").
StateSpace make_state_space(Eigen::MatrixXd A, Eigen::MatrixXd B, Eigen::MatrixXd C,
                            Eigen::MatrixXd D, double Ts = 0.0);

/// Same checks on an existing system (used by routines that take a StateSpace).
void check_state_space(const StateSpace& sys, const char* who);

/// A static gain y = D u as a system with no states.
StateSpace static_gain(const Eigen::MatrixXd& D, double Ts = 0.0);

/// Eigenvalues of A.
Eigen::VectorXcd poles(const StateSpace& sys);

/// max Re(lambda(A)) (continuous) — the spectral abscissa.
double spectral_abscissa(const Eigen::MatrixXd& A);
/// max |lambda(A)| — the spectral radius.
double spectral_radius(const Eigen::MatrixXd& A);

/// Asymptotic stability: spectral abscissa < 0 (continuous) or spectral radius < 1 (discrete).
/// A system with no states is stable.
bool is_stable(const StateSpace& sys);

/// Frequency response G(jw) = C (jw I - A)^-1 B + D (continuous) or
/// G(e^{jw Ts}) (discrete), w in rad/s. Throws std::domain_error at a pole.
Eigen::MatrixXcd freqresp(const StateSpace& sys, double omega);
/// G(s) at a complex point s (continuous) or z (discrete).
Eigen::MatrixXcd evaluate(const StateSpace& sys, std::complex<double> s);

/// Series connection y = G2 (G1 u): G1's outputs feed G2's inputs.
StateSpace series(const StateSpace& G1, const StateSpace& G2);
/// Parallel connection y = G1 u + G2 u.
StateSpace parallel(const StateSpace& G1, const StateSpace& G2);
/// Feedback: y = G e, e = r + sign * H y (sign = -1: negative feedback). H may be static.
/// Throws std::domain_error if I - sign D_G D_H is singular (ill-posed loop).
StateSpace feedback(const StateSpace& G, const StateSpace& H, int sign = -1);
/// Block-diagonal stacking: [y1; y2] = diag(G1, G2) [u1; u2].
StateSpace append(const StateSpace& G1, const StateSpace& G2);
/// Shared input, stacked outputs: [y1; y2] = [G1; G2] u.
StateSpace stack_outputs(const StateSpace& G1, const StateSpace& G2);
/// Shared output, stacked inputs: y = [G1 G2] [u1; u2].
StateSpace stack_inputs(const StateSpace& G1, const StateSpace& G2);
/// Selects outputs (rows) and inputs (columns) by index.
StateSpace subsystem(const StateSpace& G, const std::vector<int>& outputs,
                     const std::vector<int>& inputs);

/// Minimal realisation: removes uncontrollable, then unobservable modes by the
/// orthogonal staircase (Kalman) decomposition, rank decisions by SVD with
/// tolerance tol (default: n * eps * max(||A||, ||B||, ||C||, 1)).
/// Reference: A. Varga, "Minimal realization procedures based on balancing and
/// related techniques", 1991; the staircase form of Van Dooren (1981).
StateSpace minimal_realisation(const StateSpace& sys, double tol = -1.0);

/// SISO transfer function num(s)/den(s) (coefficients in descending powers)
/// in controllable canonical form. Leading zeros of num are ignored.
/// Throws std::invalid_argument when den is zero or deg num > deg den (improper).
StateSpace transfer_function(const std::vector<double>& num, const std::vector<double>& den,
                             double Ts = 0.0);

/// Diagonal MIMO system diag(g_1, ..., g_k) from SISO transfer functions.
StateSpace diagonal(const std::vector<StateSpace>& channels);

}  // namespace amcgen
