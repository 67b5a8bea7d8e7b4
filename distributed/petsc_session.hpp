// PETSc (and MPI) for the life of the program, and which rank writes.
// SPDX-License-Identifier: MIT
#pragma once

namespace dem {

/// PetscInitialize on construction (which initialises MPI), PetscFinalize on destruction. The
/// PETSc options come from the environment (PETSC_OPTIONS), not from the command line, which
/// belongs to dempc.
class PetscSession {
 public:
  PetscSession();
  ~PetscSession();
  PetscSession(const PetscSession&) = delete;
  PetscSession& operator=(const PetscSession&) = delete;
};

/// Throws NumericalError naming the PETSc call `what` if `code` is not 0.
void petsc_check(int code, const char* what);

/// This process's rank in PETSC_COMM_WORLD (0 before a session or without MPI).
int petsc_rank();

}  // namespace dem
