#include "amcgen/numerics/structure.h"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <stdexcept>
#include "amcgen/numerics/constants.h"
#include "amcgen/numerics/require.h"

namespace amcgen {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXcd;



// Round-off level of an entry of M_k relative to its magnitude bound: k products of inner
// dimension n (each <= n eps relative to |.||.|) plus one rounding of each of the k + 1 data
// factors, doubled twice for safety (first-order analysis, Higham, ASNA, Sec. 3.5).
double markov_gamma(int k, Index n) { return 4.0 * (k + 1) * (static_cast<double>(n) + 1) * kEps; }

std::string format_row(const Eigen::RowVectorXd& v) {
  std::string s = "[";
  for (Index j = 0; j < v.size(); ++j) s += fmt::format("{}{:.6g}", j ? ", " : "", v(j));
  return s + "]";
}

std::string format_matrix(const MatrixXd& M) {
  std::string out = "[";
  for (Index i = 0; i < M.rows(); ++i) {
    const std::string r = format_row(M.row(i));
    out += (i ? "; " : "") + r.substr(1, r.size() - 2);
  }
  return out + "]";
}

std::string format_ints(const std::vector<int>& v) {
  std::string s = "[";
  for (size_t j = 0; j < v.size(); ++j) s += fmt::format("{}{}", j ? ", " : "", v[j]);
  return s + "]";
}

// Markov parameters with their entrywise magnitude bounds |C||A|^{k-1}|B| (|D| for k = 0):
// value[k] - exact is below markov_gamma(k, n) * magnitude[k] entrywise.
struct MarkovWithMagnitude {
  std::vector<MatrixXd> value, magnitude;
};

MarkovWithMagnitude markov_with_magnitude(const StateSpace& G, int count) {
  MarkovWithMagnitude out;
  out.value.reserve(count);
  out.magnitude.reserve(count);
  if (count <= 0) return out;
  out.value.push_back(G.D);
  out.magnitude.push_back(G.D.cwiseAbs());
  const MatrixXd Aabs = G.A.cwiseAbs(), Babs = G.B.cwiseAbs();
  MatrixXd P = G.C, Pabs = G.C.cwiseAbs();  // C A^{k-1} and |C| |A|^{k-1}
  MatrixXd next(P.rows(), P.cols());
  for (int k = 1; k < count; ++k) {
    out.value.push_back(P * G.B);
    out.magnitude.push_back(Pabs * Babs);
    if (k + 1 < count) {
      next.noalias() = P * G.A;
      P.swap(next);
      next.noalias() = Pabs * Aabs;
      Pabs.swap(next);
    }
  }
  return out;
}

// Relative degrees together with the decoupling matrix and its magnitude bound, in one
// pass over k = 0..n (stops when every row is decided).
struct InfinityStructure {
  std::vector<int> r;
  MatrixXd dec, dec_magnitude;
};

InfinityStructure structure_at_infinity(const StateSpace& G, double tol) {
  const Index n = G.states(), m = G.inputs(), p = G.outputs();
  InfinityStructure s;
  s.r.assign(p, -1);
  s.dec = MatrixXd::Zero(p, m);
  s.dec_magnitude = MatrixXd::Zero(p, m);
  Index undecided = p;
  // Optional engineering threshold on top of the round-off bound (see the header).
  const double normA = G.A.norm(), normB = G.B.norm(), normD = G.D.norm();
  const Eigen::VectorXd normC = G.C.rowwise().norm();
  auto scan = [&](const MatrixXd& M, const MatrixXd& Mabs, int k) {
    const double g = markov_gamma(k, n);
    for (Index i = 0; i < p; ++i) {
      if (s.r[i] >= 0) continue;
      const double floor =
          tol > 0 ? tol * (k == 0 ? normD : normC(i) * std::pow(normA, k - 1) * normB) : 0.0;
      for (Index j = 0; j < m; ++j) {
        if (std::abs(M(i, j)) > std::max(g * Mabs(i, j), floor)) {
          s.r[i] = k;
          s.dec.row(i) = M.row(i);
          s.dec_magnitude.row(i) = Mabs.row(i);
          --undecided;
          break;
        }
      }
    }
  };
  scan(G.D, G.D.cwiseAbs(), 0);
  if (undecided == 0 || n == 0) return s;
  const MatrixXd Aabs = G.A.cwiseAbs(), Babs = G.B.cwiseAbs();
  MatrixXd P = G.C, Pabs = G.C.cwiseAbs(), next(p, n), M(p, m), Mabs(p, m);
  // Cayley-Hamilton: C_i A^j B = 0 for j < n implies it for all j, so k <= n suffices.
  for (int k = 1; k <= n && undecided > 0; ++k) {
    M.noalias() = P * G.B;
    Mabs.noalias() = Pabs * Babs;
    scan(M, Mabs, k);
    next.noalias() = P * G.A;
    P.swap(next);
    next.noalias() = Pabs * Aabs;
    Pabs.swap(next);
  }
  return s;
}

// An expansion plus a first-order round-off bound per coefficient entry (unscaled: the error
// is below gamma * bound for the gamma of the computation).
struct BoundedSeries {
  LaurentSeries series;
  std::vector<MatrixXd> bound;
};

BoundedSeries inverse_with_bound(const StateSpace& H, int terms, bool with_bound, const char* who) {
  require(terms >= 0, fmt::format("{}: terms = {} is negative", who, terms));
  check_state_space(H, who);
  const Index m = H.inputs();
  if (H.outputs() != m)
    throw std::domain_error(fmt::format("{}: H is {}x{}, not square, so it has no two-sided inverse", who,
                                        H.outputs(), m));
  const InfinityStructure s = structure_at_infinity(H, -1);
  std::vector<int> dead;
  for (Index i = 0; i < m; ++i)
    if (s.r[i] < 0) dead.push_back(static_cast<int>(i));
  if (!dead.empty())
    throw std::domain_error(fmt::format(
        "{}: output(s) {} (0-based) are unaffected by every input (relative degree -1), so H is singular",
        who, format_ints(dead)));

  // Singularity of Dec is judged after row and column equilibration, so that output and
  // input units do not decide it.
  MatrixXd scaled = s.dec;
  for (Index i = 0; i < m; ++i) {
    const double mx = scaled.row(i).cwiseAbs().maxCoeff();
    if (mx > 0) scaled.row(i) /= mx;
  }
  for (Index j = 0; j < m; ++j) {
    const double mx = scaled.col(j).cwiseAbs().maxCoeff();
    if (mx > 0) scaled.col(j) /= mx;
  }
  if (m > 0) {
    const Eigen::VectorXd sv = Eigen::JacobiSVD<MatrixXd>(scaled).singularValues();
    const double ratio = sv(m - 1) / sv(0);
    const double limit = 8.0 * static_cast<double>(m) * kEps;
    if (!(ratio > limit))
      throw std::domain_error(fmt::format(
          "{}: the decoupling matrix Dec (row i = C_i A^(r_i-1) B, or D_i if r_i = 0) is singular: "
          "sigma_min/sigma_max = {:.3g} <= {:.3g} after equilibration, vector relative degree r = {}, "
          "Dec = {}. H^-1 then has no expansion (R H)^-1 R with R = diag(s^r_i) (H may still be "
          "invertible, with a non-diagonal interactor)",
          who, ratio, limit, format_ints(s.r), format_matrix(s.dec)));
  }

  const int rmax = m > 0 ? *std::max_element(s.r.begin(), s.r.end()) : 0;
  BoundedSeries out;
  out.series.top = rmax;
  if (terms == 0) return out;

  // E_l row i = row i of M_{r_i + l}, l = 1 .. terms-1.
  const MarkovWithMagnitude mk = markov_with_magnitude(H, rmax + terms);
  std::vector<MatrixXd> E(terms), Eabs(terms), Emag(terms);
  for (int l = 1; l < terms; ++l) {
    E[l].resize(m, m);
    Emag[l].resize(m, m);
    for (Index i = 0; i < m; ++i) {
      E[l].row(i) = mk.value[s.r[i] + l].row(i);
      Emag[l].row(i) = mk.magnitude[s.r[i] + l].row(i);
    }
    Eabs[l] = E[l].cwiseAbs();
  }

  const Eigen::PartialPivLU<MatrixXd> lu(s.dec);
  std::vector<MatrixXd> F(terms), Fabs(terms), Fb;
  F[0] = lu.inverse();
  Fabs[0] = F[0].cwiseAbs();
  const MatrixXd& Ginv = Fabs[0];  // |Dec^-1|
  if (with_bound) {
    Fb.resize(terms);
    Fb[0] = Ginv * s.dec_magnitude * Ginv;  // first-order: d(Dec^-1) = -Dec^-1 dDec Dec^-1
  }
  MatrixXd S(m, m), Sb(m, m);
  for (int k = 1; k < terms; ++k) {
    S.setZero();
    for (int l = 1; l <= k; ++l) S.noalias() += E[l] * F[k - l];
    F[k] = -lu.solve(S);
    Fabs[k] = F[k].cwiseAbs();
    if (with_bound) {
      Sb.noalias() = s.dec_magnitude * Fabs[k];
      for (int l = 1; l <= k; ++l) {
        Sb.noalias() += Emag[l] * Fabs[k - l];
        Sb.noalias() += Eabs[l] * Fb[k - l];
      }
      Fb[k] = Ginv * Sb;
    }
  }

  // Column j of F_k multiplies s^{r_j - k} = s^{top - t} with t = k + top - r_j.
  out.series.coeffs.assign(terms, MatrixXd::Zero(m, m));
  if (with_bound) out.bound.assign(terms, MatrixXd::Zero(m, m));
  for (int t = 0; t < terms; ++t) {
    for (Index j = 0; j < m; ++j) {
      const int k = t - rmax + s.r[j];
      if (k < 0) continue;
      out.series.coeffs[t].col(j) = F[k].col(j);
      if (with_bound) out.bound[t].col(j) = Fb[k].col(j);
    }
  }
  return out;
}

void check_series(const LaurentSeries& L, const char* who, const char* name) {
  for (size_t k = 1; k < L.coeffs.size(); ++k)
    require(L.coeffs[k].rows() == L.coeffs[0].rows() && L.coeffs[k].cols() == L.coeffs[0].cols(),
            fmt::format("{}: {}.coeffs[{}] is {}x{}, coeffs[0] is {}x{}", who, name, k, L.coeffs[k].rows(),
                        L.coeffs[k].cols(), L.coeffs[0].rows(), L.coeffs[0].cols()));
}

// Product of expansions; when both bounds are given, also the bound of the product:
// |d(sum L_a R_b)| <= sum (dL_a |R_b| + |L_a| dR_b + rounding ~ |L_a||R_b|).
BoundedSeries multiply_impl(const LaurentSeries& L, const std::vector<MatrixXd>* Lb, const LaurentSeries& R,
                            const std::vector<MatrixXd>* Rb, int terms) {
  const char* who = "multiply";
  require(terms >= 0, fmt::format("{}: terms = {} is negative", who, terms));
  check_series(L, who, "L");
  check_series(R, who, "R");
  require(static_cast<size_t>(terms) <= L.coeffs.size() && static_cast<size_t>(terms) <= R.coeffs.size(),
          fmt::format("{}: {} terms requested but L has {} and R has {} coefficients", who, terms,
                      L.coeffs.size(), R.coeffs.size()));
  BoundedSeries out;
  out.series.top = L.top + R.top;
  if (terms == 0) return out;
  require(L.coeffs[0].cols() == R.coeffs[0].rows(),
          fmt::format("{}: L is {}x{} but R is {}x{}", who, L.coeffs[0].rows(), L.coeffs[0].cols(),
                      R.coeffs[0].rows(), R.coeffs[0].cols()));
  const bool bounded = Lb != nullptr && Rb != nullptr;
  std::vector<MatrixXd> Labs, Rabs;
  if (bounded) {
    for (int a = 0; a < terms; ++a) {
      Labs.push_back(L.coeffs[a].cwiseAbs());
      Rabs.push_back(R.coeffs[a].cwiseAbs());
    }
  }
  const Index p = L.coeffs[0].rows(), q = R.coeffs[0].cols();
  out.series.coeffs.assign(terms, MatrixXd::Zero(p, q));
  if (bounded) out.bound.assign(terms, MatrixXd::Zero(p, q));
  for (int t = 0; t < terms; ++t) {
    for (int a = 0; a <= t; ++a) {
      out.series.coeffs[t].noalias() += L.coeffs[a] * R.coeffs[t - a];
      if (bounded) {
        out.bound[t].noalias() += (*Lb)[a] * Rabs[t - a];
        out.bound[t].noalias() += Labs[a] * ((*Rb)[t - a] + Rabs[t - a]);
      }
    }
  }
  return out;
}

// ---- invariant zeros (Emami-Naeini & Van Dooren 1982) ----

struct Quadruple {
  MatrixXd A, B, C, D;
};

Index count_above(const Eigen::VectorXd& sv, double tol) {
  Index r = 0;
  for (Index i = 0; i < sv.size(); ++i)
    if (sv(i) > tol) ++r;
  return r;
}

// Reduces [A - zI, B; C, D] to an equivalent pencil (same finite zeros with multiplicity)
// whose D has full row rank. One step: compress D's rows, U^T [C D] = [C1 D1; C2 0]; rows
// [C2 0] of rank tau are compressed to [0 S] by a state rotation V = [Zk Zt]; the tau
// constant rows with invertible S then eliminate the Zt states by unimodular row operations,
// which leaves the system (Zk^T A Zk, Zk^T B, [Zt^T A Zk; C1 Zk], [Zt^T B; D1]). Zero rows
// are dropped. Each step removes tau >= 1 states or ends the loop.
void reduce_to_full_row_rank(Quadruple& q, double tol) {
  for (;;) {
    const Index n = q.A.rows(), m = q.B.cols(), p = q.C.rows();
    if (p == 0) return;
    MatrixXd U = MatrixXd::Identity(p, p);
    Index rho = 0;
    if (m > 0) {
      const Eigen::JacobiSVD<MatrixXd> svd(q.D, Eigen::ComputeFullU);
      rho = count_above(svd.singularValues(), tol);
      U = svd.matrixU();
    }
    if (rho == p) return;
    const MatrixXd C1 = U.leftCols(rho).transpose() * q.C;
    const MatrixXd D1 = U.leftCols(rho).transpose() * q.D;
    Index tau = 0;
    MatrixXd Z;
    if (n > 0) {
      const MatrixXd C2 = U.rightCols(p - rho).transpose() * q.C;
      const Eigen::JacobiSVD<MatrixXd> svd(C2, Eigen::ComputeFullV);
      tau = count_above(svd.singularValues(), tol);
      Z = svd.matrixV();
    }
    if (tau == 0) {  // the p - rho rows [C2 0] are zero: drop them
      q.C = C1;
      q.D = D1;
      return;
    }
    const MatrixXd Zk = Z.rightCols(n - tau), Zt = Z.leftCols(tau);
    const MatrixXd AZk = q.A * Zk;
    Quadruple r;
    r.A = Zk.transpose() * AZk;
    r.B = Zk.transpose() * q.B;
    r.C.resize(tau + rho, n - tau);
    r.C.topRows(tau) = Zt.transpose() * AZk;
    r.C.bottomRows(rho) = C1 * Zk;
    r.D.resize(tau + rho, m);
    r.D.topRows(tau) = Zt.transpose() * q.B;
    r.D.bottomRows(rho) = D1;
    q = std::move(r);
  }
}

void transpose_in_place(Quadruple& q) {
  q.A.transposeInPlace();
  MatrixXd Bt = q.C.transpose();
  q.C = q.B.transpose();
  q.B = std::move(Bt);
  q.D.transposeInPlace();
}

double system_matrix_norm(const StateSpace& G) {
  return std::sqrt(G.A.squaredNorm() + G.B.squaredNorm() + G.C.squaredNorm() + G.D.squaredNorm());
}

}  // namespace

