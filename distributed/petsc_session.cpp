// PETSc session.
// SPDX-License-Identifier: MIT
#include "distributed/petsc_session.hpp"

#include <petscsys.h>

#include "core/error.hpp"

namespace dem {

PetscSession::PetscSession() {
  if (PetscInitializeNoArguments() != 0) throw NumericalError("PetscInitialize failed");
}

PetscSession::~PetscSession() { PetscFinalize(); }

int petsc_rank() {
  PetscBool initialised = PETSC_FALSE;
  PetscInitialized(&initialised);
  if (!initialised) return 0;
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  return rank;
}

}  // namespace dem
