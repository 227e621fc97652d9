#include "codegen/arm_program.h"

#include <cmath>
#include <string>

#include "codegen/state_bounds.h"

namespace amcgen::codegen {
namespace {

std::string nm(const std::string& base, std::size_t i) { return base + "_" + std::to_string(i); }

struct Frame {
  M3 R;
  V3 p;
};

V3 col(const M3& R, int j) { return {R[0][j], R[1][j], R[2][j]}; }

// |p_e - o_j| <= R_j = sum_{k >= j} |(a_k, d_k)|: the reach of the chain beyond joint j's origin.
double reach_from(const DesignData& d, std::size_t j) {
  double r = 0.0;
  for (std::size_t k = j; k < d.links.size(); ++k) r += std::hypot(d.links[k].a, d.links[k].d);
  return r;
}

// Bounds of the damped least-squares inverse from ||J||_F^2 <= F2 = sum_j R_j^2 (a column of J is
// z_j x (p_e - o_j), z_j a unit vector) and sigma_1 sigma_2 <= F2 / 2:
//   ||J^-1||_2 = sigma_1 sigma_2 / w <= F2 / (2 w) for w = |det J| >= w0, and for w < w0
//   ||J^#||_2 = max s / (s^2 + lambda^2) <= min(1 / (2 lambda), 1 / sigma_3) <= min(1 / (2 lambda), F2 / (2 w)),
// largest where the two meet, w*^2 = lambda_max^2 / (1 / F2^2 + lambda_max^2 / w0^2): J_sharp = F2 / (2 w*);
//   ||(J J^T + lambda^2 I)^-1||_2 = 1 / (sigma_3^2 + lambda^2) <= 1 / ((2 w / F2)^2 + lambda^2), a quadratic
// in w^2 smallest at w = 0 or w0: S_inv = max(1 / lambda_max^2, F2^2 / (4 w0^2)).
struct DlsBounds {
  double J_sharp = 0.0, S_inv = 0.0;
};
DlsBounds dls_bounds(const DesignData& d) {
  double F2 = 0.0;
  for (std::size_t j = 0; j < 3; ++j) F2 += reach_from(d, j) * reach_from(d, j);
  const double w0 = d.dls_w0, lm = d.dls_lambda_max;
  const double w_star = lm / std::sqrt(1.0 / (F2 * F2) + lm * lm / (w0 * w0));
  DlsBounds b;
  b.J_sharp = F2 / (2.0 * w_star) * (1.0 + 1e-12);
  b.S_inv = std::max(1.0 / (lm * lm), F2 * F2 / (4.0 * w0 * w0)) * (1.0 + 1e-12);
  return b;
}

// ^bT_i, i = 0..3: ^bT_0 = [Rz(base_rotation_z), base_offset], ^{i-1}T_i = Rz(q_i + offset) Tz(d) Tx(a) Rx(alpha).
std::array<Frame, 4> frames(Builder& b, const DesignData& d, const V3& q) {
  std::array<Frame, 4> T;
  const double cz = std::cos(d.base_rotation_z), sz = std::sin(d.base_rotation_z);
  const auto C = Builder::constant;
  T[0].R = {{{C(cz), C(-sz), C(0.0)}, {C(sz), C(cz), C(0.0)}, {C(0.0), C(0.0), C(1.0)}}};
  T[0].p = {C(d.base_offset[0]), C(d.base_offset[1]), C(d.base_offset[2])};
  double reach = 0.0;
  for (std::size_t i = 0; i < 3; ++i) {
    const LinkData& L = d.links[i];
    b.section("link " + std::to_string(i + 1) + ": ^{i-1}T_i = Rz(q_i + offset) Tz(d) Tx(a) Rx(alpha) (D-H)");
    const Val th = b.lin({{1.0, q[i]}}, L.theta_offset, nm("theta", i + 1));
    const Val ct = b.cos(th, nm("c_theta", i + 1)), st = b.sin(th, nm("s_theta", i + 1));
    const double ca = std::cos(L.alpha), sa = std::sin(L.alpha);
    const M3 D = {{{ct, b.scale(-ca, st), b.scale(sa, st)}, {st, b.scale(ca, ct), b.scale(-sa, ct)}, {C(0.0), C(sa), C(ca)}}};
    const V3 Dp = {b.scale(L.a, ct), b.scale(L.a, st), C(L.d)};
    const std::string f = "T" + std::to_string(i + 1);
    T[i + 1].R = b.matmul(T[i].R, D, f + "_R");
    const V3 Rp = b.matvec(T[i].R, Dp, f + "_Rp");
    T[i + 1].p = b.add3(Rp, T[i].p, f + "_p");
    // Products of rotations: |R_ij| <= 1; the origin is within the chain's length of the base's.
    b.bound(T[i + 1].R[0], Range{-1.0, 1.0, 0.0});
    b.bound(T[i + 1].R[1], Range{-1.0, 1.0, 0.0});
    b.bound(T[i + 1].R[2], Range{-1.0, 1.0, 0.0});
    reach += std::hypot(L.a, L.d);
    for (int e = 0; e < 3; ++e) {
      const double o = d.base_offset[static_cast<std::size_t>(e)];
      b.bound(T[i + 1].p[static_cast<std::size_t>(e)], Range{o - reach, o + reach, 0.0});
    }
  }
  return T;
}

struct Kinematics {
  std::array<Frame, 4> T;
  V3 p_e, pd_e;
  M3 J, Jd;  // columns are joints: J[row][joint]
  std::array<V3, 4> w, o_dot;
};

Kinematics kinematics(Builder& b, const DesignData& d, const V3& q, const V3& qd) {
  Kinematics k;
  k.T = frames(b, d, q);
  k.p_e = k.T[3].p;
  b.section("eq. (7): J_eb(:, j) = z_{j-1} x (p_e - o_{j-1}), and its rate along qd");
  const auto C = Builder::constant;
  k.w[0] = {C(0.0), C(0.0), C(0.0)};
  k.o_dot[0] = k.w[0];
  for (std::size_t j = 1; j <= 3; ++j) {
    const V3 z = col(k.T[j - 1].R, 2);
    for (int r = 0; r < 3; ++r)
      k.w[j][r] = b.dot({{z[r], qd[j - 1]}}, {{1.0, k.w[j - 1][r]}}, nm("w" + std::to_string(j), static_cast<std::size_t>(r)));
    const V3 dp = b.sub3(k.T[j].p, k.T[j - 1].p, "link_r" + std::to_string(j));
    const V3 wx = b.cross(k.w[j], dp);
    k.o_dot[j] = b.add3(k.o_dot[j - 1], wx, "o_dot" + std::to_string(j));
  }
  k.pd_e = k.o_dot[3];
  for (std::size_t j = 0; j < 3; ++j) {
    const V3 z = col(k.T[j].R, 2);
    const V3 r = b.sub3(k.p_e, k.T[j].p, nm("r_e", j));
    const V3 Jc = b.cross(z, r, nm("J_col", j));
    b.bound(r, sym(reach_from(d, j)));   // |p_e - o_j| <= R_j
    b.bound(Jc, sym(reach_from(d, j)));  // |z x r| <= |r|
    const V3 zdot = b.cross(k.w[j], z);
    const V3 a1 = b.cross(zdot, r);
    const V3 a2 = b.cross(z, b.sub3(k.pd_e, k.o_dot[j]));
    for (int i = 0; i < 3; ++i) {
      k.J[i][j] = Jc[i];
      k.Jd[i][j] = b.add(a1[i], a2[i], "Jd_" + std::to_string(i) + std::to_string(j));
    }
  }
  return k;
}

double detS_floor(double w0, double lambda_max) {
  // g(w) = max(w^2, lambda(w)^6) with lambda^2 = lambda_max^2 (1 - (w/w0)^2): the first rises, the
  // second falls, so the minimum over [0, w0] is where they cross (bisection), halved for rounding.
  const auto l6 = [&](double w) {
    const double l2 = lambda_max * lambda_max * (1.0 - (w / w0) * (w / w0));
    return l2 * l2 * l2;
  };
  double lo = 0.0, hi = w0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (mid * mid < l6(mid) ? lo : hi) = mid;
  }
  return 0.5 * lo * lo;
}

// The damped least-squares inverse (see the header); returns J^# and the damped flag.
M3 dls_inverse(Builder& b, const DesignData& d, const M3& J, Val& damped) {
  b.section("J^#: J^-1 by cofactors where |det J| >= w0, else J^T (J J^T + lambda^2 I)^-1 (Nakamura-Hanafusa)");
  const V3 c0 = col(J, 0), c1 = col(J, 1), c2 = col(J, 2);
  const V3 r0 = b.cross(c1, c2, "cof0"), r1 = b.cross(c2, c0, "cof1"), r2 = b.cross(c0, c1, "cof2");
  const Val det = b.dot3(c0, r0, "det_J");
  const Val w = b.abs(det, "manipulability");
  const double w0 = d.dls_w0, lm = d.dls_lambda_max;
  damped = b.less(w, Builder::constant(w0), "arm_damped");
  // Undamped: J^-1 = [r0; r1; r2] / det. The guard |det| >= w0 holds wherever the branch is taken.
  const Val sgn = b.select(b.less(det, Builder::constant(0.0)), Builder::constant(-1.0), Builder::constant(1.0));
  const Val det_safe = b.mul(sgn, b.max(w, Builder::constant(w0)), "det_safe");
  const Val inv_det = b.div(Builder::constant(1.0), det_safe, "inv_det");
  const std::array<V3, 3> rows = {r0, r1, r2};
  M3 Jinv;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      Jinv[i][j] = b.mul(rows[i][j], inv_det, "Jinv_" + std::to_string(i) + std::to_string(j));
  // Damped: S = J J^T + lambda^2 I (symmetric positive definite), J^# = J^T S^-1 by cofactors of S.
  const Val r = b.scale(1.0 / w0, b.min(w, Builder::constant(w0)), "w_ratio");
  const Val lambda2 = b.dot({{r, r, -1.0}}, {}, "lambda_sq_unit");
  const Val l2 = b.lin({{lm * lm, lambda2}}, lm * lm, "lambda_sq");
  M3 S;
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      std::vector<std::pair<double, Val>> diag;
      if (i == j) diag.push_back({1.0, l2});
      S[i][j] = b.dot({{J[i][0], J[j][0]}, {J[i][1], J[j][1]}, {J[i][2], J[j][2]}}, diag,
                      "S_" + std::to_string(i) + std::to_string(j));
      S[j][i] = S[i][j];
    }
  const V3 s0 = col(S, 0), s1 = col(S, 1), s2 = col(S, 2);
  const V3 q0 = b.cross(s1, s2, "Scof0"), q1 = b.cross(s2, s0, "Scof1"), q2 = b.cross(s0, s1, "Scof2");
  const Val detS = b.dot3(s0, q0, "det_S");
  // det S = prod (s_i^2 + lambda^2) >= max(w^2, lambda^6) >= the minimum over w < w0 of that bound.
  const double floorS = detS_floor(w0, lm);
  const Val inv_detS = b.div(Builder::constant(1.0), b.max(detS, Builder::constant(floorS)), "inv_det_S");
  const std::array<V3, 3> Sinv_rows = {q0, q1, q2};
  M3 Sinv;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Sinv[i][j] = b.mul(Sinv_rows[i][j], inv_detS);
  M3 Jt;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) Jt[i][j] = J[j][i];
  const M3 Jdamp = b.matmul(Jt, Sinv, "Jdamp");
  const DlsBounds db = dls_bounds(d);  // entries are at most the 2-norms
  for (int i = 0; i < 3; ++i) {
    b.bound(Jinv[i], sym(db.J_sharp));
    b.bound(Jdamp[i], sym(db.J_sharp));
    b.bound(Sinv[i], sym(db.S_inv));
  }
  M3 Js;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      Js[i][j] = b.select(damped, Jdamp[i][j], Jinv[i][j], "Jsharp_" + std::to_string(i) + std::to_string(j));
  return Js;
}

