// Leapfrog integration with local and viscous damping in a deforming periodic cell.
// SPDX-License-Identifier: MIT
#include "core/explicit/integrator.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "core/error.hpp"
#include "core/explicit/simd.hpp"

namespace dem {
namespace {

// Fixed work units: partial sums are formed per chunk and added in chunk order.
constexpr std::size_t kContactChunk = 2048;  // bonds chunk themselves (ExplicitBonds)
constexpr std::size_t kSphereChunk = 1024;

std::size_t chunks_of(std::size_t n, std::size_t chunk) { return (n + chunk - 1) / chunk; }

// Rotation matrix of the unit quaternion (w, x, y, z).
[[gnu::always_inline]] inline void quaternion_to_matrix(const Eigen::Vector4d& q,
                                                        Eigen::Matrix3d& R) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  R(0, 0) = 1.0 - 2.0 * (y * y + z * z);
  R(0, 1) = 2.0 * (x * y - w * z);
  R(0, 2) = 2.0 * (x * z + w * y);
  R(1, 0) = 2.0 * (x * y + w * z);
  R(1, 1) = 1.0 - 2.0 * (x * x + z * z);
  R(1, 2) = 2.0 * (y * z - w * x);
  R(2, 0) = 2.0 * (x * z - w * y);
  R(2, 1) = 2.0 * (y * z + w * x);
  R(2, 2) = 1.0 - 2.0 * (x * x + y * y);
}

// q <- exp(phi / 2) q for a rotation vector phi [rad], renormalised.
[[gnu::always_inline]] inline void rotate_quaternion(Eigen::Vector4d& q,
                                                     const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  const double half = 0.5 * angle;
  double c, s;        // cos(half), sin(half) / angle
  if (half < 1e-4) {  // Taylor series, exact to rounding here
    const double h2 = half * half;
    c = 1.0 - 0.5 * h2 + h2 * h2 * (1.0 / 24.0);
    s = 0.5 - h2 * (1.0 / 12.0);
  } else {
    c = std::cos(half);
    s = std::sin(half) / angle;
  }
  const double rw = c, rx = s * phi[0], ry = s * phi[1], rz = s * phi[2];
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  Eigen::Vector4d out(rw * w - rx * x - ry * y - rz * z, rw * x + rx * w + ry * z - rz * y,
                      rw * y - rx * z + ry * w + rz * x, rw * z + rx * y - ry * x + rz * w);
  // One Newton step of q / |q|: the product of unit quaternions is unit to rounding, and this
  // keeps it there without a square root and a division per sphere and step.
  q = out * (1.5 - 0.5 * out.squaredNorm());
}

Eigen::Vector3d axial_of_skew(const Eigen::Matrix3d& L) {
  return Eigen::Vector3d(0.5 * (L(2, 1) - L(1, 2)), 0.5 * (L(0, 2) - L(2, 0)),
                         0.5 * (L(1, 0) - L(0, 1)));
}

void build_csr(std::size_t spheres, std::size_t pairs, const std::vector<std::uint32_t>& ends_i,
               const std::vector<std::uint32_t>& ends_j, std::vector<std::size_t>& start,
               std::vector<std::uint32_t>& adj) {
  start.assign(spheres + 1, 0);
  for (std::size_t p = 0; p < pairs; ++p) {
    ++start[ends_i[p] + 1];
    ++start[ends_j[p] + 1];
  }
  for (std::size_t s = 0; s < spheres; ++s) start[s + 1] += start[s];
  adj.resize(start[spheres]);
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t p = 0; p < pairs; ++p) {
    adj[fill[ends_i[p]]++] = static_cast<std::uint32_t>(2 * p);
    adj[fill[ends_j[p]]++] = static_cast<std::uint32_t>(2 * p + 1);
  }
}

// Everything the per-sphere update reads and writes.
struct UpdateContext {
  const ExplicitBonds* bonds;
  const SphereLoad* on_i;
  const SphereLoad* on_j;
  const PairLoad* contact_loads;
  const std::size_t* contact_start;
  const std::uint32_t* contact_adj;
  const std::vector<bool>* has_pairs;
  const double *inv_mass, *inv_inertia, *mass, *inertia;
  Eigen::Vector3d* v;
  Eigen::Vector3d* w;
  SphereFrame* frames;
  Eigen::Vector4d* quaternion;
  const Eigen::Vector3d* x_at_rebuild;  // null without contacts
  Eigen::Matrix3d F, since;
  Eigen::Vector3d spin;
  double alpha, keep, gain, dt;
  bool measure;
};

