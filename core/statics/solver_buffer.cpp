// Huge-page mappings for the solver's large arrays, kept for reuse when freed.
// SPDX-License-Identifier: MIT
#include "core/statics/solver_buffer.hpp"

#include <cstdint>
#include <mutex>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace dem {
namespace {

#if defined(__linux__)
void* map_fresh(std::size_t bytes) noexcept {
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

void unmap(void* p, std::size_t bytes) noexcept { munmap(p, bytes); }

// The first `bytes` of a mapped block of `mapped` bytes; the tail goes back to the system.
void* trimmed(void* p, std::size_t mapped, std::size_t bytes) noexcept {
  if (mapped > bytes) munmap(static_cast<char*>(p) + bytes, mapped - bytes);
  return p;
}
#else
void* map_fresh(std::size_t bytes) noexcept {
  void* p = nullptr;
  return posix_memalign(&p, HugePageAllocator<char>::kHugePageBytes, bytes) == 0 ? p : nullptr;
}

void unmap(void* p, std::size_t) noexcept { std::free(p); }

void* trimmed(void* p, std::size_t, std::size_t) noexcept { return p; }  // freed whole later
#endif

// Freed blocks kept for the next allocation: an evaluation of a calibration or a surrogate
// allocates the arrays the previous one freed, and on virtual machines first touching fresh
// memory (the kernel zeroing it page by page) costs about as much as the solve that uses it.
// Bounded: when a block would take the kept total above kKeptBytes, the oldest blocks are
// returned to the system first. What is kept at exit goes back with the process.
class KeptBlocks {
 public:
  static constexpr std::size_t kKeptBytes = std::size_t{512} << 20;

  // A kept block of exactly `bytes`, else the smallest larger one trimmed to `bytes`; nullptr
  // if none is large enough.
  void* take(std::size_t bytes) noexcept {
    std::lock_guard<std::mutex> guard(lock_);
    std::size_t best = blocks_.size();
    for (std::size_t k = blocks_.size(); k-- > 0;) {
      const std::size_t size = blocks_[k].second;
      if (size < bytes) continue;
      if (best == blocks_.size() || size < blocks_[best].second) best = k;
      if (size == bytes) break;  // the most recently kept of this size
    }
    if (best == blocks_.size()) return nullptr;
    const auto [p, size] = blocks_[best];
    blocks_.erase(blocks_.begin() + static_cast<std::ptrdiff_t>(best));
    total_ -= size;
    return trimmed(p, size, bytes);
  }

  // Keeps a freed block, or returns it to the system when it alone exceeds the bound.
  void keep(void* p, std::size_t bytes) noexcept {
    if (bytes > kKeptBytes) {
      unmap(p, bytes);
      return;
    }
    std::lock_guard<std::mutex> guard(lock_);
    std::size_t evicted = 0;
    while (total_ + bytes > kKeptBytes) {
      unmap(blocks_[evicted].first, blocks_[evicted].second);
      total_ -= blocks_[evicted].second;
      ++evicted;
    }
    blocks_.erase(blocks_.begin(), blocks_.begin() + static_cast<std::ptrdiff_t>(evicted));
    try {
      blocks_.emplace_back(p, bytes);
      total_ += bytes;
    } catch (...) {
      unmap(p, bytes);  // no room for the entry: not kept
    }
  }

 private:
  std::mutex lock_;
  std::vector<std::pair<void*, std::size_t>> blocks_;  // oldest first
  std::size_t total_ = 0;                              // bytes kept
};

// Never destroyed: buffers of static objects may be freed after static destructors have run.
KeptBlocks& kept_blocks() {
  static KeptBlocks* blocks = new KeptBlocks;
  return *blocks;
}

}  // namespace

void* map_huge_pages(std::size_t bytes) noexcept {
  if (void* p = kept_blocks().take(bytes)) return p;
  return map_fresh(bytes);
}

void unmap_huge_pages(void* p, std::size_t bytes) noexcept { kept_blocks().keep(p, bytes); }

}  // namespace dem