std::vector<Eigen::MatrixXd> markov_parameters(const StateSpace& G, int count) {
  check_state_space(G, "markov_parameters");
  require(count >= 0, fmt::format("markov_parameters: count = {} is negative", count));
  return markov_with_magnitude(G, count).value;
}

std::vector<int> relative_degrees(const StateSpace& G, double tol) {
  check_state_space(G, "relative_degrees");
  require(std::isfinite(tol), "relative_degrees: tol is not finite");
  return structure_at_infinity(G, tol).r;
}

Eigen::MatrixXd decoupling_matrix(const StateSpace& G, double tol) {
  check_state_space(G, "decoupling_matrix");
  require(std::isfinite(tol), "decoupling_matrix: tol is not finite");
  InfinityStructure s = structure_at_infinity(G, tol);
  std::vector<int> dead;
  for (size_t i = 0; i < s.r.size(); ++i)
    if (s.r[i] < 0) dead.push_back(static_cast<int>(i));
  if (!dead.empty())
    throw std::domain_error(fmt::format(
        "decoupling_matrix: output(s) {} (0-based) have relative degree -1 (unaffected by every input)",
        format_ints(dead)));
  return std::move(s.dec);
}

Eigen::VectorXcd transmission_zeros(const StateSpace& G) {
  check_state_space(G, "transmission_zeros");
  const Index n = G.states(), m = G.inputs(), p = G.outputs();
  if (n == 0) return VectorXcd(0);
  const double tol = static_cast<double>((n + p) * (n + m)) * kEps * system_matrix_norm(G);

  Quadruple q{G.A, G.B, G.C, G.D};
  // Primal pass: D full row rank; dual pass: D full column rank. In exact arithmetic D is
  // then square invertible; the loop repeats only if inconsistent rank decisions left it not.
  const int max_passes = static_cast<int>(n + p + m) + 2;
  int pass = 0;
  for (; pass < max_passes; ++pass) {
    reduce_to_full_row_rank(q, tol);
    transpose_in_place(q);
    reduce_to_full_row_rank(q, tol);
    transpose_in_place(q);
    if (q.D.rows() == q.D.cols()) break;
  }
  if (pass == max_passes)
    throw std::logic_error(fmt::format("transmission_zeros: reduction did not converge (D is {}x{})",
                                       q.D.rows(), q.D.cols()));
  const Index nf = q.A.rows(), pf = q.D.rows();
  if (nf == 0) return VectorXcd(0);

  // Column compression [C D] Q = [R1^T 0]: with Q2 = last nf columns of Q the pencil becomes
  // block triangular, det P(z) = +-det(R1) det([A B] Q2 - z [I 0] Q2).
  MatrixXd Q2 = MatrixXd::Identity(nf + pf, nf);
  if (pf > 0) {
    MatrixXd CD(pf, nf + pf);
    CD << q.C, q.D;
    const Eigen::HouseholderQR<MatrixXd> qr(CD.transpose());
    const MatrixXd Q = qr.householderQ() * MatrixXd::Identity(nf + pf, nf + pf);
    Q2 = Q.rightCols(nf);
  }
  MatrixXd AB(nf, nf + pf);
  AB << q.A, q.B;
  const MatrixXd At = AB * Q2;
  const MatrixXd Bt = Q2.topRows(nf);
  const Eigen::GeneralizedEigenSolver<MatrixXd> ges(At, Bt, false);
  if (ges.info() != Eigen::Success)
    throw std::domain_error("transmission_zeros: QZ iteration did not converge");
  const double beta_tol = 16.0 * static_cast<double>(nf) * kEps * Bt.norm();
  const double too_large = system_matrix_norm(G) / std::sqrt(kEps);
  VectorXcd z(nf);
  Index count = 0;
  for (Index i = 0; i < nf; ++i) {
    const double beta = ges.betas()(i);
    if (std::abs(beta) <= beta_tol) continue;  // infinite eigenvalue
    const std::complex<double> zi = ges.alphas()(i) / beta;
    if (std::abs(zi) > too_large) continue;  // an infinite zero split by rounding (see header)
    z(count++) = zi;
  }
  z.conservativeResize(count);
  return z;
}

