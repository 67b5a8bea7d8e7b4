// Matrix-free bond operator, Eisenstat-SSOR per rank, behind PETSc's MATSHELL and PCSHELL.
// SPDX-License-Identifier: MIT
#include "distributed/petsc_shell_operator.hpp"

#include <algorithm>
#include <cstring>

#include "core/statics/block_inverse.hpp"
#include "core/types.hpp"
#include "distributed/petsc_session.hpp"

namespace dem {
namespace {

constexpr int kDofs = 6;

Matrix6d unpack(const double* packed) {
  Matrix6d M;
  for (int r = 0; r < kDofs; ++r)
    for (int c = 0; c < kDofs; ++c) M(r, c) = packed[detail::packed_index(r, c)];
  return M;
}

// out = M in over `spheres` spheres for their packed symmetric blocks M and R cases (entry
// (sphere i, d, r) at (6 i + d) R + r; unrolled, so the packed indices fold).
template <int R>
void block_multiply(const std::vector<std::uint32_t>& spheres, const double* blocks,
                    const double* in, double* out) {
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const double* M = blocks + detail::kBlockStride * std::size_t{spheres[i]};
    const double* x = in + 6 * R * i;
    double* y = out + 6 * R * i;
#pragma GCC unroll 6
    for (int d = 0; d < kDofs; ++d)
#pragma GCC unroll 6
      for (int r = 0; r < R; ++r) {
        double sum = 0.0;
#pragma GCC unroll 6
        for (int c = 0; c < kDofs; ++c) sum += M[detail::packed_index(d, c)] * x[c * R + r];
        y[d * R + r] = sum;
      }
  }
}

}  // namespace

PetscShellOperator::Kernels PetscShellOperator::kernels_for(int cases) {
  if (cases == 3) {
    const detail::SweepKernels<3>& k = detail::sweep_kernels<3>();
    return {k.apply, k.forward, k.backward};
  }
  const detail::SweepKernels<6>& k = detail::sweep_kernels<6>();
  return {k.apply, k.forward, k.backward};
}

PetscShellOperator::PetscShellOperator(const detail::OperatorLayout& layout, const Decomposition& d,
                                       int rank, double relaxation, int cases)
    : layout_(layout),
      cases_(cases),
      row_(kDofs * cases),
      kernel_(kernels_for(cases)),
      omega_(relaxation) {
  const std::size_t spheres = layout.spheres;
  distributed_ = d.first.size() > 2;
  for (std::size_t s = 0; s < spheres; ++s)
    if (d.owner[s] == rank) own_.push_back(std::uint32_t(s));
  for (int c = 0; c < 8; ++c)
    for (std::uint32_t t = layout.colour_first[c]; t < layout.colour_first[c + 1]; ++t) {
      const std::uint32_t begin = layout.tile_first[t], end = layout.tile_first[t + 1];
      if (begin == end || d.owner[begin] != rank) continue;
      tiles_[c].push_back(t);
      bool face = false;
      for (std::uint32_t k = layout.first[begin]; k < layout.first[end]; ++k) {
        const std::uint32_t o = layout.half[k].other;
        if (d.owner[o] != rank) {
          ghost_.push_back(o);
          face = true;
        }
      }
      if (face) face_tiles_.push_back(t);
    }
  std::sort(ghost_.begin(), ghost_.end());
  ghost_.erase(std::unique(ghost_.begin(), ghost_.end()), ghost_.end());

  // omega D^-1 for the SSOR sweeps; the block-Jacobi fallback if any block is not definite.
  inverse_.resize(detail::kBlockStride * spheres);
  int singular = 0;
#pragma omp parallel for schedule(static) reduction(+ : singular)
  for (std::size_t i = 0; i < own_.size(); ++i) {
    const std::size_t s = own_[i];
    if (!detail::invert_definite_block(&layout.block[detail::kBlockStride * s], relaxation,
                                       &inverse_[detail::kBlockStride * s]))
      ++singular;
  }
  int any_singular = 0;
  MPI_Allreduce(&singular, &any_singular, 1, MPI_INT, MPI_SUM, PETSC_COMM_WORLD);
  ssor_ = any_singular == 0;
  if (!ssor_) {
    for (std::uint32_t s : own_) {
      const Matrix6d pseudo = invert_semidefinite(unpack(&layout.block[detail::kBlockStride * s]));
      for (int r = 0; r < kDofs; ++r)
        for (int c = r; c < kDofs; ++c)
          inverse_[detail::kBlockStride * s + detail::packed_index(r, c)] = pseudo(r, c);
    }
  }
  for (Buffer<double>* v : {&in_, &out_, &forward_, &backward_, &ghosts_})
    v->assign(row_ * spheres, 0.0);
  residual_.assign(row_ * own_.size(), 0.0);
  curvature_.assign(cases_, 0.0);
  descent_.assign(cases_, 0.0);

  matrix_ = create_shell(multiply);
  if (ssor_) transformed_ = create_shell(multiply_transformed);
  petsc_check(MatCreateVecs(matrix_, &owned_, nullptr), "MatCreateVecs");
  std::vector<PetscInt> blocks(ghost_.size());
  for (std::size_t g = 0; g < ghost_.size(); ++g) blocks[g] = d.global[ghost_[g]];
  IS from;
  petsc_check(ISCreateBlock(PETSC_COMM_SELF, row_, PetscInt(blocks.size()), blocks.data(),
                            PETSC_COPY_VALUES, &from),
              "ISCreateBlock");
  petsc_check(VecCreateSeq(PETSC_COMM_SELF, row_ * PetscInt(ghost_.size()), &ghost_values_),
              "VecCreateSeq");
  petsc_check(VecScatterCreate(owned_, from, ghost_values_, nullptr, &to_ghosts_),
              "VecScatterCreate");
  ISDestroy(&from);
}