struct LinkTerms {
  std::array<V3, 3> z, r, rc;  // joint axis z_{k-1}, o_k - o_{k-1}, c_k - o_k, in Sigma_b
  std::array<M3, 3> A;         // R_k I_k R_k^T
};

LinkTerms link_terms(Builder& b, const DesignData& d, const Kinematics& k) {
  b.section("link geometry in Sigma_b for the Newton-Euler passes");
  LinkTerms L;
  for (std::size_t i = 0; i < 3; ++i) {
    const M3& R = k.T[i + 1].R;
    L.z[i] = col(k.T[i].R, 2);
    L.r[i] = b.sub3(k.T[i + 1].p, k.T[i].p, nm("ne_r", i));
    const auto& c = d.links[i].com;
    const V3 com = {Builder::constant(c[0]), Builder::constant(c[1]), Builder::constant(c[2])};
    L.rc[i] = b.matvec(R, com, nm("ne_rc", i));
    M3 I;
    for (int a = 0; a < 3; ++a)
      for (int e = 0; e < 3; ++e) I[a][e] = Builder::constant(d.links[i].inertia[a][e]);
    const M3 RI = b.matmul(R, I);
    M3 Rt;
    for (int a = 0; a < 3; ++a)
      for (int e = 0; e < 3; ++e) Rt[a][e] = R[e][a];
    L.A[i] = b.matmul(RI, Rt, nm("ne_A", i));
  }
  return L;
}

