// Huge-page advice for the solver's large arrays.
// SPDX-License-Identifier: MIT
#include "core/statics/solver_buffer.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace dem {

void advise_huge_pages(void* p, std::size_t bytes) noexcept {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  // Advice only: where transparent huge pages are off the call fails and nothing changes.
  (void)madvise(p, bytes, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

}  // namespace dem