PetscShellOperator::~PetscShellOperator() {
  VecScatterDestroy(&to_ghosts_);
  VecDestroy(&ghost_values_);
  VecDestroy(&owned_);
  MatDestroy(&transformed_);
  MatDestroy(&matrix_);
}

Mat PetscShellOperator::create_shell(PetscErrorCode (*product)(Mat, Vec, Vec)) {
  const PetscInt rows = row_ * PetscInt(own_.size());
  Mat shell;
  petsc_check(
      MatCreateShell(PETSC_COMM_WORLD, rows, rows, PETSC_DETERMINE, PETSC_DETERMINE, this, &shell),
      "MatCreateShell");
  petsc_check(MatShellSetOperation(shell, MATOP_MULT, (void (*)(void))product),
              "MatShellSetOperation");
  petsc_check(MatSetOption(shell, MAT_SYMMETRIC, PETSC_TRUE), "MatSetOption");
  return shell;
}

void PetscShellOperator::use_as_preconditioner(PC pc) {
  petsc_check(PCSetType(pc, PCSHELL), "PCSetType(shell)");
  petsc_check(PCShellSetContext(pc, this), "PCShellSetContext");
  petsc_check(PCShellSetApply(pc, precondition), "PCShellSetApply");
  petsc_check(PCShellSetName(pc, ssor_ ? "SSOR per rank (Eisenstat)" : "block Jacobi"),
              "PCShellSetName");
}

// The rank's rows are its spheres in operator order (Decomposition), 6 entries each.
void PetscShellOperator::scatter_in(const double* local, double* full) const {
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < own_.size(); ++i)
    std::memcpy(full + row_ * std::size_t{own_[i]}, local + row_ * i, row_ * sizeof(double));
}

void PetscShellOperator::gather_out(const double* full, double* local) const {
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < own_.size(); ++i)
    std::memcpy(local + row_ * i, full + row_ * std::size_t{own_[i]}, row_ * sizeof(double));
}

PetscErrorCode PetscShellOperator::exchange_ghosts(Vec owned, double* ghost_full) {
  PetscFunctionBeginUser;
  PetscCall(VecScatterBegin(to_ghosts_, owned, ghost_values_, INSERT_VALUES, SCATTER_FORWARD));
  PetscCall(VecScatterEnd(to_ghosts_, owned, ghost_values_, INSERT_VALUES, SCATTER_FORWARD));
  const double* values = nullptr;
  PetscCall(VecGetArrayRead(ghost_values_, &values));
  for (std::size_t g = 0; g < ghost_.size(); ++g)
    std::memcpy(ghost_full + row_ * std::size_t{ghost_[g]}, values + row_ * g,
                row_ * sizeof(double));
  PetscCall(VecRestoreArrayRead(ghost_values_, &values));
  PetscFunctionReturn(0);
}

