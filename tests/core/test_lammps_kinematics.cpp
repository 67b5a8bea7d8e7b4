// LAMMPS bond_style bpm/rotational's kinematics: its shear force acts at the bond midpoint
// (lever arms d/2), not mid-gap. Checked against LAMMPS' own force expressions, linearised, and
// against a closed-form shear modulus on a lattice of two radii where the two contact points
// give different answers.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <random>

#include "core/explicit/bonds.hpp"
#include "core/network/bond_network.hpp"
#include "core/network/sample.hpp"
#include "core/network/topology.hpp"
#include "core/statics/bond_operator.hpp"
#include "core/statics/static_network.hpp"
#include "tests/core/lattices.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double kD = 1e-3;                         // lattice spacing = bond length d [m]
constexpr double kRa = 0.3 * kD, kRb = 0.45 * kD;   // the two radii [m]
constexpr double kKr = 5e5, kKs = 2e5;              // bond_coeff Kr, Ks [N/m]
constexpr double kKbPerKr = 1e-7, kKtPerKs = 2e-7;  // [m^2]

// Simple cubic of spacing d, 4 x 2 x 2 sites: radius Ra on even x layers, Rb on odd ones, so
// every x bond joins Ra to Rb and every y or z bond two equal spheres.
dem::Packing two_radius_layers() {
  dem::Packing p;
  p.cell = dem::Cell(Eigen::Vector3d(4 * kD, 2 * kD, 2 * kD).asDiagonal());
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) {
        p.x.push_back(kD * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
        p.radius.push_back(i % 2 == 0 ? kRa : kRb);
      }
  return p;
}

dem::Sample lammps_sample(const dem::Packing& p, double r_max) {
  dem::Sample s;
  s.packing = p;
  s.phase.assign(p.x.size(), 0);
  s.materials = {{kKr, kKr / kKs, 1.0}};  // E_star = Kr, K_star = Kr / Ks
  s.phase_names = {"phase"};
  s.bonding.law.name = dem::ContactLawName::lammps_bpm_rotational;
  s.bonding.law.r_max = r_max;
  s.bonding.law.Kb_per_Kr = kKbPerKr;
  s.bonding.law.Kt_per_Ks = kKtPerKs;
  return s;
}

struct Loads {
  std::vector<Eigen::Vector3d> force, torque;  // on each sphere [N], [N m]
};

// BondBPMRotational::elastic_forces (src/BPM/bond_bpm_rotational.cpp, LAMMPS commit 07ac930)
// linearised about the unloaded bond, with LAMMPS' own names: particle 1 is the bond's far end
// j, particle 2 its end i, r = x1 - x2, quaternions = identity + small rotations phi1, phi2.
//   F_rot = Kr (|r| - r0) r^                       normal force on 2
//   Fs    = Ks r gamma s = Ks ((u1 - u2)_perp - phi2 x r)   bond against 2's frame
//         + Fsp = 0.5 Ks r x (phi1 - phi2)          bending part of q21 (theta, cos/sin phi)
//   Ts    = 0.5 r x Fs, on both particles           (Tsp = 0.5 r x Fsp included)
//   Tb + Tt = Kb (phi1 - phi2)_perp + Kt (phi1 - phi2)_par:  +on 2, -on 1
// force on 2 = F_rot + Fs, force on 1 = -(F_rot + Fs).
Loads lammps_loads(const dem::Packing& p, const std::vector<dem::Bond>& bonds,
                   const std::vector<Eigen::Vector3d>& u, const std::vector<Eigen::Vector3d>& phi) {
  Loads out;
  out.force.assign(p.x.size(), Eigen::Vector3d::Zero());
  out.torque.assign(p.x.size(), Eigen::Vector3d::Zero());
  for (const dem::Bond& b : bonds) {
    const Eigen::Vector3d r = p.cell.branch(p.x[b.i], p.x[b.j], b.image);
    const Eigen::Vector3d rhat = r.normalized();
    const Eigen::Matrix3d perp = Eigen::Matrix3d::Identity() - rhat * rhat.transpose();
    const Eigen::Vector3d du = u[b.j] - u[b.i], dphi = phi[b.j] - phi[b.i];
    const Eigen::Vector3d F_rot = b.normal * rhat.dot(du) * rhat;
    const Eigen::Vector3d Fs =
        b.shear * (perp * du - phi[b.i].cross(r)) + 0.5 * b.shear * r.cross(dphi);
    const Eigen::Vector3d Ts = 0.5 * r.cross(Fs);
    const Eigen::Vector3d Tbt = b.bending * perp * dphi + b.twisting * rhat.dot(dphi) * rhat;
    out.force[b.i] += F_rot + Fs;
    out.force[b.j] -= F_rot + Fs;
    out.torque[b.i] += Ts + Tbt;
    out.torque[b.j] += Ts - Tbt;
  }
  return out;
}

// A small random state: displacements ~ amp d, rotations ~ amp [rad].
void random_state(std::size_t n, double amp, unsigned seed, std::vector<Eigen::Vector3d>& u,
                  std::vector<Eigen::Vector3d>& phi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(-1.0, 1.0);
  u.resize(n);
  phi.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    u[s] = amp * kD * Eigen::Vector3d(x(rng), x(rng), x(rng));
    phi[s] = amp * Eigen::Vector3d(x(rng), x(rng), x(rng));
  }
}