// Gather, damp and move spheres [begin, end); acc as in advance().
[[gnu::always_inline]] inline void update_body(const UpdateContext& u, std::size_t begin,
                                               std::size_t end, std::array<double, 5>& acc) {
  const double alpha = u.alpha, dt = u.dt;
  for (std::size_t s = begin; s < end; ++s) {
    Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque = Eigen::Vector3d::Zero();
    if (u.bonds->is_sphere_i(s)) {
      force = u.on_i[s].force;
      torque = u.on_i[s].torque;
    }
    for (std::size_t e = u.bonds->j_begin(s), e_end = u.bonds->j_begin(s + 1); e < e_end; ++e) {
      force += u.on_j[e].force;
      torque += u.on_j[e].torque;
    }
    for (std::size_t e = u.contact_start[s]; e < u.contact_start[s + 1]; ++e) {
      const std::uint32_t code = u.contact_adj[e];
      const PairLoad& p = u.contact_loads[code >> 1];
      if (code & 1u) {
        force -= p.force;
        torque += p.torque_j;
      } else {
        force += p.force;
        torque += p.torque_i;
      }
    }
    acc[4] += force.sum() + torque.sum();
    const double im = u.inv_mass[s], ii = u.inv_inertia[s];
    Eigen::Vector3d& v = u.v[s];
    Eigen::Vector3d& w = u.w[s];
    const Eigen::Vector3d v_old = v, w_old = w;
    if (u.measure && (*u.has_pairs)[s]) {
      acc[0] += force.norm();
      acc[1] += 1.0;
    }
    if (alpha > 0.0) {
      for (int a = 0; a < 3; ++a) {
        // copysign instead of sign(): they differ only where the mid-step velocity is exactly
        // zero, which needs F = 0 there (then both give 0) or an exact cancellation.
        force[a] -= std::copysign(alpha * std::abs(force[a]), v[a] + 0.5 * dt * force[a] * im);
        torque[a] -= std::copysign(alpha * std::abs(torque[a]), w[a] + 0.5 * dt * torque[a] * ii);
      }
    }
    v = u.keep * v + (u.gain * im) * force;
    w = u.keep * w + (u.gain * ii) * torque;
    SphereFrame& fr = u.frames[s];
    fr.x = u.F * fr.x + dt * v;
    rotate_quaternion(u.quaternion[s], dt * (w + u.spin));
    quaternion_to_matrix(u.quaternion[s], fr.Q);
    if (u.measure) acc[2] += 0.5 * (u.mass[s] * v.dot(v_old) + u.inertia[s] * w.dot(w_old));
    if (u.x_at_rebuild) {
      acc[3] = std::max(acc[3], (fr.x - u.since * u.x_at_rebuild[s]).norm());
    }
  }
}

using UpdateFn = void (*)(const UpdateContext&, std::size_t, std::size_t, std::array<double, 5>&);

void update_default(const UpdateContext& u, std::size_t begin, std::size_t end,
                    std::array<double, 5>& acc) {
  update_body(u, begin, end, acc);
}

#if DEM_EXPLICIT_AVX2
// The same code compiled for AVX2 and FMA (contracted a*b+c), picked at run time on CPUs that
// have them: about a quarter fewer instructions. Results then differ from the default build in
// the last bits, identically for any thread count.
DEM_EXPLICIT_AVX2_CLONE void update_avx2(const UpdateContext& u, std::size_t begin, std::size_t end,
                                         std::array<double, 5>& acc) {
  update_body(u, begin, end, acc);
}
#endif

UpdateFn pick_update() {
#if DEM_EXPLICIT_AVX2
  if (has_avx2_fma()) return update_avx2;
#endif
  return update_default;
}
}  // namespace