// Per case in.out and in.residual_, summed in row order on each rank, then over the ranks:
// deterministic.
PetscErrorCode PetscShellOperator::record_curvature(Vec in, Vec out, Mat matrix) {
  PetscFunctionBeginUser;
  const double *a = nullptr, *b = nullptr;
  PetscCall(VecGetArrayRead(in, &a));
  PetscCall(VecGetArrayRead(out, &b));
  std::vector<double> local(2 * cases_, 0.0);
  for (std::size_t k = 0; k < kDofs * own_.size(); ++k)
    for (int r = 0; r < cases_; ++r) {
      local[r] += a[k * cases_ + r] * b[k * cases_ + r];
      local[cases_ + r] += a[k * cases_ + r] * residual_[k * cases_ + r];
    }
  PetscCall(VecRestoreArrayRead(out, &b));
  PetscCall(VecRestoreArrayRead(in, &a));
  std::vector<double> total(2 * cases_);
  PetscCallMPI(MPI_Allreduce(local.data(), total.data(), 2 * cases_, MPI_DOUBLE, MPI_SUM,
                             PetscObjectComm(PetscObject(matrix))));
  std::copy(total.begin(), total.begin() + cases_, curvature_.begin());
  std::copy(total.begin() + cases_, total.end(), descent_.begin());
  PetscFunctionReturn(0);
}

// Tiles of one colour are never adjacent, so they may run in parallel (OperatorLayout).
template <typename Visit>
void PetscShellOperator::for_own_tiles(int colour, Visit visit) const {
  const std::vector<std::uint32_t>& tiles = tiles_[colour];
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t i = 0; i < tiles.size(); ++i)
    visit(layout_.tile_first[tiles[i]], layout_.tile_first[tiles[i] + 1]);
}

void PetscShellOperator::forward_sweep(const detail::ForwardArgs& args) const {
  for (int c = 0; c < 8; ++c)
    for_own_tiles(
        c, [&](std::size_t begin, std::size_t end) { kernel_.forward(layout_, begin, end, args); });
}

void PetscShellOperator::backward_sweep(const detail::BackwardArgs& args) const {
  for (int c = 7; c >= 0; --c)
    for_own_tiles(c, [&](std::size_t begin, std::size_t end) {
      kernel_.backward(layout_, begin, end, args);
    });
}

PetscErrorCode PetscShellOperator::multiply(Mat matrix, Vec in, Vec out) {
  PetscFunctionBeginUser;
  PetscShellOperator* self = nullptr;
  PetscCall(MatShellGetContext(matrix, &self));
  const double* local = nullptr;
  PetscCall(VecGetArrayRead(in, &local));
  self->scatter_in(local, self->in_.data());
  PetscCall(VecRestoreArrayRead(in, &local));
  PetscCall(self->exchange_ghosts(in, self->in_.data()));
  for (int c = 0; c < 8; ++c)
    self->for_own_tiles(c, [&](std::size_t begin, std::size_t end) {
      self->kernel_.apply(self->layout_, begin, end, 1.0, false, self->in_.data(),
                          self->out_.data());
    });
  double* result = nullptr;
  PetscCall(VecGetArray(out, &result));
  self->gather_out(self->out_.data(), result);
  PetscCall(VecRestoreArray(out, &result));
  PetscCall(self->record_curvature(in, out, matrix));
  PetscFunctionReturn(0);
}