// Largest difference between the operator's K q (the energy gradient: minus the loads) and
// `expected`, over the loads' largest entry.
double operator_mismatch(const dem::BondOperator& op, const std::vector<Eigen::Vector3d>& u,
                         const std::vector<Eigen::Vector3d>& phi, const Loads& expected) {
  const std::size_t n = op.sphere_count();
  std::vector<double> q(6 * n), Kq(6 * n);
  for (std::size_t s = 0; s < n; ++s)
    for (int a = 0; a < 3; ++a) {
      q[6 * s + a] = u[op.sphere_of(s)][a];
      q[6 * s + 3 + a] = phi[op.sphere_of(s)][a];
    }
  op.apply<1>(q.data(), Kq.data());
  double worst = 0.0, scale = 0.0;
  for (std::size_t s = 0; s < n; ++s)
    for (int a = 0; a < 3; ++a) {
      const std::uint32_t p = op.sphere_of(s);
      worst = std::max(worst, std::abs(Kq[6 * s + a] + expected.force[p][a]) * kD);
      worst = std::max(worst, std::abs(Kq[6 * s + 3 + a] + expected.torque[p][a]));
      scale =
          std::max({scale, std::abs(expected.force[p][a]) * kD, std::abs(expected.torque[p][a])});
    }
  return worst / scale;
}

}  // namespace

TEST_CASE("The lammps_bpm_rotational operator applies LAMMPS' forces and torques",
          "[core][static][law][physics]") {
  // Every sphere displaced and rotated at random: K q against the linearised LAMMPS expressions
  // summed over the bonds, for radii Ra != Rb. The mid-gap operator on the same bonds misses
  // them by the lever difference (Rb - Ra)/2 = 0.075 d.
  const dem::Packing p = two_radius_layers();
  const dem::StaticNetwork net(lammps_sample(p, 1.1 * kD));
  REQUIRE(net.bonds().size() == 3 * p.x.size());
  std::vector<Eigen::Vector3d> u, phi;
  random_state(p.x.size(), 1e-3, 7, u, phi);
  const Loads expected = lammps_loads(p, net.bonds(), u, phi);
  CHECK(operator_mismatch(net.bond_operator(), u, phi, expected) <= 1e-12);
  const dem::BondOperator mid_gap(p.cell, p.x, p.radius, net.bonds(), net.topology(),
                                  dem::ContactPoint::mid_gap);
  CHECK(operator_mismatch(mid_gap, u, phi, expected) >= 5e-3);
}

TEST_CASE("The explicit bonds under lammps_bpm_rotational linearise to LAMMPS' loads",
          "[core][explicit][law][physics]") {
  // The co-rotational bond law at a state of amplitude 1e-7: its loads are LAMMPS' linear ones
  // to second order (relative 1e-7).
  const dem::Packing p = two_radius_layers();
  const dem::Sample s = lammps_sample(p, 1.1 * kD);
  const std::vector<dem::Bond> bonds = dem::build_bonds(p, s.phase, s.materials, s.bonding);
  std::vector<Eigen::Vector3d> u, phi;
  random_state(p.x.size(), 1e-7, 11, u, phi);
  const Loads expected = lammps_loads(p, bonds, u, phi);
  std::vector<dem::SphereFrame> frames(p.x.size());
  for (std::size_t k = 0; k < p.x.size(); ++k) {
    frames[k].x = p.x[k] + u[k];
    frames[k].Q = Eigen::AngleAxisd(phi[k].norm(), phi[k].normalized()).toRotationMatrix();
  }
  auto worst_mismatch = [&](dem::ContactPoint point) {
    dem::ExplicitBonds eb(p.cell, p.x, p.radius, bonds, point);
    eb.set_cell(p.cell.h());
    const std::vector<dem::PairLoad> loads = eb.loads(frames.data());
    Loads got;
    got.force.assign(p.x.size(), Eigen::Vector3d::Zero());
    got.torque.assign(p.x.size(), Eigen::Vector3d::Zero());
    for (std::size_t b = 0; b < eb.size(); ++b) {
      got.force[eb.sphere_i(b)] += loads[b].force;
      got.force[eb.sphere_j(b)] -= loads[b].force;
      got.torque[eb.sphere_i(b)] += loads[b].torque_i;
      got.torque[eb.sphere_j(b)] += loads[b].torque_j;
    }
    double worst = 0.0, scale = 0.0;
    for (std::size_t k = 0; k < p.x.size(); ++k) {
      worst = std::max({worst, (got.force[k] - expected.force[k]).norm() * kD,
                        (got.torque[k] - expected.torque[k]).norm()});
      scale = std::max({scale, expected.force[k].norm() * kD, expected.torque[k].norm()});
    }
    return worst / scale;
  };
  CHECK(worst_mismatch(dem::ContactPoint::bond_midpoint) <= 1e-5);
  CHECK(worst_mismatch(dem::ContactPoint::mid_gap) >= 5e-3);
}