Eigen::Matrix3d matrix_exponential(const Eigen::Matrix3d& A) {
  const double norm = A.cwiseAbs().rowwise().sum().maxCoeff();
  int squarings = 0;
  if (norm > 0.5) squarings = static_cast<int>(std::ceil(std::log2(norm / 0.5)));
  const Eigen::Matrix3d B = A / std::ldexp(1.0, squarings);
  Eigen::Matrix3d E = Eigen::Matrix3d::Identity(), term = Eigen::Matrix3d::Identity();
  for (int k = 1; k <= 12; ++k) {
    term = term * B / static_cast<double>(k);
    E += term;
  }
  for (int k = 0; k < squarings; ++k) E = E * E;
  return E;
}

ExplicitIntegrator::ExplicitIntegrator(const Cell& cell, const std::vector<Eigen::Vector3d>& x,
                                       const std::vector<double>& radius,
                                       const std::vector<Bond>& bonds, const SphereInertia& inertia,
                                       double dt, const DampingOptions& damping,
                                       std::unique_ptr<ContactSet> contacts, ContactPoint point)
    : h_(cell.h()),
      h0_(cell.h()),
      dt_(dt),
      damping_(damping),
      bonds_(cell, x, radius, bonds, point),
      contacts_(std::move(contacts)),
      radius_(radius),
      inertia_(inertia) {
  const std::size_t n = x.size();
  if (!(damping.local >= 0.0 && damping.local < 1.0) ||
      !(damping.viscous >= 0.0 && damping.viscous <= 1.0)) {
    throw std::invalid_argument(
        "ExplicitIntegrator: local damping must be in [0, 1) and viscous damping in [0, 1]");
  }
  set_inertia(inertia, dt);
  x0_ = x;
  frames_.resize(n);
  for (std::size_t s = 0; s < n; ++s) frames_[s].x = x[s];
  quaternion_.assign(n, Eigen::Vector4d(1.0, 0.0, 0.0, 0.0));
  v_.assign(n, Eigen::Vector3d::Zero());
  w_.assign(n, Eigen::Vector3d::Zero());
  bond_on_i_.assign(n, SphereLoad{});
  bond_on_j_.assign(bonds_.size(), SphereLoad{});

  if (contacts_) {
    rebuild_contacts();
  } else {
    contact_start_.assign(n + 1, 0);
  }
  build_adjacency();
}

void ExplicitIntegrator::build_adjacency() {
  const std::size_t n = frames_.size();
  has_pairs_.assign(n, false);
  for (std::size_t s = 0; s < n; ++s) {
    has_pairs_[s] = bonds_.is_sphere_i(s) || bonds_.j_begin(s + 1) > bonds_.j_begin(s) ||
                    contact_start_[s + 1] > contact_start_[s];
  }
}

void ExplicitIntegrator::rebuild_contacts() {
  const std::size_t n = frames_.size();
  contacts_->rebuild(Cell(h_), frames_);
  contact_loads_.assign(contacts_->size(), PairLoad{});
  std::vector<std::uint32_t> ends_i(contacts_->size()), ends_j(contacts_->size());
  for (std::size_t c = 0; c < contacts_->size(); ++c) {
    ends_i[c] = contacts_->sphere_i(c);
    ends_j[c] = contacts_->sphere_j(c);
  }
  build_csr(n, contacts_->size(), ends_i, ends_j, contact_start_, contact_adj_);
  x_at_rebuild_.resize(n);
  for (std::size_t s = 0; s < n; ++s) x_at_rebuild_[s] = frames_[s].x;
  h_at_rebuild_ = h_;
  ++rebuilds_;
}

void ExplicitIntegrator::set_inertia(const SphereInertia& inertia, double dt) {
  const std::size_t n = radius_.size();
  if (inertia.mass.size() != n || inertia.inertia.size() != n) {
    throw std::invalid_argument("ExplicitIntegrator: one mass and inertia per sphere");
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("ExplicitIntegrator: time step must be finite and > 0");
  }
  inv_mass_.resize(n);
  inv_inertia_.resize(n);
  for (std::size_t s = 0; s < n; ++s) {
    if (!(inertia.mass[s] > 0.0) || !(inertia.inertia[s] > 0.0) ||
        !std::isfinite(inertia.mass[s]) || !std::isfinite(inertia.inertia[s])) {
      throw std::invalid_argument("ExplicitIntegrator: masses and inertias must be finite, > 0");
    }
    inv_mass_[s] = 1.0 / inertia.mass[s];
    inv_inertia_[s] = 1.0 / inertia.inertia[s];
  }
  inertia_ = inertia;
  dt_ = dt;
}

