// PETSc static solve: tile-block decomposition, row-local assembly + AMG or matrix-free + SSOR,
// CG, energy C.
// SPDX-License-Identifier: MIT
#include "distributed/petsc_static_solver.hpp"

#include <petscksp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include "core/elasticity/voigt.hpp"
#include "core/error.hpp"
#include "core/statics/solver_kernels.hpp"
#include "distributed/petsc_decomposition.hpp"
#include "distributed/petsc_energy_stop.hpp"
#include "distributed/petsc_session.hpp"
#include "distributed/petsc_shell_operator.hpp"

namespace dem {
namespace {

PetscMethod chosen = PetscMethod::gamg;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The owned block rows: the diagonal block and one coupling block per half-bond (several bonds
// to images of one far end add up). Preallocation counts distinct far ends per row.
Mat assemble(const detail::OperatorLayout& layout, const Decomposition& d, int rank) {
  const PetscInt rows = d.first[rank + 1] - d.first[rank];
  std::vector<PetscInt> diagonal_nz(rows, 1), off_nz(rows, 0);
  for (std::size_t s = 0; s < layout.spheres; ++s) {
    if (d.owner[s] != rank) continue;
    const PetscInt row = d.global[s] - d.first[rank];
    for (std::uint32_t k = layout.first[s]; k < layout.first[s + 1]; ++k) {
      const std::uint32_t o = layout.half[k].other;
      if (k > layout.first[s] && layout.half[k - 1].other == o) continue;  // sorted by far end
      ++(d.owner[o] == rank ? diagonal_nz : off_nz)[row];
    }
  }
  Mat K;
  petsc_check(MatCreate(PETSC_COMM_WORLD, &K), "MatCreate");
  petsc_check(MatSetSizes(K, 6 * rows, 6 * rows, PETSC_DETERMINE, PETSC_DETERMINE), "MatSetSizes");
  // AIJ with block size 6 (the 6 rows of a sphere share their column pattern, "inodes"): PETSc
  // 3.18's GAMG cannot build its graph from a MATMPIBAIJ ("No method creategraph"), and hypre
  // converts from AIJ.
  petsc_check(MatSetType(K, MATAIJ), "MatSetType");
  petsc_check(MatSetBlockSize(K, 6), "MatSetBlockSize");
  petsc_check(MatXAIJSetPreallocation(K, 6, diagonal_nz.data(), off_nz.data(), nullptr, nullptr),
              "MatXAIJSetPreallocation");
  petsc_check(MatSetOption(K, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE), "MatSetOption");
  double block[36];
  for (std::size_t s = 0; s < layout.spheres; ++s) {
    if (d.owner[s] != rank) continue;
    const PetscInt row = d.global[s];
    const double* packed = &layout.block[detail::kBlockStride * s];
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) block[6 * r + c] = packed[detail::packed_index(r, c)];
    petsc_check(MatSetValuesBlocked(K, 1, &row, 1, &row, block, ADD_VALUES), "MatSetValuesBlocked");
    for (std::uint32_t k = layout.first[s]; k < layout.first[s + 1]; ++k) {
      detail::coupling_block(layout.half[k], block);
      const PetscInt column = d.global[layout.half[k].other];
      petsc_check(MatSetValuesBlocked(K, 1, &row, 1, &column, block, ADD_VALUES),
                  "MatSetValuesBlocked");
    }
  }
  petsc_check(MatAssemblyBegin(K, MAT_FINAL_ASSEMBLY), "MatAssemblyBegin");
  petsc_check(MatAssemblyEnd(K, MAT_FINAL_ASSEMBLY), "MatAssemblyEnd");
  return K;
}

// Spheres of each spanning component over all ranks (counts: exact in any order).
std::vector<double> component_sizes(const BondOperator& op, const Decomposition& d, int rank) {
  std::vector<double> own(op.component_count(), 0.0), all(own.size());
  for (std::size_t s = 0; s < op.sphere_count(); ++s)
    if (d.owner[s] == rank) own[op.component_of(s)] += 1.0;
  MPI_Allreduce(own.data(), all.data(), int(own.size()), MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  return all;
}

// Orthonormal translations of each spanning component: the null space of K.
MatNullSpace translations(const BondOperator& op, const Decomposition& d, int rank, Mat K) {
  const int components = op.component_count();
  const std::vector<double> members = component_sizes(op, d, rank);
  std::vector<Vec> basis(3 * components);
  for (int c = 0; c < components; ++c)
    for (int a = 0; a < 3; ++a) {
      Vec& v = basis[3 * c + a];
      petsc_check(MatCreateVecs(K, &v, nullptr), "MatCreateVecs");
      petsc_check(VecSet(v, 0.0), "VecSet");
      double* rows = nullptr;
      petsc_check(VecGetArray(v, &rows), "VecGetArray");
      const double value = 1.0 / std::sqrt(members[c]);
      for (std::size_t s = 0; s < op.sphere_count(); ++s)
        if (d.owner[s] == rank && op.component_of(s) == c)
          rows[6 * (d.global[s] - d.first[rank]) + a] = value;
      petsc_check(VecRestoreArray(v, &rows), "VecRestoreArray");
    }
  MatNullSpace space;
  petsc_check(MatNullSpaceCreate(PETSC_COMM_WORLD, PETSC_FALSE, PetscInt(basis.size()),
                                 basis.data(), &space),
              "MatNullSpaceCreate");
  for (Vec& v : basis) VecDestroy(&v);
  return space;
}

// Removes from q (m cases side by side) the mean translation of each spanning component, per
// case, as the threaded solver does for its fields (sums per rank in row order, one reduction).
void remove_translations(const BondOperator& op, const Decomposition& d, int rank, int m, Vec q) {
  const int components = op.component_count();
  const std::vector<double> members = component_sizes(op, d, rank);
  std::vector<double> sums(3 * components * m, 0.0), mean(sums.size());
  double* rows = nullptr;
  petsc_check(VecGetArray(q, &rows), "VecGetArray");
  for (std::size_t s = 0; s < op.sphere_count(); ++s)
    if (d.owner[s] == rank)
      for (int a = 0; a < 3; ++a)
        for (int j = 0; j < m; ++j)
          sums[(3 * op.component_of(s) + a) * m + j] +=
              rows[(6 * (d.global[s] - d.first[rank]) + a) * m + j];
  MPI_Allreduce(sums.data(), mean.data(), int(sums.size()), MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  for (std::size_t k = 0; k < mean.size(); ++k) mean[k] /= members[k / (3 * m)];
  for (std::size_t s = 0; s < op.sphere_count(); ++s)
    if (d.owner[s] == rank)
      for (int a = 0; a < 3; ++a)
        for (int j = 0; j < m; ++j)
          rows[(6 * (d.global[s] - d.first[rank]) + a) * m + j] -=
              mean[(3 * op.component_of(s) + a) * m + j];
  petsc_check(VecRestoreArray(q, &rows), "VecRestoreArray");
}

// Near-null space of the AMG: the constant vector of each dof (translations, uniform rotations).
MatNullSpace dof_constants(Mat K) {
  Vec v;
  petsc_check(MatCreateVecs(K, &v, nullptr), "MatCreateVecs");
  PetscInt lo = 0, hi = 0;
  petsc_check(VecGetOwnershipRange(v, &lo, &hi), "VecGetOwnershipRange");
  std::vector<Vec> basis(6);
  for (int a = 0; a < 6; ++a) {
    petsc_check(VecDuplicate(v, &basis[a]), "VecDuplicate");
    petsc_check(VecSet(basis[a], 0.0), "VecSet");
    for (PetscInt i = lo + a; i < hi; i += 6)
      petsc_check(VecSetValue(basis[a], i, 1.0, INSERT_VALUES), "VecSetValue");
    petsc_check(VecAssemblyBegin(basis[a]), "VecAssemblyBegin");
    petsc_check(VecAssemblyEnd(basis[a]), "VecAssemblyEnd");
    petsc_check(VecNormalize(basis[a], nullptr), "VecNormalize");
  }
  MatNullSpace space;
  petsc_check(MatNullSpaceCreate(PETSC_COMM_WORLD, PETSC_FALSE, 6, basis.data(), &space),
              "MatNullSpaceCreate");
  for (Vec& b : basis) VecDestroy(&b);
  VecDestroy(&v);
  return space;
}

// The AMG of an assembled matrix.
void configure_amg(KSP ksp) {
  PC pc;
  petsc_check(KSPGetPC(ksp, &pc), "KSPGetPC");
  if (chosen == PetscMethod::hypre) {
    petsc_check(PCSetType(pc, PCHYPRE), "PCSetType(hypre)");
    petsc_check(PCHYPRESetType(pc, "boomeramg"), "PCHYPRESetType");
    // Nodal coarsening over the 6 dofs of a sphere (the option has no C setter in 3.18). With
    // hypre's other defaults the operator complexity was 7.3 at 20k and a 200k solve took 10 GB
    // and 300 s; the aggressive coarsening below gives complexity 2.3, 4.4 GB and 131 s, with
    // flat iteration counts. A value the user gives (PETSC_OPTIONS, -options_file) wins.
    const std::pair<const char*, const char*> defaults[] = {
        {"-pc_hypre_boomeramg_nodal_coarsen", "1"},
        {"-pc_hypre_boomeramg_strong_threshold", "0.5"},
        {"-pc_hypre_boomeramg_agg_nl", "1"},
        {"-pc_hypre_boomeramg_P_max", "4"},
        {"-pc_hypre_boomeramg_interp_type", "ext+i"}};
    for (const auto& [name, value] : defaults) {
      PetscBool set = PETSC_FALSE;
      petsc_check(PetscOptionsHasName(nullptr, nullptr, name, &set), "PetscOptionsHasName");
      if (!set) petsc_check(PetscOptionsSetValue(nullptr, name, value), "PetscOptionsSetValue");
    }
  } else {
    petsc_check(PCSetType(pc, PCGAMG), "PCSetType(gamg)");
  }
}

const char* method_name(const PetscShellOperator* shell) {
  if (shell)
    return shell->uses_ssor() ? "matrix-free CG + SSOR per rank (Eisenstat)"
                              : "matrix-free CG + block Jacobi";
  return chosen == PetscMethod::hypre ? "CG + BoomerAMG" : "CG + GAMG";
}

long peak_kilobytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

}  // namespace

void set_petsc_method(PetscMethod method) { chosen = method; }

StaticSolution solve_static_petsc(const BondOperator& op, const StaticSolverOptions& options) {
  int ranks = 1;
  MPI_Comm_size(PETSC_COMM_WORLD, &ranks);
  const auto start = std::chrono::steady_clock::now();
  const Decomposition d = decompose(op.layout(), ranks);
  const PetscOperatorPart part{op, d, op.affine_stiffness(), detail::stop_persistence(op.layout()),
                               true, seconds_since(start)};
  return solve_static_petsc_part(part, options);
}

StaticSolution solve_static_petsc_part(const PetscOperatorPart& part,
                                       const StaticSolverOptions& options) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &ranks);
  const int R = options.cases == LoadCases::all ? 6 : 3;
  const BondOperator& op = part.op;
  const std::size_t spheres = op.sphere_count();
  const detail::OperatorLayout& layout = op.layout();
  const Decomposition& d = part.decomposition;

