// PETSc session.
// SPDX-License-Identifier: MIT
#include "distributed/petsc_session.hpp"

#include <petscsys.h>

#include <string>

#include "core/error.hpp"

namespace dem {

PetscSession::PetscSession() {
  if (PetscInitializeNoArguments() != 0) throw NumericalError("PetscInitialize failed");
}

PetscSession::~PetscSession() { PetscFinalize(); }

void petsc_check(int code, const char* what) {
  if (code != 0)
    throw NumericalError(std::string("PETSc: ") + what + " failed (code " + std::to_string(code) +
                         ")");
}

int petsc_rank() {
  PetscBool initialised = PETSC_FALSE;
  PetscInitialized(&initialised);
  if (!initialised) return 0;
  int rank = 0;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  return rank;
}

}  // namespace dem