bool is_minimum_phase(const StateSpace& G) {
  const VectorXcd z = transmission_zeros(G);
  const double delta = 16.0 * (static_cast<double>(G.states()) + 1) * kEps * system_matrix_norm(G);
  for (Index i = 0; i < z.size(); ++i) {
    const bool inside = G.discrete() ? std::abs(z(i)) < 1.0 - delta : z(i).real() < -delta;
    if (!inside) return false;
  }
  return true;
}

LaurentSeries laurent_series(const StateSpace& G, int terms) {
  check_state_space(G, "laurent_series");
  require(terms >= 0, fmt::format("laurent_series: terms = {} is negative", terms));
  return LaurentSeries{0, markov_with_magnitude(G, terms).value};
}

LaurentSeries inverse_laurent_series(const StateSpace& H, int terms) {
  return inverse_with_bound(H, terms, false, "inverse_laurent_series").series;
}

LaurentSeries multiply(const LaurentSeries& L, const LaurentSeries& R, int terms) {
  return multiply_impl(L, nullptr, R, nullptr, terms).series;
}

std::vector<int> row_degrees(const LaurentSeries& L, double tol) {
  check_series(L, "row_degrees", "L");
  require(std::isfinite(tol), "row_degrees: tol is not finite");
  if (L.coeffs.empty()) return {};
  double threshold = tol;
  if (tol < 0) {
    double largest = 0;
    for (const MatrixXd& c : L.coeffs)
      if (c.size() > 0) largest = std::max(largest, c.cwiseAbs().maxCoeff());
    threshold = 8.0 * static_cast<double>(L.coeffs.size()) * kEps * largest;
  }
  const Index p = L.coeffs[0].rows();
  std::vector<int> deg(p, INT_MIN);
  for (Index i = 0; i < p; ++i) {
    for (size_t t = 0; t < L.coeffs.size(); ++t) {
      if (L.coeffs[t].row(i).cwiseAbs().maxCoeff() > threshold) {
        deg[i] = L.top - static_cast<int>(t);
        break;
      }
    }
  }
  return deg;
}