// Newton-Euler with the base at rest: M_m acc + C_m(v) v + g_m(g_b) (control/impedance.h rne_at_rest).
V3 rne_at_rest(Builder& b, const DesignData& d, const LinkTerms& L, const V3& v, const V3* acc, const V3* g_b,
               const std::string& tag) {
  const auto C = Builder::constant;
  V3 w = {C(0.0), C(0.0), C(0.0)}, w_dot = w;
  V3 a = g_b ? b.scale3(-1.0, *g_b) : w;
  std::array<V3, 3> F, Mo;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::string s = tag + std::to_string(k);
    const V3 wxz = b.cross(w, L.z[k]);
    V3 wd;
    for (int i = 0; i < 3; ++i) {
      std::vector<Prod> pr = {{v[k], wxz[i]}};
      if (acc) pr.push_back({(*acc)[k], L.z[k][i]});
      wd[i] = b.dot(pr, {{1.0, w_dot[i]}}, "wd_" + s + "_" + std::to_string(i));
    }
    w_dot = wd;
    for (int i = 0; i < 3; ++i) w[i] = b.dot({{v[k], L.z[k][i]}}, {{1.0, w[i]}}, "w_" + s + "_" + std::to_string(i));
    const V3 t1 = b.cross(w_dot, L.r[k]), t2 = b.cross(w, b.cross(w, L.r[k]));
    V3 an;
    for (int i = 0; i < 3; ++i) an[i] = b.lin({{1.0, a[i]}, {1.0, t1[i]}, {1.0, t2[i]}}, 0.0, "acc_" + s + "_" + std::to_string(i));
    a = an;
    const V3 c1 = b.cross(w_dot, L.rc[k]), c2 = b.cross(w, b.cross(w, L.rc[k]));
    const double m = d.links[k].mass;
    for (int i = 0; i < 3; ++i)
      F[k][i] = b.lin({{m, a[i]}, {m, c1[i]}, {m, c2[i]}}, 0.0, "F_" + s + "_" + std::to_string(i));
    const V3 Aw = b.matvec(L.A[k], w), Awd = b.matvec(L.A[k], w_dot);
    const V3 wAw = b.cross(w, Aw);
    Mo[k] = b.add3(Awd, wAw, "Mo_" + s);
  }
  V3 tau, f = {C(0.0), C(0.0), C(0.0)}, nmv = f;
  for (int i = 2; i >= 0; --i) {
    const auto k = static_cast<std::size_t>(i);
    const std::string s = tag + std::to_string(k);
    const V3 arm = b.add3(L.r[k], L.rc[k]);
    const V3 m1 = b.cross(arm, F[k]), m2 = b.cross(L.r[k], f);
    V3 nn;
    for (int e = 0; e < 3; ++e)
      nn[e] = b.lin({{1.0, Mo[k][e]}, {1.0, m1[e]}, {1.0, nmv[e]}, {1.0, m2[e]}}, 0.0, "n_" + s + "_" + std::to_string(e));
    nmv = nn;
    f = b.add3(f, F[k], "f_" + s);
    tau[k] = b.dot3(L.z[k], nmv, "tau_" + s);
  }
  return tau;
}

}  // namespace

