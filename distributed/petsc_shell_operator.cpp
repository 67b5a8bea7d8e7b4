// Matrix-free bond operator and rank-local SSOR behind PETSc's MATSHELL and PCSHELL.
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

}  // namespace

PetscShellOperator::PetscShellOperator(const detail::OperatorLayout& layout, const Decomposition& d,
                                       int rank, double relaxation)
    : layout_(layout), kernel_(detail::sweep_kernels<1>()) {
  const std::size_t spheres = layout.spheres;
  for (std::size_t s = 0; s < spheres; ++s)
    if (d.owner[s] == rank) own_.push_back(std::uint32_t(s));
  for (int c = 0; c < 8; ++c)
    for (std::uint32_t t = layout.colour_first[c]; t < layout.colour_first[c + 1]; ++t)
      if (layout.tile_first[t] < layout.tile_first[t + 1] &&
          d.owner[layout.tile_first[t]] == rank)
        tiles_[c].push_back(t);
  for (std::uint32_t s : own_)
    for (std::uint32_t k = layout.first[s]; k < layout.first[s + 1]; ++k)
      if (d.owner[layout.half[k].other] != rank) ghost_.push_back(layout.half[k].other);
  std::sort(ghost_.begin(), ghost_.end());
  ghost_.erase(std::unique(ghost_.begin(), ghost_.end()), ghost_.end());

  // omega D^-1 for the SSOR sweeps; the block-Jacobi fallback if any own block is not definite.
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
  for (Buffer<double>* v : {&in_, &out_, &forward_, &scaled_, &backward_})
    v->assign(kDofs * spheres, 0.0);

  const PetscInt rows = PetscInt(own_.size());
  petsc_check(MatCreateShell(PETSC_COMM_WORLD, kDofs * rows, kDofs * rows, PETSC_DETERMINE,
                             PETSC_DETERMINE, this, &matrix_),
              "MatCreateShell");
  petsc_check(MatShellSetOperation(matrix_, MATOP_MULT, (void (*)(void))multiply),
              "MatShellSetOperation");
  petsc_check(MatSetOption(matrix_, MAT_SYMMETRIC, PETSC_TRUE), "MatSetOption");
  Vec any;
  petsc_check(MatCreateVecs(matrix_, &any, nullptr), "MatCreateVecs");
  std::vector<PetscInt> blocks(ghost_.size());
  for (std::size_t g = 0; g < ghost_.size(); ++g) blocks[g] = d.global[ghost_[g]];
  IS from;
  petsc_check(ISCreateBlock(PETSC_COMM_SELF, kDofs, PetscInt(blocks.size()), blocks.data(),
                            PETSC_COPY_VALUES, &from),
              "ISCreateBlock");
  petsc_check(VecCreateSeq(PETSC_COMM_SELF, kDofs * PetscInt(ghost_.size()), &ghost_values_),
              "VecCreateSeq");
  petsc_check(VecScatterCreate(any, from, ghost_values_, nullptr, &to_ghosts_),
              "VecScatterCreate");
  ISDestroy(&from);
  VecDestroy(&any);
}

PetscShellOperator::~PetscShellOperator() {
  VecScatterDestroy(&to_ghosts_);
  VecDestroy(&ghost_values_);
  MatDestroy(&matrix_);
}

void PetscShellOperator::use_as_preconditioner(PC pc) {
  petsc_check(PCSetType(pc, PCSHELL), "PCSetType(shell)");
  petsc_check(PCShellSetContext(pc, this), "PCShellSetContext");
  petsc_check(PCShellSetApply(pc, precondition), "PCShellSetApply");
  petsc_check(PCShellSetName(pc, ssor_ ? "rank-local SSOR" : "block Jacobi"), "PCShellSetName");
}

// The rank's rows are its spheres in operator order (Decomposition), 6 entries each.
void PetscShellOperator::scatter_in(const double* local, double* full) const {
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < own_.size(); ++i)
    std::memcpy(full + kDofs * std::size_t{own_[i]}, local + kDofs * i, kDofs * sizeof(double));
}

void PetscShellOperator::gather_out(const double* full, double* local) const {
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < own_.size(); ++i)
    std::memcpy(local + kDofs * i, full + kDofs * std::size_t{own_[i]}, kDofs * sizeof(double));
}

// Tiles of one colour are never adjacent, so they may run in parallel (OperatorLayout).
template <typename Visit>
void PetscShellOperator::for_own_tiles(int colour, Visit visit) const {
  const std::vector<std::uint32_t>& tiles = tiles_[colour];
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t i = 0; i < tiles.size(); ++i)
    visit(layout_.tile_first[tiles[i]], layout_.tile_first[tiles[i] + 1]);
}

