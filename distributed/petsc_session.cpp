// PETSc session.
// SPDX-License-Identifier: MIT
#include "distributed/petsc_session.hpp"

#include <petscsys.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <string>

#include "core/error.hpp"
#include "core/statics/solver_buffer.hpp"

namespace dem {
namespace {

// PETSc's memory in huge pages like the solver's arrays: PETSc's vectors and matrices are first
// touched like them, and on 4 KiB pages that costs ~3 ms per MiB here (KSPSetUp of the
// matrix-free CG, which allocates CG's work vectors, took 2.4 s at 200k spheres with PETSc's own
// malloc and 0.8 s in huge pages). PETSc frees by pointer alone, so each block starts with a
// header saying how it was obtained: large blocks are mapped (map_huge_pages, outside malloc's
// heap, as the solver's allocator does), small ones come from malloc.
struct BlockHeader {
  std::size_t bytes;   // as requested
  std::size_t mapped;  // bytes mapped, 0 when from malloc
};
constexpr std::size_t kHeaderBytes = 64;  // keeps the data at PETSc's largest alignment
static_assert(sizeof(BlockHeader) <= kHeaderBytes, "header fits its slot");

void* allocate_block(std::size_t bytes) {
  const std::size_t total = bytes + kHeaderBytes;
  BlockHeader header{bytes, 0};
  void* base = nullptr;
  if (total >= HugePageAllocator<char>::kHugePageThreshold) {
    header.mapped = huge_page_rounded(total);
    base = map_huge_pages(header.mapped);
  } else if (posix_memalign(&base, kHeaderBytes, total) != 0) {
    base = nullptr;
  }
  if (!base) return nullptr;
  std::memcpy(base, &header, sizeof header);
  return static_cast<char*>(base) + kHeaderBytes;
}

BlockHeader header_of(void* p) {
  BlockHeader header;
  std::memcpy(&header, static_cast<char*>(p) - kHeaderBytes, sizeof header);
  return header;
}

void free_block(void* p) {
  if (!p) return;
  const BlockHeader header = header_of(p);
  void* base = static_cast<char*>(p) - kHeaderBytes;
  if (header.mapped > 0) {
    unmap_huge_pages(base, header.mapped);
  } else {
    std::free(base);
  }
}

PetscErrorCode huge_malloc(std::size_t bytes, PetscBool clear, int, const char[], const char[],
                           void** result) {
  *result = allocate_block(bytes);
  if (!*result) return PETSC_ERR_MEM;
  if (clear) std::memset(*result, 0, bytes);
  return 0;
}

PetscErrorCode huge_free(void* p, int, const char[], const char[]) {
  free_block(p);
  return 0;
}

PetscErrorCode huge_realloc(std::size_t bytes, int, const char[], const char[], void** result) {
  if (bytes == 0) {
    free_block(*result);
    *result = nullptr;
    return 0;
  }
  void* p = allocate_block(bytes);
  if (!p) return PETSC_ERR_MEM;
  if (*result) {
    std::memcpy(p, *result, std::min(bytes, header_of(*result).bytes));
    free_block(*result);
  }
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
