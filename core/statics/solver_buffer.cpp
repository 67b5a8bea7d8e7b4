// Huge-page mappings for the solver's large arrays.
// SPDX-License-Identifier: MIT
#include "core/statics/solver_buffer.hpp"

#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace dem {

#if defined(__linux__)
void* map_huge_pages(std::size_t bytes) noexcept {
  constexpr std::size_t page = HugePageAllocator<char>::kHugePageBytes;
  // Over-mapped by one huge page, then trimmed to an aligned block: huge pages need aligned 2 MiB.
  const std::size_t mapped = bytes + page;
  void* raw = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) return nullptr;
  const auto start = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (start + page - 1) / page * page;
  if (aligned > start) munmap(raw, aligned - start);
  const std::uintptr_t end = aligned + bytes;
  if (start + mapped > end) munmap(reinterpret_cast<void*>(end), start + mapped - end);
  void* p = reinterpret_cast<void*>(aligned);
#if defined(MADV_HUGEPAGE)
  // Advice only: where transparent huge pages are off the call fails and nothing changes.
  (void)madvise(p, bytes, MADV_HUGEPAGE);
#endif
  return p;
}

void unmap_huge_pages(void* p, std::size_t bytes) noexcept { munmap(p, bytes); }
#else
void* map_huge_pages(std::size_t bytes) noexcept {
  void* p = nullptr;
  return posix_memalign(&p, HugePageAllocator<char>::kHugePageBytes, bytes) == 0 ? p : nullptr;
}

void unmap_huge_pages(void* p, std::size_t) noexcept { std::free(p); }
#endif

}  // namespace dem
