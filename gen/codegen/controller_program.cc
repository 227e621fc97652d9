#include "codegen/controller_program.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "codegen/arm_program.h"
#include "codegen/builder.h"
#include "codegen/formats.h"
#include "codegen/ranges.h"
#include "codegen/state_bounds.h"

namespace amcgen::codegen {
namespace {

using Vec = std::vector<Val>;

Range between(double lo, double hi) { return Range{lo, hi, 0.0}; }
Range flag_range() { return Range{0.0, 1.0, 0.0}; }

std::string ix(const std::string& base, std::size_t i) { return base + "_" + std::to_string(i); }

struct Inputs {
  V3 p_n, Phi, v_b, w_b, q, qd;
  V3 p_d, v_d;
  Val psi_d;
  V3 q_d, qd_d, p_e_d, pd_e_d, pdd_e_d;
  Val adaptive, impedance, arm_earth, arm_ref_held;
  std::vector<Val> all;  // every number, for the finiteness and range checks
};

V3 input3(Builder& b, Inputs& in, const std::string& name, const std::array<Range, 3>& r) {
  V3 v;
  for (int i = 0; i < 3; ++i) {
    v[i] = b.input(ix(name, static_cast<std::size_t>(i)), r[static_cast<std::size_t>(i)]);
    in.all.push_back(v[i]);
  }
  return v;
}

Inputs declare_inputs(Builder& b, const DesignData& d, const InputRanges& rg) {
  Inputs in;
  const auto s3 = [](double r) { return std::array<Range, 3>{sym(r), sym(r), sym(r)}; };
  std::array<Range, 3> qr, qdr;
  for (std::size_t i = 0; i < 3; ++i) {
    qr[i] = between(d.links[i].q_min - rg.joint_margin_rad, d.links[i].q_max + rg.joint_margin_rad);
    qdr[i] = sym(rg.joint_rate_radps);
  }
  in.p_n = input3(b, in, "p_n", s3(rg.position_m));
  in.Phi = input3(b, in, "Phi", {sym(M_PI), sym(M_PI), sym(rg.yaw_rad)});
  in.v_b = input3(b, in, "v_b", s3(rg.velocity_mps));
  in.w_b = input3(b, in, "w_b", s3(rg.rate_radps));
  in.q = input3(b, in, "q", qr);
  in.qd = input3(b, in, "qd", qdr);
  in.p_d = input3(b, in, "p_d", s3(rg.position_m));
  in.v_d = input3(b, in, "v_d", s3(rg.velocity_mps));
  in.psi_d = b.input("psi_d", sym(rg.yaw_rad));
  in.all.push_back(in.psi_d);
  in.q_d = input3(b, in, "q_d", qr);
  in.qd_d = input3(b, in, "qd_d", qdr);
  in.p_e_d = input3(b, in, "p_e_d", s3(rg.position_m));
  in.pd_e_d = input3(b, in, "pd_e_d", s3(rg.velocity_mps));
  in.pdd_e_d = input3(b, in, "pdd_e_d", s3(rg.accel_mps2));
  in.adaptive = b.input("adaptive", flag_range());
  in.impedance = b.input("impedance", flag_range());
  in.arm_earth = b.input("arm_earth", flag_range());
  in.arm_ref_held = b.input("arm_ref_held", flag_range());
  return in;
}

// Step 1: finiteness and the declared ranges. The mode flags are numbers 0/1 in the C struct; a value
// other than 0 counts as true (as in C).
struct Checks {
  Val ok_in, out_of_range;
};

Checks check_inputs(Builder& b, Inputs& in, const Program& p) {
  b.section("inputs: finite, and inside the ranges the formats and error bounds are derived for");
  std::vector<Val> finite, outside;
  for (const Val& v : in.all) {
    finite.push_back(b.finite(v, p[v.sig].name + "_finite"));
    const Range r = p[v.sig].range;
    outside.push_back(b.less(v, Builder::constant(r.lo)));
    outside.push_back(b.less(Builder::constant(r.hi), v));
  }
  Checks c;
  c.ok_in = b.all(finite, "inputs_finite");
  c.out_of_range = b.any(outside, "inputs_out_of_range");
  // A flag input read as a condition: x != 0.
  for (Val* f : {&in.adaptive, &in.impedance, &in.arm_earth, &in.arm_ref_held}) {
    const Val lo = b.less(*f, Builder::constant(-0.5)), hi = b.less(Builder::constant(0.5), *f);
    *f = b.any({lo, hi});
  }
  return c;
}

// R_nb(Phi) of eq. (2), ZYX Euler angles.
M3 rotation(Builder& b, const V3& Phi) {
  b.section("eq. (2): R_nb(Phi) = Rz(psi) Ry(theta) Rx(phi)");
  const Val cf = b.cos(Phi[0], "c_phi"), sf = b.sin(Phi[0], "s_phi");
  const Val ct = b.cos(Phi[1], "c_theta"), st = b.sin(Phi[1], "s_theta");
  const Val cp = b.cos(Phi[2], "c_psi"), sp = b.sin(Phi[2], "s_psi");
  const Val stsf = b.mul(st, sf, "s_theta_s_phi"), stcf = b.mul(st, cf, "s_theta_c_phi");
  M3 R;
  R[0][0] = b.mul(cp, ct, "R_00");
  R[0][1] = b.dot({{cp, stsf}, {sp, cf, -1.0}}, {}, "R_01");
  R[0][2] = b.dot({{cp, stcf}, {sp, sf}}, {}, "R_02");
  R[1][0] = b.mul(sp, ct, "R_10");
  R[1][1] = b.dot({{sp, stsf}, {cp, cf}}, {}, "R_11");
  R[1][2] = b.dot({{sp, stcf}, {cp, sf, -1.0}}, {}, "R_12");
  R[2][0] = b.scale(-1.0, st, "R_20");
  R[2][1] = b.mul(ct, sf, "R_21");
  R[2][2] = b.mul(ct, cf, "R_22");
  for (const V3& row : R) b.bound(row, sym(1.0));  // an orthonormal matrix: |R_ij| <= 1
  return R;
}

V3 select3(Builder& b, Val c, const V3& x, const V3& y, const std::string& name) {
  V3 r;
  for (int i = 0; i < 3; ++i) r[i] = b.select(c, x[i], y[i], ix(name, static_cast<std::size_t>(i)));
  return r;
}

struct ArmRef {
  V3 p, pd, pdd;
};

// Step 2: the motion planner's per-period part.
ArmRef arm_reference(Builder& b, const Inputs& in, const M3& R) {
  b.section("motion planner, per period: ^b p_e,d = R^T (p_e,d - p_b), ^b pd_e,d = R^T pd_e,d - v_b - w_b x ^b p_e,d");
  const V3 rel = b.sub3(in.p_e_d, in.p_n, "target_rel");
  const V3 p_c = b.matTvec(R, rel, "p_e_d_comp");
  const V3 Rv = b.matTvec(R, in.pd_e_d, "pd_e_d_rot");
  const V3 wxp = b.cross(in.w_b, p_c, "w_x_p_e_d");
  V3 pd_c;
  for (int i = 0; i < 3; ++i)
    pd_c[i] = b.lin({{1.0, Rv[i]}, {-1.0, in.v_b[i]}, {-1.0, wxp[i]}}, 0.0, ix("pd_e_d_comp", static_cast<std::size_t>(i)));
  ArmRef r;
  r.p = select3(b, in.arm_earth, p_c, in.p_e_d, "p_e_d_b");
  r.pd = select3(b, in.arm_earth, pd_c, in.pd_e_d, "pd_e_d_b");
  r.pdd = in.pdd_e_d;
  return r;
}

// eta_b = [v_b; w_b; phi; theta; psi] with psi unwrapped to within pi of psi_d.
Vec measured_eta(Builder& b, const Inputs& in) {
  b.section("eta_b = [v_b; w_b; phi; theta; psi_d + wrap(psi - psi_d)]");
  const Val dpsi = b.wrap(b.sub(in.Phi[2], in.psi_d, "psi_err_raw"), "psi_err");
  return {in.v_b[0], in.v_b[1], in.v_b[2], in.w_b[0], in.w_b[1], in.w_b[2],
          in.Phi[0], in.Phi[1], b.add(in.psi_d, dpsi, "psi_unwrapped")};
}

// The outer PD loop: zeta_b,d for the outputs (u, v, w: the body-frame velocity command; psi: psi_d;
// r: K_psi wrap(psi_d - psi)).
Vec outer_loop(Builder& b, const DesignData& d, const Inputs& in, const M3& R) {
  b.section("outer loop: v_cmd = v_d + K_p (p_d - p_n) + K_d (v_d - R v_b), zeta_d from R^T v_cmd");
  const V3 p_dot = b.matvec(R, in.v_b, "p_dot");
  V3 v_cmd;
  for (std::size_t i = 0; i < 3; ++i)
    v_cmd[i] = b.lin({{1.0 + d.K_d[i], in.v_d[i]}, {d.K_p[i], in.p_d[i]}, {-d.K_p[i], in.p_n[i]}, {-d.K_d[i], p_dot[i]}},
                     0.0, ix("v_cmd_n", i));
  const V3 v_b_cmd = b.matTvec(R, v_cmd, "v_cmd_b");
  Vec zeta;
  for (std::size_t i = 0; i < d.outputs.size(); ++i) {
    const std::string& o = d.outputs[i];
    if (o == "u") zeta.push_back(v_b_cmd[0]);
    else if (o == "v") zeta.push_back(v_b_cmd[1]);
    else if (o == "w") zeta.push_back(v_b_cmd[2]);
    else if (o == "psi") zeta.push_back(in.psi_d);
    else if (o == "r") zeta.push_back(b.scale(d.K_psi, b.wrap(b.sub(in.psi_d, in.Phi[2]))));
    else throw std::invalid_argument("controller_program: output '" + o + "' has no outer-loop command (u, v, w, psi, r)");
  }
  return zeta;
}

Vec add_vec(Builder& b, const Vec& x, const Vec& y, double sy, const std::string& name) {
  Vec r;
  for (std::size_t i = 0; i < x.size(); ++i) r.push_back(b.lin({{1.0, x[i]}, {sy, y[i]}}, 0.0, ix(name, i)));
  return r;
}

Mat negated(const Mat& A) {
  Mat B = A;
  for (auto& r : B)
    for (auto& x : r) x = -x;
  return B;
}

// [A | B] applied to [x; u]: one accumulation per row.
Vec affine(Builder& b, const Mat& A, const Vec& x, const Mat& B, const Vec& u, const std::string& name) {
  Vec y;
  for (std::size_t i = 0; i < A.size(); ++i) {
    std::vector<std::pair<double, Val>> t;
    for (std::size_t j = 0; j < x.size(); ++j) t.emplace_back(A[i][j], x[j]);
    for (std::size_t j = 0; j < u.size(); ++j) t.emplace_back(B[i][j], u[j]);
    y.push_back(b.lin(t, 0.0, ix(name, i)));
  }
  return y;
}

struct AdaptiveOut {
  Vec u;          // -K eta + u_ad
  Val on_boundary;
};

Vec states(Builder& b, const std::string& name, const std::vector<double>& bound) {
  Vec s;
  for (std::size_t i = 0; i < bound.size(); ++i) s.push_back(b.state(ix(name, i), 0.0, sym(bound[i])));
  return s;
}

// Projection (19)-(20) and the step (18) with the radial clip |mu_hat| <= M.
Vec adaptive_law(Builder& b, const DesignData& d, const Vec& mu, const Vec& y, Val& on_boundary) {
  b.section("eqs. (18)-(20): mu_hat += Ts Gamma Proj(mu_hat, y), then |mu_hat| <= M");
  const double M2 = d.M * d.M, eps = d.epsilon_mu;
  std::vector<Prod> mm, my;
  for (std::size_t i = 0; i < mu.size(); ++i) {
    mm.push_back({mu[i], mu[i]});
    my.push_back({mu[i], y[i]});
  }
  const Val mu2 = b.dot(mm, {}, "mu_sq");
  const Val muy = b.dot(my, {}, "mu_dot_y");
  // f = ((eps + 1) |mu|^2 - M^2) / (eps M^2); grad f = c mu with c > 0, so Proj subtracts
  // grad (grad^T y) f / |grad|^2 = mu (mu^T y) f / |mu|^2 when f >= 0 and mu^T y > 0.
  const Val f = b.lin({{(eps + 1.0) / (eps * M2), mu2}}, -1.0 / eps, "proj_f");
  const Val active = b.all({b.negate(b.less(f, Builder::constant(0.0))), b.less(Builder::constant(0.0), muy)},
                           "proj_active");
  // |mu|^2 >= M^2 / (eps + 1) wherever f >= 0: the guard changes nothing where the projection acts.
  const Val den = b.max(mu2, Builder::constant(M2 / (eps + 1.0)), "proj_den");
  const Val k = b.select(active, b.div(b.mul(muy, f), den), Builder::constant(0.0), "proj_k");
  const double g = d.Ts * d.Gamma;
  Vec next;
  for (std::size_t i = 0; i < mu.size(); ++i)
    next.push_back(b.dot({{k, mu[i], -1.0}}, {}, ix("proj_corr", i)));
  Vec raw;
  for (std::size_t i = 0; i < mu.size(); ++i)
    raw.push_back(b.lin({{1.0, mu[i]}, {g, y[i]}, {g, next[i]}}, 0.0, ix("mu_raw", i)));
  std::vector<Prod> rr;
  for (const Val& r : raw) rr.push_back({r, r});
  // |raw| > M: scale by M / |raw|. The square root is taken of max(|raw|^2, M^2) >= M^2, so that it and
  // the division stay away from zero (the same value wherever the clip acts).
  const Val raw_sq = b.dot(rr, {}, "mu_raw_sq");
  const Val clip = b.less(Builder::constant(d.M * d.M), raw_sq, "mu_clip");
  const Val norm = b.sqrt(b.max(raw_sq, Builder::constant(d.M * d.M)), "mu_raw_norm");
  const Val s = b.select(clip, b.div(Builder::constant(d.M), norm), Builder::constant(1.0), "mu_scale");
  Vec clipped;
  std::vector<Prod> cc;
  for (std::size_t i = 0; i < mu.size(); ++i) {
    clipped.push_back(b.mul(s, raw[i], ix("mu_clipped", i)));
    cc.push_back({clipped.back(), clipped.back()});
  }
  // A guard for fixed32 beyond its formats (tests/fuzz/step_fuzz.cc found |mu_hat| = 16.8 > M = 15.6
  // when |raw| saturated its narrowed format and the scale came out too large): a clipped estimate still
  // beyond M (1 + 2^-10) is dropped to zero. In exact, double or float arithmetic the clip leaves
  // |mu_hat| <= M (1 + a few u), so the guard never acts and the step is the reference's.
  const Val kept = b.less(b.dot(cc, {}, "mu_clipped_sq"), Builder::constant(M2 * (1.0 + std::ldexp(1.0, -10))),
                          "mu_within_M");
  Vec out;
  for (std::size_t i = 0; i < mu.size(); ++i) {
    out.push_back(b.select(kept, clipped[i], Builder::constant(0.0), ix("mu_hat", i)));
    // Clipped: |mu_i| = M |raw_i| / |raw| <= M; else |mu_i| = |raw_i| <= |raw| <= M; and the guard.
    b.bound(out.back(), sym(d.M));
  }
  on_boundary = b.any({active, clip, b.negate(kept)}, "mu_on_boundary");
  return out;
}

struct StateUpdate {
  Val state, value, reset;
};

AdaptiveOut adaptive(Builder& b, const DesignData& d, const Vec& eta, const Vec& zeta, std::vector<StateUpdate>& upd) {
  const std::size_t n = 9, nk = d.CK_d.A.size(), nf = d.CF_d.A.size();
  // The states' declared ranges: worst-case peaks of the filters and the predictor (state_bounds.h).
  std::vector<double> zeta_max, eta_max;
  for (const Val& z : zeta) zeta_max.push_back(b.range(z).max_abs());
  for (const Val& e : eta) eta_max.push_back(b.range(e).max_abs());
  const AdaptiveStateBounds bounds = adaptive_state_bounds(d, zeta_max, eta_max);
  const Val started = b.state("started", 0.0, flag_range());
  const Vec eta_hat = states(b, "eta_hat", bounds.eta_hat);
  const Vec mu_prev = states(b, "mu_hat", std::vector<double>(n, d.M));
  const Vec x_ck = states(b, "x_ck", bounds.x_ck);
  const Vec x_cf = states(b, "x_cf", bounds.x_cf);
  b.section("eq. (17): eta_tilde = eta_hat - eta (the predictor starts at the first measurement)");
  const Val on = b.less(Builder::constant(0.5), started, "predictor_started");
  Vec eh0, tilde;
  for (std::size_t i = 0; i < n; ++i) {
    eh0.push_back(b.select(on, eta_hat[i], eta[i], ix("eta_hat0", i)));
    tilde.push_back(b.sub(eh0[i], eta[i], ix("eta_tilde", i)));
  }
  b.section("y = -P eta_tilde");
  const Vec y = b.const_matvec(negated(d.P), tilde, "proj_y");
  Val on_boundary;
  const Vec mu = adaptive_law(b, d, mu_prev, y, on_boundary);
  b.section("eq. (22): u_ad = (C K_des)_d zeta_d - (C F)_d mu_hat");
  const Vec u_ck = affine(b, d.CK_d.C, x_ck, d.CK_d.D, zeta, "u_ck");
  const Vec u_cf = affine(b, d.CF_d.C, x_cf, d.CF_d.D, mu, "u_cf");
  const Vec u_ad = add_vec(b, u_ck, u_cf, -1.0, "u_ad");
  b.section("filter states: x_ck' = A x_ck + B zeta_d, x_cf' = A x_cf + B mu_hat");
  const Vec x_ck_n = affine(b, d.CK_d.A, x_ck, d.CK_d.B, zeta, "x_ck_new");
  const Vec x_cf_n = affine(b, d.CF_d.A, x_cf, d.CF_d.B, mu, "x_cf_new");
  // The predictor's error feedback enters as G_eta eta; G_eta = 0 (the paper's predictor) adds no term
  // (Builder::lin drops zero coefficients) and no word to the comment, so such a design's code is the same.
  const bool feedback = std::any_of(d.G_eta.begin(), d.G_eta.end(), [](const std::vector<double>& r) {
    return std::any_of(r.begin(), r.end(), [](double x) { return x != 0.0; });
  });
  b.section(std::string("eq. (16), exact ZOH: eta_hat' = Phi eta_hat + G_u u_ad + G_mu mu_hat") +
            (feedback ? " + G_eta eta" : ""));
  Mat Gum = d.G_u;
  for (std::size_t i = 0; i < n; ++i) {
    Gum[i].insert(Gum[i].end(), d.G_mu[i].begin(), d.G_mu[i].end());
    Gum[i].insert(Gum[i].end(), d.G_eta[i].begin(), d.G_eta[i].end());
  }
  Vec umu = u_ad;
  umu.insert(umu.end(), mu.begin(), mu.end());
  umu.insert(umu.end(), eta.begin(), eta.end());
  const Vec eta_hat_n = affine(b, d.Phi, eh0, Gum, umu, "eta_hat_new");
  b.section("eq. (15): u_b = -K eta + u_ad");
  AdaptiveOut out;
  out.u = add_vec(b, b.const_matvec(negated(d.K), eta, "K_eta_neg"), u_ad, 1.0, "u_adaptive");
  out.on_boundary = on_boundary;
  const Val zero = Builder::constant(0.0);
  upd.push_back({started, Builder::constant(1.0), zero});
  for (std::size_t i = 0; i < n; ++i) upd.push_back({eta_hat[i], eta_hat_n[i], zero});
  for (std::size_t i = 0; i < n; ++i) upd.push_back({mu_prev[i], mu[i], zero});
  for (std::size_t i = 0; i < nk; ++i) upd.push_back({x_ck[i], x_ck_n[i], zero});
  for (std::size_t i = 0; i < nf; ++i) upd.push_back({x_cf[i], x_cf_n[i], zero});
  return out;
}

Vec clamp_vec(Builder& b, const Vec& x, const std::vector<double>& lim, Val& saturated, const std::string& name) {
  Vec y;
  std::vector<Val> sat;
  for (std::size_t i = 0; i < x.size(); ++i) {
    y.push_back(b.clamp(x[i], -lim[i], lim[i], ix(name, i)));
    sat.push_back(b.less(Builder::constant(lim[i]), b.abs(x[i])));
  }
  saturated = b.any(sat, name + "_saturated");
  return y;
}

void check_shape(const DesignData& d) {
  if (d.links.size() != 3) throw std::invalid_argument("controller_program: the impedance law needs a 3-DOF arm");
  if (d.CK_d.A.size() > 64 || d.CF_d.A.size() > 64)
    throw std::invalid_argument("controller_program: a filter realisation has more than 64 states");
}

}  // namespace

Program controller_program(const DesignData& d, const InputRanges& ranges) {
  check_shape(d);
  Builder b;
  Inputs in = declare_inputs(b, d, ranges);
  const Checks chk = check_inputs(b, in, b.program());
  const M3 R = rotation(b, in.Phi);
  const ArmRef ref = arm_reference(b, in, R);

  const Vec eta = measured_eta(b, in);
  const Vec zeta = outer_loop(b, d, in, R);
  b.section("basic loop: u_b = -K eta + K_des zeta_d (eq. (22) with mu_hat = 0, C(s) = I)");
  const Vec u_basic = add_vec(b, b.const_matvec(negated(d.K), eta, "K_eta"), b.const_matvec(d.K_des, zeta, "K_des_zeta"),
                              1.0, "u_basic");
  std::vector<StateUpdate> upd;
  const AdaptiveOut ad = adaptive(b, d, eta, zeta, upd);
  Vec u_raw;
  for (std::size_t i = 0; i < 4; ++i) u_raw.push_back(b.select(in.adaptive, ad.u[i], u_basic[i], ix("u_raw", i)));

  b.section("gravity in the body frame, g_b = R^T [0 0 g]");
  const V3 g_b = {b.scale(d.gravity, R[2][0], "g_b_0"), b.scale(d.gravity, R[2][1], "g_b_1"),
                  b.scale(d.gravity, R[2][2], "g_b_2")};
  const ArmLawOut imp = impedance_law(b, d, ArmLawInputs{in.q, in.qd, ref.p, ref.pd, ref.pdd, g_b});
  const PidOut pid = joint_pid(b, d, in.q, in.qd, in.q_d, in.qd_d);

  b.section("saturation, and the result's finiteness");
  Val u_sat;
  const Vec u_b = clamp_vec(b, u_raw, {1.0, 1.0, 1.0, 1.0}, u_sat, "u_b_sat");
  std::vector<double> tmax;
  for (const LinkData& L : d.links) tmax.push_back(L.tau_max);
  // Each arm law saturated, then the active one chosen: the same values as saturating the choice, but
  // in fixed32 the PID's torque keeps its own Q format instead of the impedance law's far wider one.
  Val tau_sat_imp, tau_sat_pid;
  const Vec tau_imp = clamp_vec(b, Vec(imp.tau.begin(), imp.tau.end()), tmax, tau_sat_imp, "tau_imp_sat");
  const Vec tau_pid = clamp_vec(b, Vec(pid.tau.begin(), pid.tau.end()), tmax, tau_sat_pid, "tau_pid_sat");
  Vec tau;
  for (std::size_t i = 0; i < 3; ++i) tau.push_back(b.select(in.impedance, tau_imp[i], tau_pid[i], ix("tau_sat", i)));
  const Val tau_sat = b.select(in.impedance, tau_sat_imp, tau_sat_pid, "tau_sat_saturated");
  std::vector<Val> fin;
  for (const Val& v : u_raw) fin.push_back(b.finite(v));
  for (std::size_t i = 0; i < 3; ++i) fin.push_back(b.select(in.impedance, b.finite(imp.tau[i]), b.finite(pid.tau[i])));
  const Val ok_out = b.all(fin, "outputs_finite");
  const Val commit = b.all({chk.ok_in, ok_out}, "commit");

  b.section("outputs (zero when the step is refused) and status");
  const Val zero = Builder::constant(0.0);
  for (std::size_t i = 0; i < 4; ++i) b.output(ix("u_b", i), b.select(commit, u_b[i], zero));
  for (std::size_t i = 0; i < 3; ++i) b.output(ix("tau", i), b.select(commit, tau[i], zero));
  b.status_bit(kNonFiniteInput, "non_finite_input", b.negate(chk.ok_in));
  b.status_bit(kNonFiniteOutput, "non_finite_output", b.all({chk.ok_in, b.negate(ok_out)}));
  b.status_bit(kUbSaturated, "u_b_saturated", b.all({commit, u_sat}));
  b.status_bit(kTauSaturated, "tau_saturated", b.all({commit, tau_sat}));
  b.status_bit(kMuHatOnBoundary, "mu_hat_on_boundary", b.all({commit, in.adaptive, ad.on_boundary}));
  b.status_bit(kArmDamped, "arm_damped", b.all({commit, in.impedance, imp.damped}));
  b.status_bit(kArmRefHeld, "arm_ref_held", b.all({commit, in.arm_ref_held}));
  b.status_bit(kInputOutOfRange, "input_out_of_range", chk.out_of_range);

  b.section("state update: committed only for a usable step; the inactive mode's states restart");
  for (std::size_t i = 0; i < 3; ++i) upd.push_back({pid.integral[i], pid.integral_next[i], zero});
  const std::size_t n_adaptive = upd.size() - 3;
  const Val pid_mode = b.negate(in.impedance, "pid_mode");
  for (std::size_t i = 0; i < upd.size(); ++i) {
    const Val mode = i < n_adaptive ? in.adaptive : pid_mode;
    const Val active = b.select(mode, upd[i].value, upd[i].reset);
    b.next(upd[i].state, b.select(commit, active, upd[i].state));
  }
  Program p = b.take();
  compute_ranges(p);
  assign_formats(p);
  return p;
}

}  // namespace amcgen::codegen