void ExplicitIntegrator::reset() {
  const std::size_t n = frames_.size();
  h_ = h0_;
  for (std::size_t s = 0; s < n; ++s) {
    frames_[s].x = x0_[s];
    frames_[s].Q.setIdentity();
  }
  quaternion_.assign(n, Eigen::Vector4d(1.0, 0.0, 0.0, 0.0));
  v_.assign(n, Eigen::Vector3d::Zero());
  w_.assign(n, Eigen::Vector3d::Zero());
  last_L_.setZero();
  step_ = 0;
  time_ = 0.0;
  measuring_ = false;
  measurement_ = ExplicitMeasurement{};
  if (contacts_) {
    contacts_->clear();
    rebuild_contacts();
    build_adjacency();
  }
}

void ExplicitIntegrator::set_velocities(const std::vector<Eigen::Vector3d>& v,
                                        const std::vector<Eigen::Vector3d>& w) {
  if (v.size() != v_.size() || w.size() != w_.size()) {
    throw std::invalid_argument("set_velocities: one velocity per sphere");
  }
  v_ = v;
  w_ = w;
}

std::vector<Matrix6d> ExplicitIntegrator::stiffness_blocks() const {
  std::vector<Matrix6d> blocks(frames_.size(), Matrix6d::Zero());
  bonds_.add_diagonal_blocks(frames_.data(), blocks);
  if (contacts_) contacts_->add_diagonal_blocks(Cell(h_), frames_.data(), blocks);
  return blocks;
}

Matrix6d ExplicitIntegrator::affine_stiffness() const {
  return bonds_.affine_stiffness(frames_.data(), h_.determinant());
}

void ExplicitIntegrator::compute_forces(bool measure, bool energy) {
  bonds_.set_cell(h_);
  const std::size_t bond_chunks = bonds_.chunk_count();
  const std::size_t nc = contacts_ ? contacts_->size() : 0;
  const std::size_t contact_chunks = chunks_of(nc, kContactChunk);
  std::vector<PairSums> partial(measure ? bond_chunks + contact_chunks : 0);
  const SphereFrame* frames = frames_.data();
  SphereLoad* on_i = bond_on_i_.data();
  SphereLoad* on_j = bond_on_j_.data();
  PairLoad* contact_out = contact_loads_.data();
  const Eigen::Matrix3d L = last_L_;
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t c = 0; c < bond_chunks + contact_chunks; ++c) {
    PairSums* sums = measure ? &partial[c] : nullptr;
    if (c < bond_chunks) {
      bonds_.compute(c, frames, on_i, on_j, sums, energy);
    } else {
      const std::size_t begin = (c - bond_chunks) * kContactChunk;
      const std::size_t end = std::min(nc, begin + kContactChunk);
      contacts_->compute(begin, end, h_, L, frames, v_.data(), w_.data(), dt_, contact_out, sums,
                         energy);
    }
  }
  measuring_ = measure;
  if (measure) {
    PairSums total;
    for (const PairSums& p : partial) total.add(p);
    measurement_ = ExplicitMeasurement{};
    measurement_.step = step_;
    measurement_.time = time_;
    measurement_.volume = h_.determinant();
    measurement_.stress = total.moment / measurement_.volume;
    measurement_.mean_pair_force =
        total.loaded_pairs > 0.0 ? total.force_magnitude / total.loaded_pairs : 0.0;
    measurement_.potential_energy = total.energy;
    measurement_.active_contacts = contacts_ ? contacts_->active() : 0;
  }
}

