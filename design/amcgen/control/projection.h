#pragma once
// The projection operator of eqs. (19)-(20) (Pomet & Praly 1992; Cao & Hovakimyan's L1 book, Def. B.3),
// which keeps the disturbance estimate mu_hat bounded by M:
//   f(mu) = ((eps_mu + 1) mu^T mu - M^2) / (eps_mu M^2),   grad f = 2 (eps_mu + 1) mu / (eps_mu M^2)
//   Proj(mu, y) = y                                            if f < 0, or f >= 0 and grad f^T y <= 0
//               = y - grad f (grad f^T y) f / |grad f|^2        if f >= 0 and grad f^T y > 0.
// The paper's eq. (19) prints mu_hat (not y) in its second case (S2); that is a misprint: with it
// the estimate would grow along itself on the boundary, against the stated purpose, and the
// Lyapunov argument (27) needs (mu_hat - mu)^T (Proj(mu_hat, y) - y) <= 0, which holds for the
// definition above. In continuous time Proj keeps f <= 1, i.e. |mu_hat| <= M.
//
// Flight code: no heap, no exceptions. The caller guarantees M > 0, epsilon_mu > 0 and equal sizes
// (check_projection_parameters, once at construction).
#include <Eigen/Dense>

namespace amcgen {

/// Most entries of mu_hat (the 9 states of eta_b).
constexpr int kMaxMu = 9;
/// mu_hat and y: run-time size (the design's n), fixed capacity. A run-time size keeps Eigen's
/// run-time-size reductions (dot, norm), so the results equal the design library's VectorXd ones bit for bit.
using MuVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxMu, 1>;

/// Throws std::invalid_argument unless M > 0 and epsilon_mu > 0 (both finite); `who` prefixes the message.
void check_projection_parameters(double M, double epsilon_mu, const char* who);

/// f of eq. (19).
double projection_f(const MuVector& mu_hat, double M, double epsilon_mu);

/// Proj(mu_hat, y). *active (if given) tells whether the second case applied.
MuVector projection(const MuVector& mu_hat, const MuVector& y, double M, double epsilon_mu, bool* active = nullptr);

/// One step of the sampled adaptive law (18): mu_hat + dt Gamma Proj(mu_hat, y), followed by the
/// Euclidean projection onto |mu| <= M. The continuous law cannot leave that ball; a finite step
/// of it can overshoot by O(dt), and the second projection is the discrete law's guarantee.
/// *on_boundary (if given) tells whether either projection was active.
MuVector adaptive_step(const MuVector& mu_hat, const MuVector& y, double dt, double Gamma, double M,
                       double epsilon_mu, bool* on_boundary = nullptr);

}  // namespace amcgen