  auto start = std::chrono::steady_clock::now();
  const PetscInt own = d.first[rank + 1] - d.first[rank];
  // Vectors hold m cases side by side (matrix-free: all R, solved together; assembled: one).
  std::unique_ptr<PetscShellOperator> shell;
  Mat K = nullptr;
  MatNullSpace near_null = nullptr;
  if (chosen == PetscMethod::shell) {
    shell = std::make_unique<PetscShellOperator>(layout, d, rank, options.relaxation, R);
    K = shell->matrix();
  } else {
    K = assemble(layout, d, rank);
    near_null = dof_constants(K);
    petsc_check(MatSetNearNullSpace(K, near_null), "MatSetNearNullSpace");
  }
  const int m = shell ? R : 1, solves = R / m;
  // The AMG's CG projects out the translations; the matrix-free CG needs no projection (the
  // loads are orthogonal to them, as in the threaded solver), and they are removed after it.
  MatNullSpace null_space = nullptr;
  if (!shell) {
    null_space = translations(op, d, rank, K);
    petsc_check(MatSetNullSpace(K, null_space), "MatSetNullSpace");
  }
  // The loads of the threaded solver (every rank forms them for its replicated operator).
  Eigen::Matrix3d strains[6];
  for (int r = 0; r < R; ++r) strains[r] = voigt_unit_strain(r);
  std::vector<double> load(spheres * 6 * R);
  if (R == 6) {
    op.apply_macro<6>(strains, load.data());
  } else {
    op.apply_macro<3>(strains, load.data());
  }
  const Matrix6d& affine = part.affine;
  const double seconds_assembly = part.seconds_decomposition + seconds_since(start);

