// amcgen arm SPEC --q q1,q2,... [--qd ...] [--qdd ...] [--json]
//   The spec's arm on a level, motionless platform (paper Section 2.3, eqs. (7), (11)-(13)), in
//   the body frame: end-effector position p_e, Jacobian J_eb, joint-space M, C (matrix), C qd,
//   gravity torques g, rne's torques tau (= M qdd + C qd + g) and the wrench f_arm, n_arm the
//   arm exerts on the platform. Joint values in rad, rad/s, rad/s^2; qd and qdd default to 0.
// amcgen bound SPEC [--q-trim ...] [--with-speed] [--json]
//   The disturbance bound M of Section 3.2 (amcgen/disturbance_bound.h).
// Bad input (a joint count that is not the arm's, a value that is not a finite number, a pose
// outside the joint range) exits 2 with a message on stderr and nothing on stdout.
#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "amcgen/model/arm_dynamics.h"
#include "amcgen/model/vehicle_model.h"
#include "amcgen/model/arm_kinematics.h"
#include "amcgen/model/json_eigen.h"
#include "amcgen/model/spec.h"
#include "amcgen/synthesis/disturbance_bound.h"
#include "commands.h"

namespace amcgen::cli {
namespace {

// A command-line value that cannot be used: reported, exit status 2.
struct BadOption : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "a,b,c" -> dof finite numbers (in `unit`, for the message).
Eigen::VectorXd parse_joints(const std::string& text, const std::string& option, int dof,
                             const char* unit) {
  std::vector<double> values;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    std::string token = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t b = token.find_first_not_of(" \t"), e = token.find_last_not_of(" \t");
    token = b == std::string::npos ? std::string() : token.substr(b, e - b + 1);
    char* end = nullptr;
    errno = 0;
    const double v = token.empty() ? 0.0 : std::strtod(token.c_str(), &end);
    if (token.empty() || end != token.c_str() + token.size() || errno == ERANGE || !std::isfinite(v))
      throw BadOption(fmt::format("{}: '{}' is not a finite number (expected {} comma-separated values in {})",
                                  option, token, dof, unit));
    values.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (static_cast<int>(values.size()) != dof)
    throw BadOption(fmt::format("{}: {} value(s) given, the arm has {} joints", option, values.size(), dof));
  return Eigen::Map<const Eigen::VectorXd>(values.data(), dof);
}

// Joint positions must lie in [q_min, q_max] (inclusive): the arm cannot reach other poses.
void check_range(const ArmModel& arm, const Eigen::VectorXd& q, const std::string& option) {
  for (int i = 0; i < arm.dof(); ++i) {
    const ArmLink& L = arm.links[static_cast<size_t>(i)];
    if (q(i) < L.q_min || q(i) > L.q_max)
      throw BadOption(fmt::format("{}: joint {} = {:.6g} rad is outside its range [{:.6g}, {:.6g}] rad "
                                  "([{:.6g}, {:.6g}] deg)",
                                  option, i + 1, q(i), L.q_min, L.q_max, L.q_min * 180.0 / M_PI,
                                  L.q_max * 180.0 / M_PI));
  }
}

void print_matrix(const char* name, const Eigen::MatrixXd& M) {
  const Eigen::IOFormat f(6, 0, "  ", "\n", "  [", "]");
  std::cout << name << " =\n" << M.format(f) << "\n";
}

void print_vector(const char* name, const Eigen::VectorXd& v, const char* unit) {
  const Eigen::IOFormat f(6, Eigen::DontAlignCols, ", ", ", ", "", "", "[", "]");
  std::cout << name << " = " << v.transpose().format(f) << " " << unit << "\n";
}

}  // namespace

Runner add_arm(CLI::App& app) {
  struct Opts {
    std::string file, q, qd, qdd;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("arm", "Kinematics and dynamics of the spec's arm on a level, motionless platform");
  sub->add_option("SPEC", o->file, "design spec (YAML)")->required();
  sub->add_option("--q", o->q, "joint positions q1,q2,... (rad), within the joint ranges")->required();
  sub->add_option("--qd", o->qd, "joint speeds (rad/s), default 0");
  sub->add_option("--qdd", o->qdd, "joint accelerations (rad/s^2), default 0");
  sub->add_flag("--json", o->json, "print JSON: p_e, J_eb, M, C, C_qd, g, tau, f_arm, n_arm (body frame)");
  return [o]() -> int {
    const Spec spec = load_spec(o->file);
    const ArmModel& arm = spec.arm;
    const int dof = arm.dof();
    Eigen::VectorXd q, qd = Eigen::VectorXd::Zero(dof), qdd = Eigen::VectorXd::Zero(dof);
    try {
      q = parse_joints(o->q, "--q", dof, "rad");
      check_range(arm, q, "--q");
      if (!o->qd.empty()) qd = parse_joints(o->qd, "--qd", dof, "rad/s");
      if (!o->qdd.empty()) qdd = parse_joints(o->qdd, "--qdd", dof, "rad/s^2");
    } catch (const BadOption& e) {
      std::cerr << "amcgen arm: " << e.what() << "\n";
      return 2;
    }
    BaseMotion base;  // level and at rest: only gravity acts on the base frame
    base.g_b = Eigen::Vector3d(0.0, 0.0, spec.frames.gravity);
    const ArmKinematics k = arm_kinematics(arm, q);
    const Eigen::MatrixXd M = M_m(arm, q), C = C_m(arm, q, qd);
    const Eigen::VectorXd C_qd = C * qd, g = g_m(arm, q, base.g_b);
    const ArmWrench w = rne(arm, q, qd, qdd, base);
    if (o->json) {
      const nlohmann::json j{{"p_e", to_json_vector(k.p_e)},   {"J_eb", to_json(Eigen::MatrixXd(k.J_eb))},
                             {"M", to_json(M)},                 {"C", to_json(C)},
                             {"C_qd", to_json_vector(C_qd)},    {"g", to_json_vector(g)},
                             {"tau", to_json_vector(w.tau)},    {"f_arm", to_json_vector(w.f_arm)},
                             {"n_arm", to_json_vector(w.n_arm)}};
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << fmt::format("{}: {}-joint arm on a level, motionless platform (body frame, g = {} m/s^2)\n",
                               o->file, dof, spec.frames.gravity);
      print_vector("q", q, "rad");
      print_vector("qd", qd, "rad/s");
      print_vector("qdd", qdd, "rad/s^2");
      print_vector("p_e", k.p_e, "m");
      print_matrix("J_eb (m/rad)", k.J_eb);
      print_matrix("M (kg m^2)", M);
      print_matrix("C (kg m^2/s)", C);
      print_vector("C qd", C_qd, "N m");
      print_vector("g", g, "N m");
      print_vector("tau = M qdd + C qd + g", w.tau, "N m");
      print_vector("f_arm (on the platform)", w.f_arm, "N");
      print_vector("n_arm (on the platform, about O_b)", w.n_arm, "N m");
    }
    return 0;
  };
}

Runner add_bound(CLI::App& app) {
  struct Opts {
    std::string file, q_trim;
    bool json = false, speed = false;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("bound", "The disturbance bound M of the adaptive loop (paper Section 3.2)");
  sub->add_option("SPEC", o->file, "design spec (YAML)")->required();
  sub->add_option("--q-trim", o->q_trim, "trim pose (rad), default the paper's q0 = 0,pi/2,0");
  sub->add_flag("--with-speed", o->speed, "also search joint speeds up to qd_max (default: joints at rest)");
  sub->add_flag("--json", o->json,
                "print JSON: M, max_norm, relaxation, q_worst, qd_worst, qdd_worst, mu_worst, q_trim, evaluations");
  return [o]() -> int {
    const Spec spec = load_spec(o->file);
    const int dof = spec.arm.dof();
    Eigen::VectorXd q_trim;
    try {
      if (o->q_trim.empty()) {
        if (dof != 3)
          throw BadOption(fmt::format("--q-trim: the arm has {} joints; the default trim pose is the paper's "
                                      "3-joint q0, give one with --q-trim", dof));
        q_trim = paper_trim_pose();
      } else {
        q_trim = parse_joints(o->q_trim, "--q-trim", dof, "rad");
      }
      check_range(spec.arm, q_trim, "--q-trim");
    } catch (const BadOption& e) {
      std::cerr << "amcgen bound: " << e.what() << "\n";
      return 2;
    }
    DisturbanceBoundOptions opt;
    opt.include_joint_speed = o->speed;
    const DisturbanceBound b = disturbance_bound(spec, q_trim, opt);
    const Matrix6d M_id = identified_inertia(spec, q_trim);  // the body mu_m's accelerations are of
    if (o->json) {
      const nlohmann::json j{{"M", b.M},
                             {"max_norm", b.max_norm},
                             {"relaxation", b.relaxation},
                             {"q_worst", to_json_vector(b.q_worst)},
                             {"qd_worst", to_json_vector(b.qd_worst)},
                             {"qdd_worst", to_json_vector(b.qdd_worst)},
                             {"mu_worst", to_json_vector(b.mu_worst)},
                             {"q_trim", to_json_vector(q_trim)},
                             {"identified_on", to_string(spec.hover_model.identified_on)},
                             {"M_id", to_json(Eigen::MatrixXd(M_id))},
                             {"evaluations", b.evaluations}};
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << fmt::format("{}: disturbance bound M = {:.6g} = {} x max ||mu_m||_2 = {} x {:.6g}\n", o->file,
                               b.M, b.relaxation, b.relaxation, b.max_norm);
      print_vector("worst pose q", b.q_worst, "rad");
      print_vector("worst qd", b.qd_worst, "rad/s");
      print_vector("worst qdd", b.qdd_worst, "rad/s^2");
      print_vector("mu_m", b.mu_worst, "(m/s^2, rad/s^2, -)");
      print_vector("trim pose", q_trim, "rad");
      std::cout << fmt::format("mu_m: accelerations of the {} (hover_model.identified_on), mass {:.4g} kg\n",
                               spec.hover_model.identified_on == HoverReading::vehicle
                                   ? "whole vehicle, arm at the trim pose"
                                   : "platform alone",
                               M_id(5, 5));
      std::cout << fmt::format("{} evaluations\n", b.evaluations);
    }
    return 0;
  };
}

}  // namespace amcgen::cli