PetscErrorCode PetscShellOperator::multiply(Mat matrix, Vec in, Vec out) {
  PetscFunctionBeginUser;
  PetscShellOperator* self = nullptr;
  PetscCall(MatShellGetContext(matrix, &self));
  PetscCall(VecScatterBegin(self->to_ghosts_, in, self->ghost_values_, INSERT_VALUES,
                            SCATTER_FORWARD));
  const double* local = nullptr;
  PetscCall(VecGetArrayRead(in, &local));
  self->scatter_in(local, self->in_.data());
  PetscCall(VecRestoreArrayRead(in, &local));
  PetscCall(VecScatterEnd(self->to_ghosts_, in, self->ghost_values_, INSERT_VALUES,
                          SCATTER_FORWARD));
  const double* ghosts = nullptr;
  PetscCall(VecGetArrayRead(self->ghost_values_, &ghosts));
  for (std::size_t g = 0; g < self->ghost_.size(); ++g)
    std::memcpy(&self->in_[kDofs * std::size_t{self->ghost_[g]}], ghosts + kDofs * g,
                kDofs * sizeof(double));
  PetscCall(VecRestoreArrayRead(self->ghost_values_, &ghosts));
  for (int c = 0; c < 8; ++c)
    self->for_own_tiles(c, [&](std::size_t begin, std::size_t end) {
      self->kernel_.apply(self->layout_, begin, end, 1.0, false, self->in_.data(),
                          self->out_.data());
    });
  double* result = nullptr;
  PetscCall(VecGetArray(out, &result));
  self->gather_out(self->out_.data(), result);
  PetscCall(VecRestoreArray(out, &result));
  // in.K in, summed in row order on each rank, then over the ranks: deterministic.
  double local_curvature = 0.0;
  for (std::uint32_t s : self->own_)
    for (int a = 0; a < kDofs; ++a)
      local_curvature += self->in_[kDofs * std::size_t{s} + a] * self->out_[kDofs * std::size_t{s} + a];
  PetscCallMPI(MPI_Allreduce(&local_curvature, &self->curvature_, 1, MPI_DOUBLE, MPI_SUM,
                             PetscObjectComm(PetscObject(matrix))));
  PetscFunctionReturn(0);
}

// SSOR: z = U^-1 D Lw^-1 r with Lw = D / omega + L and U = Lw^T over the own spheres: the
// threaded preconditioner up to a constant factor (2 - omega) / omega^2, to which CG is blind.
PetscErrorCode PetscShellOperator::precondition(PC pc, Vec in, Vec out) {
  PetscFunctionBeginUser;
  PetscShellOperator* self = nullptr;
  PetscCall(PCShellGetContext(pc, &self));
  const double* residual = nullptr;
  PetscCall(VecGetArrayRead(in, &residual));
  double* result = nullptr;
  PetscCall(VecGetArray(out, &result));
  if (self->ssor_) {
    self->scatter_in(residual, self->in_.data());
    detail::ForwardArgs forward;
    forward.inverse = self->inverse_.data();
    forward.v = self->in_.data();
    forward.y = self->forward_.data();
    for (int c = 0; c < 8; ++c)
      self->for_own_tiles(c, [&](std::size_t begin, std::size_t end) {
        self->kernel_.forward(self->layout_, begin, end, forward);
      });
    const double no_old_direction = 0.0;
    detail::BackwardArgs backward;
    backward.inverse = self->inverse_.data();
    backward.r = self->forward_.data();
    backward.beta = &no_old_direction;
    backward.v = self->scaled_.data();
    backward.t = self->backward_.data();
    for (int c = 7; c >= 0; --c)
      self->for_own_tiles(c, [&](std::size_t begin, std::size_t end) {
        self->kernel_.backward(self->layout_, begin, end, backward);
      });
    self->gather_out(self->backward_.data(), result);
  } else {
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < self->own_.size(); ++i) {
      const double* M = &self->inverse_[detail::kBlockStride * std::size_t{self->own_[i]}];
      for (int r = 0; r < kDofs; ++r) {
        double sum = 0.0;
        for (int c = 0; c < kDofs; ++c)
          sum += M[detail::packed_index(r, c)] * residual[kDofs * i + c];
        result[kDofs * i + r] = sum;
      }
    }
  }
  PetscCall(VecRestoreArray(out, &result));
  PetscCall(VecRestoreArrayRead(in, &residual));
  PetscFunctionReturn(0);
}

}  // namespace dem