  start = std::chrono::steady_clock::now();
  KSP ksp;
  petsc_check(KSPCreate(PETSC_COMM_WORLD, &ksp), "KSPCreate");
  // Matrix-free with SSOR, CG runs on the transformed system of Eisenstat's trick.
  const bool transformed = shell && shell->uses_ssor();
  Mat A = transformed ? shell->transformed() : K;
  petsc_check(KSPSetOperators(ksp, A, A), "KSPSetOperators");
  petsc_check(KSPSetType(ksp, KSPCG), "KSPSetType");
  petsc_check(KSPSetNormType(ksp, KSP_NORM_UNPRECONDITIONED), "KSPSetNormType");
  const double rtol = std::sqrt(options.tolerance) / 30.0;
  petsc_check(KSPSetTolerances(ksp, rtol, 0.0, PETSC_DEFAULT, options.max_iterations),
              "KSPSetTolerances");
  EnergyStop energy_stop;
  if (shell) {
    PC pc;
    petsc_check(KSPGetPC(ksp, &pc), "KSPGetPC");
    shell->use_as_preconditioner(pc);
    energy_stop.tolerance = options.tolerance;
    energy_stop.volume = op.volume();
    energy_stop.persistence = part.persistence;
    energy_stop.curvature = &shell->curvature();
    energy_stop.descent = &shell->descent();
    energy_stop.attach(ksp);
  } else {
    configure_amg(ksp);
  }
  petsc_check(KSPSetFromOptions(ksp), "KSPSetFromOptions");  // PETSC_OPTIONS may override
  petsc_check(KSPSetUp(ksp), "KSPSetUp");
  const double seconds_setup = seconds_since(start);