// Ah v = t + Lw^-1 (v - c D t + K_x t), t = U^-1 v.
PetscErrorCode PetscShellOperator::multiply_transformed(Mat matrix, Vec in, Vec out) {
  PetscFunctionBeginUser;
  PetscShellOperator* self = nullptr;
  PetscCall(MatShellGetContext(matrix, &self));
  const detail::OperatorLayout& layout = self->layout_;
  double* v = self->in_.data();
  double* t = self->backward_.data();
  const double* local = nullptr;
  PetscCall(VecGetArrayRead(in, &local));
  self->scatter_in(local, v);
  PetscCall(VecRestoreArrayRead(in, &local));
  detail::BackwardArgs backward;
  backward.inverse = self->inverse_.data();
  backward.v = v;
  backward.t = t;
  self->backward_sweep(backward);
  if (self->distributed_) {
    // v += K_x t at the sub-box faces: t's ghosts alone (own entries of ghosts_ stay 0).
    double* owned = nullptr;
    PetscCall(VecGetArray(self->owned_, &owned));
    self->gather_out(t, owned);
    PetscCall(VecRestoreArray(self->owned_, &owned));
    PetscCall(self->exchange_ghosts(self->owned_, self->ghosts_.data()));
    const std::vector<std::uint32_t>& faces = self->face_tiles_;
#pragma omp parallel for schedule(dynamic, 1)
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const std::size_t begin = layout.tile_first[faces[i]], end = layout.tile_first[faces[i] + 1];
      self->kernel_.apply(layout, begin, end, 0.0, false, self->ghosts_.data(), self->out_.data());
      for (std::size_t k = self->row_ * begin; k < self->row_ * end; ++k) v[k] += self->out_[k];
    }
  }
  detail::ForwardArgs forward;
  forward.inverse = self->inverse_.data();
  forward.c = (2.0 - self->omega_) / self->omega_;
  forward.v = v;
  forward.t = t;
  forward.y = self->forward_.data();
  forward.s = self->out_.data();  // t + y
  self->forward_sweep(forward);
  double* result = nullptr;
  PetscCall(VecGetArray(out, &result));
  self->gather_out(self->out_.data(), result);
  PetscCall(VecRestoreArray(out, &result));
  PetscCall(self->record_curvature(in, out, matrix));
  PetscFunctionReturn(0);
}

// in -> the full layout, one sweep, its result (`swept`) -> out.
template <typename Sweep>
void PetscShellOperator::sweep_between(Vec in, Vec out, const double* swept, Sweep sweep) {
  const double* local = nullptr;
  petsc_check(VecGetArrayRead(in, &local), "VecGetArrayRead");
  scatter_in(local, in_.data());
  petsc_check(VecRestoreArrayRead(in, &local), "VecRestoreArrayRead");
  sweep();
  double* result = nullptr;
  petsc_check(VecGetArray(out, &result), "VecGetArray");
  gather_out(swept, result);
  petsc_check(VecRestoreArray(out, &result), "VecRestoreArray");
}

void PetscShellOperator::to_transformed(Vec b, Vec bh) {
  sweep_between(b, bh, forward_.data(), [this] {
    detail::ForwardArgs forward;
    forward.inverse = inverse_.data();
    forward.v = in_.data();
    forward.y = forward_.data();
    forward_sweep(forward);
  });
}

void PetscShellOperator::from_transformed(Vec xh, Vec q) {
  sweep_between(xh, q, backward_.data(), [this] {
    detail::BackwardArgs backward;
    backward.inverse = inverse_.data();
    backward.v = in_.data();
    backward.t = backward_.data();
    backward_sweep(backward);
  });
}

// With SSOR z = D r (the transformed system's block preconditioner), else z = D^+ r. Keeps r
// for the per-case descent of the next product.
PetscErrorCode PetscShellOperator::precondition(PC pc, Vec in, Vec out) {
  PetscFunctionBeginUser;
  PetscShellOperator* self = nullptr;
  PetscCall(PCShellGetContext(pc, &self));
  const double* residual = nullptr;
  PetscCall(VecGetArrayRead(in, &residual));
  std::copy(residual, residual + self->residual_.size(), self->residual_.begin());
  double* result = nullptr;
  PetscCall(VecGetArray(out, &result));
  const double* blocks = self->ssor_ ? self->layout_.block.data() : self->inverse_.data();
  if (self->cases_ == 3) {
    block_multiply<3>(self->own_, blocks, residual, result);
  } else {
    block_multiply<6>(self->own_, blocks, residual, result);
  }
  PetscCall(VecRestoreArray(out, &result));
  PetscCall(VecRestoreArrayRead(in, &residual));
  PetscFunctionReturn(0);
}

}  // namespace dem