TEST_CASE("On a lattice of two radii the LAMMPS shear modulus is Ks / (2d), mid-gap's is not",
          "[core][static][law][physics]") {
  // Shear e_xy = eps on the layered lattice. Per column of two spheres A (Ra), B (Rb) and volume
  // 2 d^3, with rotations theta_A, theta_B about z (no displacement relaxes: the two x bonds of
  // B pull it equally), levers a_A, a_B of the x bonds (a_A + a_B = d):
  //   W = ks (eps d - a_A theta_A - a_B theta_B)^2                  two x bonds, shear
  //     + ks d^2 [(eps + theta_A)^2 + (eps + theta_B)^2] / 2        y bonds (equal radii)
  //     + kb (theta_B - theta_A)^2                                  two x bonds, bending
  // minimised over the rotations; C66 = W / (2 V eps^2) = W / (4 d^3 eps^2). LAMMPS' midpoint
  // a_A = a_B = d/2 leaves theta = 0: C66 = ks / (2d) whatever the radii. Mid-gap levers
  // a_A = Ra + g/2, a_B = Rb + g/2 rotate the spheres and lower it. C55 is C66 (y <-> z), and
  // C44 = ks / (2d) for both (its bonds join equal radii); C11 = kr / d.
  const dem::Packing p = two_radius_layers();
  const dem::StaticNetwork net(lammps_sample(p, 1.1 * kD));
  dem::StaticSolverOptions solver;
  solver.tolerance = 1e-12;
  const dem::Matrix6d C = net.homogenize(solver).solution.C;
  const double ks = kKs, kb = kKbPerKr * kKr;
  CHECK_THAT(C(0, 0), WithinRel(kKr / kD, 1e-9));
  for (int k = 3; k < 6; ++k) CHECK_THAT(C(k, k), WithinRel(ks / (2 * kD), 1e-9));

  const double g = kD - kRa - kRb, aA = kRa + 0.5 * g, aB = kRb + 0.5 * g;
  Eigen::Matrix2d M;
  M << 2 * ks * aA * aA + ks * kD * kD + 2 * kb, 2 * ks * aA * aB - 2 * kb,
      2 * ks * aA * aB - 2 * kb, 2 * ks * aB * aB + ks * kD * kD + 2 * kb;
  const Eigen::Vector2d rhs(ks * kD * (2 * aA - kD), ks * kD * (2 * aB - kD));  // eps = 1
  const Eigen::Vector2d theta = M.ldlt().solve(rhs);
  const double shear = kD - aA * theta[0] - aB * theta[1];
  const double W =
      ks * shear * shear +
      0.5 * ks * kD * kD * ((1 + theta[0]) * (1 + theta[0]) + (1 + theta[1]) * (1 + theta[1])) +
      kb * (theta[1] - theta[0]) * (theta[1] - theta[0]);
  const double C66_mid_gap = W / (4 * kD * kD * kD);
  const dem::BondOperator mid_gap(p.cell, p.x, p.radius, net.bonds(), net.topology(),
                                  dem::ContactPoint::mid_gap);
  const dem::Matrix6d Cm = dem::solve_static(mid_gap, solver).C;
  CHECK_THAT(Cm(5, 5), WithinRel(C66_mid_gap, 1e-9));
  CHECK_THAT(Cm(4, 4), WithinRel(C66_mid_gap, 1e-9));
  CHECK_THAT(Cm(3, 3), WithinRel(ks / (2 * kD), 1e-9));
  CHECK(C66_mid_gap < (1 - 1e-3) * ks / (2 * kD));  // the two contact points differ here
}

TEST_CASE("Rigid motion loads no lammps_bpm_rotational bond on a polydisperse packing",
          "[core][static][law][physics]") {
  // u = Omega x x + c, theta = Omega: G = skew(Omega), w = c. With a_i + a_j = |l| every bond's
  // du = Omega x l + l x Omega = 0, whatever the radii.
  const dem::Packing p = dem::testing::jittered_fcc(kD, 3, 0.2, 0.4, 5);
  const dem::StaticNetwork net(lammps_sample(p, 0.85 * kD));
  const dem::BondOperator& op = net.bond_operator();
  const Eigen::Vector3d omega(0.3e-3, -0.7e-3, 0.5e-3), c(2e-6, -1e-6, 3e-6);
  Eigen::Matrix3d G;
  G << 0, -omega.z(), omega.y(), omega.z(), 0, -omega.x(), -omega.y(), omega.x(), 0;
  const std::vector<Eigen::Vector3d> w(op.sphere_count(), c), theta(op.sphere_count(), omega);
  std::vector<Eigen::Vector3d> f, m;
  op.bond_forces(G, w, theta, f, m);
  REQUIRE(f.size() > 3 * p.x.size());
  double worst = 0.0;
  for (std::size_t b = 0; b < f.size(); ++b)
    worst = std::max({worst, f[b].norm(), m[b].norm() / kD});
  CHECK_THAT(worst, WithinAbs(0.0, 1e-12 * kKr * omega.norm() * kD));
}