  start = std::chrono::steady_clock::now();
  // Vector v holds cases v m .. v m + m - 1; the own rows are the rank's spheres in operator
  // order (Decomposition), entry (row i, dof a, case j) at (6 i + a) m + j.
  std::vector<Vec> f(solves), q(solves), kq(solves);
  StaticSolution sol;
  sol.cases = R;
  sol.converged = true;
  std::vector<int> iterations(R);
  for (int v = 0; v < solves; ++v) {
    petsc_check(MatCreateVecs(K, &q[v], &f[v]), "MatCreateVecs");
    petsc_check(VecDuplicate(f[v], &kq[v]), "VecDuplicate");
    double* rows = nullptr;
    petsc_check(VecGetArray(f[v], &rows), "VecGetArray");
    for (std::size_t s = 0; s < spheres; ++s)
      if (d.owner[s] == rank)
        for (int a = 0; a < 6; ++a)
          for (int j = 0; j < m; ++j)
            rows[(6 * (d.global[s] - d.first[rank]) + a) * m + j] =
                load[(s * 6 + a) * R + v * m + j];
    petsc_check(VecRestoreArray(f[v], &rows), "VecRestoreArray");
    Vec minus_f;
    petsc_check(VecDuplicate(f[v], &minus_f), "VecDuplicate");
    petsc_check(VecAXPBY(minus_f, -1.0, 0.0, f[v]), "VecAXPBY");
    if (shell) {
      std::vector<double> affine_rr(R);
      for (int r = 0; r < R; ++r) affine_rr[r] = affine(r, r);
      energy_stop.reset(affine_rr);
    }
    if (transformed) {
      // bh = Lw^-1 b, CG on Ah xh = bh, q = U^-1 xh.
      Vec bh;
      petsc_check(VecDuplicate(f[v], &bh), "VecDuplicate");
      shell->to_transformed(minus_f, bh);
      petsc_check(KSPSolve(ksp, bh, minus_f), "KSPSolve");
      shell->from_transformed(minus_f, q[v]);
      VecDestroy(&bh);
    } else {
      petsc_check(KSPSolve(ksp, minus_f, q[v]), "KSPSolve");
    }
    if (shell) remove_translations(op, d, rank, m, q[v]);
    VecDestroy(&minus_f);
    PetscInt its = 0;
    KSPConvergedReason reason;
    petsc_check(KSPGetIterationNumber(ksp, &its), "KSPGetIterationNumber");
    petsc_check(KSPGetConvergedReason(ksp, &reason), "KSPGetConvergedReason");
    for (int j = 0; j < m; ++j) iterations[v * m + j] = int(its);
    sol.converged = sol.converged && reason > 0;
    petsc_check(MatMult(K, q[v], kq[v]), "MatMult");
  }
  const double seconds_solve = seconds_since(start);