ArmLawOut impedance_law(Builder& b, const DesignData& d, const ArmLawInputs& in) {
  const Kinematics k = kinematics(b, d, in.q, in.qd);
  ArmLawOut out;
  const M3 Js = dls_inverse(b, d, k.J, out.damped);
  b.section("x = J^# pd_d, a = J^# (pdd_d - Jdot x)");
  const V3 x = b.matvec(Js, in.pd_d, "ff_x");
  const V3 Jdx = b.matvec(k.Jd, x, "Jd_x");
  const V3 pdd = b.sub3(in.pdd_d, Jdx, "ff_pdd");
  const V3 acc = b.matvec(Js, pdd, "ff_a");
  // |J^# v|_i <= ||J^#||_2 |v|_2, |v|_2 from the components' ranges.
  const double J_sharp = dls_bounds(d).J_sharp;
  auto norm_of = [&](const V3& v) {
    double s = 0.0;
    for (const Val& c : v) s += b.range(c).max_abs() * b.range(c).max_abs();
    return std::sqrt(s);
  };
  b.bound(x, sym(J_sharp * norm_of(in.pd_d)));
  b.bound(acc, sym(J_sharp * norm_of(pdd)));
  const LinkTerms L = link_terms(b, d, k);
  b.section("M_m a + C_m x + g_m = rne(q, (qd + x)/2, a; g_b) - rne(q, (qd - x)/2, 0; 0)");
  V3 vp, vm;
  for (int i = 0; i < 3; ++i) {
    vp[i] = b.lin({{0.5, in.qd[i]}, {0.5, x[i]}}, 0.0, "ne_vp_" + std::to_string(i));
    vm[i] = b.lin({{0.5, in.qd[i]}, {-0.5, x[i]}}, 0.0, "ne_vm_" + std::to_string(i));
  }
  const V3 t_plus = rne_at_rest(b, d, L, vp, &acc, &in.g_b, "p");
  const V3 t_minus = rne_at_rest(b, d, L, vm, nullptr, nullptr, "m");
  b.section("impedance: J^T (K_D (pd_d - pd_e) + K_P (p_d - p_e)), and the servos' virtual stops");
  const V3 ev = b.sub3(in.pd_d, k.pd_e, "imp_ev"), ep = b.sub3(in.p_d, k.p_e, "imp_ep");
  V3 force;
  for (int i = 0; i < 3; ++i) {
    std::vector<std::pair<double, Val>> t;
    for (int j = 0; j < 3; ++j) {
      t.emplace_back(d.K_D[i][j], ev[j]);
      t.emplace_back(d.K_P[i][j], ep[j]);
    }
    force[i] = b.lin(t, 0.0, "imp_force_" + std::to_string(i));
  }
  const V3 jtf = b.matTvec(k.J, force, "imp_jtf");
  for (std::size_t i = 0; i < 3; ++i) {
    const LinkData& Ld = d.links[i];
    const Val above = b.max(b.lin({{1.0, in.q[i]}}, -Ld.q_max), Builder::constant(0.0));
    const Val below = b.min(b.lin({{1.0, in.q[i]}}, -Ld.q_min), Builder::constant(0.0));
    out.tau[i] = b.lin({{1.0, t_plus[i]}, {-1.0, t_minus[i]}, {Ld.armature, acc[i]}, {1.0, jtf[i]},
                        {-d.stop_stiffness, above}, {-d.stop_stiffness, below}},
                       0.0, nm("tau_impedance", i));
  }
  return out;
}

