// PETSc session.
// SPDX-License-Identifier: MIT
#include "distributed/petsc_session.hpp"

#include <petscsys.h>

#include <cstdlib>
#include <cstring>
#include <new>
#include <string>

#include "core/error.hpp"
#include "core/statics/solver_buffer.hpp"

namespace dem {
namespace {

// PETSc's memory from the solver's huge-page allocator: PETSc's vectors and matrices are first
// touched like the solver's arrays, and on 4 KiB pages that costs ~3 ms per MiB here (KSPSetUp
// of the matrix-free CG, which allocates CG's work vectors, took 2.4 s at 200k spheres with
// PETSc's own malloc and 0.8 s with this one).
PetscErrorCode huge_malloc(std::size_t bytes, PetscBool clear, int, const char[], const char[],
                           void** result) {
  try {
    *result = HugePageAllocator<char>().allocate(bytes);
  } catch (const std::bad_alloc&) {
    return PETSC_ERR_MEM;
  }
  if (clear) std::memset(*result, 0, bytes);
  return 0;
}

PetscErrorCode huge_free(void* p, int, const char[], const char[]) {
  std::free(p);
  return 0;
}

PetscErrorCode huge_realloc(std::size_t bytes, int, const char[], const char[], void** result) {
  if (bytes == 0) {
    std::free(*result);
    *result = nullptr;
    return 0;
  }
  void* p = std::realloc(*result, bytes);
  if (!p) return PETSC_ERR_MEM;
  *result = p;
  return 0;
}

}  // namespace

PetscSession::PetscSession() {
  if (PetscMallocSet(huge_malloc, huge_free, huge_realloc) != 0)
    throw NumericalError("PetscMallocSet failed");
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