void ExplicitIntegrator::advance(const Eigen::Matrix3d& L) {
  if (!L.allFinite()) throw NumericalError("explicit step: velocity gradient is not finite");
  const Eigen::Matrix3d F = matrix_exponential(L * dt_);
  const Eigen::Matrix3d h_next = F * h_;
  if (!(h_next.determinant() > 0.0)) {
    throw NumericalError("explicit step: the cell degenerates (det h <= 0)");
  }
  const Eigen::Vector3d spin = axial_of_skew(L);
  const double alpha = damping_.local, c = damping_.viscous, dt = dt_;
  const double keep = (1.0 - 0.5 * c) / (1.0 + 0.5 * c), gain = dt / (1.0 + 0.5 * c);
  const std::size_t n = frames_.size();
  const std::size_t chunks = chunks_of(n, kSphereChunk);
  const bool measure = measuring_;
  const bool track = contacts_ != nullptr;
  // Per chunk: sum |F| and spheres with pairs, kinetic energy, largest fluctuation displacement
  // since the contact rebuild (a max, so order-free), and a sum of the forces that is NaN or
  // infinite exactly when some force is.
  std::vector<std::array<double, 5>> partial(chunks, {0.0, 0.0, 0.0, 0.0, 0.0});
  Eigen::Matrix3d since = Eigen::Matrix3d::Identity();
  if (track) since = h_next * h_at_rebuild_.inverse();
  UpdateContext u;
  u.bonds = &bonds_;
  u.on_i = bond_on_i_.data();
  u.on_j = bond_on_j_.data();
  u.contact_loads = contact_loads_.data();
  u.contact_start = contact_start_.data();
  u.contact_adj = contact_adj_.data();
  u.has_pairs = &has_pairs_;
  u.inv_mass = inv_mass_.data();
  u.inv_inertia = inv_inertia_.data();
  u.mass = inertia_.mass.data();
  u.inertia = inertia_.inertia.data();
  u.v = v_.data();
  u.w = w_.data();
  u.frames = frames_.data();
  u.quaternion = quaternion_.data();
  u.x_at_rebuild = track ? x_at_rebuild_.data() : nullptr;
  u.F = F;
  u.since = since;
  u.spin = spin;
  u.alpha = alpha;
  u.keep = keep;
  u.gain = gain;
  u.dt = dt;
  u.measure = measure;
  static const UpdateFn update = pick_update();
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t k = 0; k < chunks; ++k) {
    update(u, k * kSphereChunk, std::min(n, (k + 1) * kSphereChunk), partial[k]);
  }
  double force_sum = 0.0, loaded = 0.0, kinetic = 0.0, drift = 0.0, check = 0.0;
  for (const auto& a : partial) {
    force_sum += a[0];
    loaded += a[1];
    kinetic += a[2];
    drift = std::max(drift, a[3]);
    check += a[4];
  }
  if (!std::isfinite(force_sum) || !std::isfinite(kinetic) || !std::isfinite(check)) {
    throw NumericalError("explicit step: a force or velocity is not finite (time step too large?)");
  }
  h_ = h_next;
  last_L_ = L;
  ++step_;
  time_ += dt;
  if (measure) {
    measurement_.kinetic_energy = kinetic;
    measurement_.unbalanced_force_ratio = measurement_.mean_pair_force > 0.0 && loaded > 0.0
                                              ? (force_sum / loaded) / measurement_.mean_pair_force
                                              : 0.0;
    measuring_ = false;
  }
  if (track) {
    // A pair can have closed by at most twice the largest fluctuation displacement plus the
    // affine change of its branch, |since - I| (2 r_max + skin); rebuild before it can close more
    // than the skin.
    const double reach = 2.0 * contacts_->max_radius() + contacts_->skin();
    const double affine = (since - Eigen::Matrix3d::Identity()).norm() * reach;
    if (2.0 * drift + affine > contacts_->skin()) {
      rebuild_contacts();
      build_adjacency();
      // New candidates add stiffness: keep the step below the bound (10 % margin).
      const bool stiff = bonds_.size() > 0 || contacts_->size() > 0;
      const CriticalTimeStep bound =
          stiff ? critical_time_step(stiffness_blocks(), inertia_, damping_.local)
                : CriticalTimeStep{0.0, INFINITY, INFINITY, 0};
      if (dt_ > bound.critical) {
        dt_ = 0.9 * bound.critical;
        ++time_step_reductions_;
      }
    }
  }
}

}  // namespace dem