Properness filter_inverse_product_properness(const std::vector<int>& rho, const StateSpace& H,
                                             const StateSpace& W,
                                             const std::vector<std::string>& row_names) {
  const char* who = "filter_inverse_product_properness";
  check_state_space(H, who);
  check_state_space(W, who);
  const Index m = H.inputs();
  require(W.outputs() == H.outputs(),
          fmt::format("{}: W has {} outputs but H has {} outputs", who, W.outputs(), H.outputs()));
  require(W.Ts == H.Ts, fmt::format("{}: sample times differ (H {} s, W {} s)", who, H.Ts, W.Ts));
  require(static_cast<Index>(rho.size()) == m,
          fmt::format("{}: {} filter relative degrees for {} rows (inputs of H)", who, rho.size(), m));
  for (size_t i = 0; i < rho.size(); ++i)
    require(rho[i] >= 0, fmt::format("{}: rho[{}] = {} is negative (C(s) must be proper)", who, i, rho[i]));
  require(row_names.empty() || static_cast<Index>(row_names.size()) == m,
          fmt::format("{}: {} row names for {} rows", who, row_names.size(), m));

  // Window: polynomial part (max r + 1 terms) plus n_H + n_W Markov parameters of the
  // strictly proper part (Cayley-Hamilton, see the header), plus one spare.
  const std::vector<int> r = relative_degrees(H);
  const int rmax = r.empty() ? 0 : std::max(0, *std::max_element(r.begin(), r.end()));
  const Index nH = H.states(), nW = W.states();
  const int K = rmax + 2 + static_cast<int>(nH + nW);
  const BoundedSeries Hinv = inverse_with_bound(H, K, true, who);
  const MarkovWithMagnitude Wm = markov_with_magnitude(W, K);
  const LaurentSeries Ws{0, Wm.value};
  const BoundedSeries P = multiply_impl(Hinv.series, &Hinv.bound, Ws, &Wm.magnitude, K);
  const double gamma = 4.0 * static_cast<double>(nH + nW + m + 1) * (K + 1) * kEps;

  Properness out{true, true, std::vector<int>(m, INT_MIN), ""};
  for (Index i = 0; i < m; ++i) {
    int deg = INT_MIN;
    for (int t = 0; t < K && deg == INT_MIN; ++t) {
      const MatrixXd& c = P.series.coeffs[t];
      for (Index j = 0; j < c.cols(); ++j) {
        if (std::abs(c(i, j)) > gamma * P.bound[t](i, j)) {
          deg = P.series.top - t;
          break;
        }
      }
    }
    const std::string label =
        row_names.empty() ? fmt::format("row {}", i + 1) : fmt::format("row {} ({})", i + 1, row_names[i]);
    std::string line;
    if (deg == INT_MIN) {
      line = fmt::format("{}: H^-1 W is identically zero: strictly proper", label);
    } else {
      const int d = deg - rho[i];
      out.row_degree[i] = d;
      std::string driver;
      if (deg == rmax && rmax > 0) {
        std::vector<int> outs;
        for (size_t j = 0; j < r.size(); ++j)
          if (r[j] == rmax) outs.push_back(static_cast<int>(j) + 1);
        driver = fmt::format(", the largest relative degree of H (vector relative degree {}, attained by output(s) {})",
                             format_ints(r), format_ints(outs).substr(1, format_ints(outs).size() - 2));
      } else {
        driver = fmt::format(" (H has vector relative degree {})", format_ints(r));
      }
      const std::string verdict =
          d > 0 ? fmt::format("improper (the product grows like s^{})", d)
                : d == 0 ? "proper, not strictly (the product tends to a nonzero constant)"
                         : fmt::format("strictly proper (the product decays like s^{})", d);
      line = fmt::format("{}: H^-1 W {} like s^{}{}, and c_{} has relative degree {}: {}", label,
                         deg >= 0 ? "grows" : "decays", deg, driver, i + 1, rho[i], verdict);
      if (d > 0) out.proper = false;
      if (d >= 0) out.strictly_proper = false;
    }
    out.why += (i ? "\n" : "") + line;
  }
  return out;
}

}  // namespace amcgen
