// --solver choice.
// SPDX-License-Identifier: MIT
#include "apps/solver_choice.hpp"

#include <cstdio>
#include <memory>

#include "core/error.hpp"
#include "farm/rank_farm.hpp"
#ifdef DEM_WITH_MPI
#include "distributed/petsc_session.hpp"
#include "distributed/petsc_static_solver.hpp"
#endif

namespace dem::app {

void add_solver_option(CLI::App* cmd, std::string& choice) {
  cmd->add_option("--solver", choice,
                  "Static solver: threaded (SSOR-CG, default), petsc-gamg, petsc-hypre or "
                  "petsc-shell (CG on PETSc over the ranks of mpirun, MPI builds only: the "
                  "assembled matrix with GAMG or hypre BoomerAMG, or the matrix-free operator "
                  "with SSOR per rank)")
      ->check(CLI::IsMember({"threaded", "petsc-gamg", "petsc-hypre", "petsc-shell"}));
}

void apply_solver_choice(const std::string& choice, StaticSolverOptions& options) {
  if (choice.empty() || choice == "threaded") return;
#ifdef DEM_WITH_MPI
  // PETSc from the first PETSc solve to the end of the job's session: PetscFinalize must come
  // before the farm's MPI_Finalize (MPI is the farm's when mpirun started the job).
  static std::unique_ptr<PetscSession> session;
  if (!session) {
    session = std::make_unique<PetscSession>();
    farm::at_session_end([] { session.reset(); });
  }
  // One report: the other ranks compute alongside rank 0 and stay silent on stdout.
  if (petsc_rank() != 0 && !std::freopen("/dev/null", "w", stdout)) {
    throw NumericalError("cannot silence stdout on rank " + std::to_string(petsc_rank()));
  }
  set_petsc_method(choice == "petsc-hypre"   ? PetscMethod::hypre
                   : choice == "petsc-shell" ? PetscMethod::shell
                                             : PetscMethod::gamg);
  options.backend = &solve_static_petsc;
#else
  (void)options;
  throw InputError("--solver " + choice +
                   ": this dempc is built without MPI; allowed: threaded (rebuild with "
                   "-DDEM_WITH_MPI=ON for petsc-gamg, petsc-hypre and petsc-shell)");
#endif
}

bool writes_output() {
#ifdef DEM_WITH_MPI
  return petsc_rank() == 0;
#else
  return true;
#endif
}

}  // namespace dem::app