PidOut joint_pid(Builder& b, const DesignData& d, const V3& q, const V3& qd, const V3& q_d, const V3& qd_d) {
  b.section("joint PID (Sec. 3.4.2): tau = K_p e + K_i int e + K_d (qd_d - qd)");
  PidOut out;
  for (std::size_t i = 0; i < 3; ++i) {
    out.integral[i] = b.state(nm("pid_integral", i), 0.0, Range{});
    const Val e = b.sub(q_d[i], q[i], nm("pid_e", i));
    const double e_max = b.range(e).max_abs();
    const double edot_max = b.range(qd_d[i]).max_abs() + b.range(qd[i]).max_abs();
    const double I_max = pid_integral_bound(d, i, e_max, edot_max);  // state_bounds.h: no analytic bound
    b.set_range(out.integral[i], Range{-I_max, I_max, 0.0});
    out.integral_next[i] = b.lin({{1.0, out.integral[i]}, {d.Ts, e}}, 0.0, nm("pid_integral_new", i));
    out.tau[i] = b.lin({{d.pid_K_p[i], e}, {d.pid_K_i[i], out.integral_next[i]}, {d.pid_K_d[i], qd_d[i]}, {-d.pid_K_d[i], qd[i]}},
                       0.0, nm("tau_pid", i));
  }
  return out;
}

}  // namespace amcgen::codegen