  // C from the energy of the final state, as the threaded solver: A + (f.q + q.f + q.K q) / V,
  // from per-rank sums in row order and one reduction (deterministic); then |K q + f|^2, |f|^2.
  std::vector<const double*> fa(solves), qa(solves), kqa(solves);
  for (int v = 0; v < solves; ++v) {
    petsc_check(VecGetArrayRead(f[v], &fa[v]), "VecGetArrayRead");
    petsc_check(VecGetArrayRead(q[v], &qa[v]), "VecGetArrayRead");
    petsc_check(VecGetArrayRead(kq[v], &kqa[v]), "VecGetArrayRead");
  }
  auto entry = [&](const std::vector<const double*>& x, int r, std::size_t k) {
    return x[r / m][k * m + r % m];
  };
  std::vector<double> sums(2 * R * R + 2 * R, 0.0), total(sums.size());
  for (std::size_t k = 0; k < std::size_t(6 * own); ++k)
    for (int r = 0; r < R; ++r) {
      for (int l = 0; l < R; ++l) {
        sums[r * R + l] += entry(fa, r, k) * entry(qa, l, k);
        sums[R * R + r * R + l] += entry(qa, r, k) * entry(kqa, l, k);
      }
      const double residual = entry(kqa, r, k) + entry(fa, r, k);
      sums[2 * R * R + r] += residual * residual;
      sums[2 * R * R + R + r] += entry(fa, r, k) * entry(fa, r, k);
    }
  for (int v = 0; v < solves; ++v) {
    VecRestoreArrayRead(f[v], &fa[v]);
    VecRestoreArrayRead(q[v], &qa[v]);
    VecRestoreArrayRead(kq[v], &kqa[v]);
  }
  MPI_Allreduce(sums.data(), total.data(), int(sums.size()), MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  const Eigen::Map<const Eigen::MatrixXd> fq(total.data(), R, R), qkq(total.data() + R * R, R, R);
  // fq(l, r) = f_r.q_l, qkq(l, r) = q_r.K q_l (column-major maps of the row-major sums).
  const Eigen::MatrixXd C =
      affine.topLeftCorner(R, R) + (fq + fq.transpose() + qkq.transpose()) / op.volume();
  if (!C.allFinite()) throw NumericalError("PETSc solve produced a non-finite stiffness");
  sol.asymmetry = (C - C.transpose()).cwiseAbs().maxCoeff() / C.cwiseAbs().maxCoeff();
  sol.C.topLeftCorner(R, R) = 0.5 * (C + C.transpose());
  for (int r = 0; r < R; ++r) {
    const double load_norm2 = total[2 * R * R + R + r];
    if (load_norm2 > 0.0)
      sol.relative_residual =
          std::max(sol.relative_residual, std::sqrt(total[2 * R * R + r] / load_norm2));
  }
  sol.iterations = *std::max_element(iterations.begin(), iterations.end());
  // The energy rule's estimate; with an AMG the residual rule's bound, stated in the header.
  sol.estimated_error = shell ? energy_stop.worst : sol.relative_residual;

  // Fields on every rank, in operator order (the translations were projected out, so each
  // component's mean translation is already zero).
  if (part.gather_fields) {
    sol.w.assign(R, std::vector<Eigen::Vector3d>(spheres));
    sol.theta.assign(R, std::vector<Eigen::Vector3d>(spheres));
  }
  for (int v = 0; v < solves && part.gather_fields; ++v) {
    VecScatter to_all;
    Vec all;
    petsc_check(VecScatterCreateToAll(q[v], &to_all, &all), "VecScatterCreateToAll");
    petsc_check(VecScatterBegin(to_all, q[v], all, INSERT_VALUES, SCATTER_FORWARD),
                "VecScatterBegin");
    petsc_check(VecScatterEnd(to_all, q[v], all, INSERT_VALUES, SCATTER_FORWARD), "VecScatterEnd");
    const double* values = nullptr;
    petsc_check(VecGetArrayRead(all, &values), "VecGetArrayRead");
    for (int j = 0; j < m; ++j)
      for (std::size_t s = 0; s < spheres; ++s)
        for (int a = 0; a < 3; ++a) {
          sol.w[v * m + j][s][a] = values[(6 * d.global[s] + a) * m + j];
          sol.theta[v * m + j][s][a] = values[(6 * d.global[s] + 3 + a) * m + j];
        }
    VecRestoreArrayRead(all, &values);
    VecScatterDestroy(&to_all);
    VecDestroy(&all);
  }

  long peak_max = 0, peak_sum = 0;
  const long peak = peak_kilobytes();
  MPI_Reduce(&peak, &peak_max, 1, MPI_LONG, MPI_MAX, 0, PETSC_COMM_WORLD);
  MPI_Reduce(&peak, &peak_sum, 1, MPI_LONG, MPI_SUM, 0, PETSC_COMM_WORLD);
  if (rank == 0) {
    std::fprintf(stderr,
                 "petsc: %d ranks, %s, %lld spheres: assembly %.3f s, preconditioner set-up "
                 "%.3f s, solve %.3f s, iterations per case",
                 ranks, method_name(shell.get()), static_cast<long long>(d.first.back()),
                 seconds_assembly, seconds_setup, seconds_solve);
    for (int its : iterations) std::fprintf(stderr, " %d", its);
    std::fprintf(stderr, ", peak RSS %.1f MB max per rank, %.1f MB all ranks\n", peak_max / 1024.0,
                 peak_sum / 1024.0);
  }
  for (int v = 0; v < solves; ++v) {
    VecDestroy(&f[v]);
    VecDestroy(&q[v]);
    VecDestroy(&kq[v]);
  }
  KSPDestroy(&ksp);
  if (null_space) MatNullSpaceDestroy(&null_space);
  if (near_null) MatNullSpaceDestroy(&near_null);
  if (!shell) MatDestroy(&K);
  return sol;
}

}  // namespace dem
