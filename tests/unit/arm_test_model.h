#pragma once
// Test arms: the paper's manipulator (Table 2) with assumed mass properties, and seeded random
// arms that exercise what the paper's arm does not (theta offsets, a base offset, full inertia
// tensors, off-axis centres of mass, more joints).
#include <Eigen/Dense>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>

#include <cmath>
#include <random>

#include "amcgen/model/arm_model.h"

namespace amcgen::test {

inline double deg(double x) { return x * M_PI / 180.0; }

// Radius of the test arm's links, m. A truly slender rod (no inertia about its own axis) would
// make M_m singular at the paper's home pose q0 = [0, 90, 0] deg, where the hanging arm lies
// on joint 1's axis Z_b; a 15 mm radius keeps it definite.
constexpr double kLinkRadius = 0.015;

// Solid cylinder of mass m, length L and radius r along axis `axis` of its frame, about its
// centre: m r^2 / 2 about the axis, m (3 r^2 + L^2) / 12 across it.
inline Eigen::Matrix3d rod_inertia(double m, double L, int axis, double r = kLinkRadius) {
  Eigen::Matrix3d I = Eigen::Matrix3d::Identity() * (m * (3 * r * r + L * L) / 12.0);
  I(axis, axis) = m * r * r / 2.0;
  return I;
}

// Paper Table 2: a = [0, 0.15, 0.16] m, alpha = [90, 0, 0] deg, d = [0.08, 0, 0] m, ranges
// [-90, 90], [0, 150], [-150, 0] deg, Sigma_0 = Sigma_b turned 90 deg about Z_b. The masses
// are not published (only the 0.9 kg total): 0.35 / 0.30 / 0.25 kg, each a thin cylinder
// (radius kLinkRadius) with its centre of mass halfway along the link. Link 1 runs from o_0 to o_1
// along Z_0, which is -Y_1 in Sigma_1 (alpha_1 = 90 deg); links 2 and 3 run along -X_i back to
// o_{i-1}.
inline ArmModel paper_arm() {
  ArmModel arm;
  arm.base_rotation_z = deg(90.0);
  const double a[3] = {0.0, 0.15, 0.16}, alpha[3] = {90.0, 0.0, 0.0}, d[3] = {0.08, 0.0, 0.0};
  const double lo[3] = {-90.0, 0.0, -150.0}, hi[3] = {90.0, 150.0, 0.0};
  const double m[3] = {0.35, 0.30, 0.25};
  for (int i = 0; i < 3; ++i) {
    ArmLink L;
    L.a = a[i];
    L.alpha = deg(alpha[i]);
    L.d = d[i];
    L.q_min = deg(lo[i]);
    L.q_max = deg(hi[i]);
    L.mass = m[i];
    L.tau_max = 4.0;
    L.qd_max = 5.0;
    L.qdd_max = 20.0;
    arm.links.push_back(L);
  }
  arm.links[0].com = Eigen::Vector3d(0.0, -0.04, 0.0);
  arm.links[0].inertia = rod_inertia(m[0], 0.08, 1);
  arm.links[1].com = Eigen::Vector3d(-0.075, 0.0, 0.0);
  arm.links[1].inertia = rod_inertia(m[1], 0.15, 0);
  arm.links[2].com = Eigen::Vector3d(-0.08, 0.0, 0.0);
  arm.links[2].inertia = rod_inertia(m[2], 0.16, 0);
  return arm;
}

// A random arm with dof joints: D-H lengths up to 0.3 m, any alpha and offset, a base offset,
// masses 0.1..1 kg, coms anywhere within 0.1 m, and full positive-definite inertia tensors.
inline ArmModel random_arm(std::mt19937& rng, int dof) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ArmModel arm;
  arm.base_rotation_z = M_PI * u(rng);
  arm.base_offset = 0.1 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  for (int i = 0; i < dof; ++i) {
    ArmLink L;
    L.a = 0.3 * std::abs(u(rng));
    L.alpha = M_PI * u(rng);
    L.d = 0.3 * u(rng);
    L.theta_offset = M_PI * u(rng);
    L.q_min = -M_PI;
    L.q_max = M_PI;
    L.mass = 0.55 + 0.45 * u(rng);
    L.com = 0.1 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    Eigen::Matrix3d B;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) B(r, c) = 0.05 * u(rng);
    L.inertia = L.mass * (B * B.transpose() + 1e-4 * Eigen::Matrix3d::Identity());
    arm.links.push_back(L);
  }
  return arm;
}

// Uniformly random joint angles within the arm's limits.
inline Eigen::VectorXd random_q(std::mt19937& rng, const ArmModel& arm) {
  Eigen::VectorXd q(arm.dof());
  for (int i = 0; i < arm.dof(); ++i) {
    std::uniform_real_distribution<double> u(arm.links[i].q_min, arm.links[i].q_max);
    q(i) = u(rng);
  }
  return q;
}

inline Eigen::VectorXd random_vector(std::mt19937& rng, int n, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

inline KDL::Vector kdl(const Eigen::Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }
inline Eigen::Vector3d eig(const KDL::Vector& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

inline KDL::JntArray kdl(const Eigen::VectorXd& v) {
  KDL::JntArray a(static_cast<unsigned>(v.size()));
  a.data = v;
  return a;
}

// Appends the arm to a KDL chain. KDL's segment = joint at the segment's root (RotZ: about
// Z_{i-1}) followed by f_tip, so Segment(RotZ, Frame::DH(a, alpha, d, theta_offset)) is the D-H
// step Rz(q) Rz(theta_offset) Tz(d) Tx(a) Rx(alpha). The segment's inertia is expressed in its
// tip frame (Sigma_i) about the tip origin, given through the com and the inertia about it.
inline void append_arm(const ArmModel& arm, KDL::Chain& chain) {
  chain.addSegment(
      KDL::Segment(KDL::Joint(KDL::Joint::Fixed),
                   KDL::Frame(KDL::Rotation::RotZ(arm.base_rotation_z), kdl(arm.base_offset))));
  for (const ArmLink& L : arm.links) {
    const Eigen::Matrix3d& I = L.inertia;
    const KDL::RotationalInertia Ic(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ),
                                  KDL::Frame::DH(L.a, L.alpha, L.d, L.theta_offset),
                                  KDL::RigidBodyInertia(L.mass, kdl(L.com), Ic)));
  }
}

// The arm on a fixed base: the chain's root is Sigma_b.
inline KDL::Chain kdl_chain(const ArmModel& arm) {
  KDL::Chain chain;
  append_arm(arm, chain);
  return chain;
}

// The arm on a floating base: the root is the earth frame Sigma_n and six massless virtual
// joints, [x y z] along the earth axes, then psi about Z, theta about Y, phi about X (so that
// the body attitude is Rz(psi) Ry(theta) Rx(phi), eq. (2)), carry Sigma_b. KDL's joint vector
// is [p_b; psi; theta; phi; q].
inline KDL::Chain kdl_floating_chain(const ArmModel& arm) {
  KDL::Chain chain;
  for (auto type : {KDL::Joint::TransX, KDL::Joint::TransY, KDL::Joint::TransZ, KDL::Joint::RotZ,
                    KDL::Joint::RotY, KDL::Joint::RotX})
    chain.addSegment(KDL::Segment(KDL::Joint(type)));
  append_arm(arm, chain);
  return chain;
}

}  // namespace amcgen::test
