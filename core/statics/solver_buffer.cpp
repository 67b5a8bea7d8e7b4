// Huge-page mappings for the solver's large arrays, kept for reuse when freed.
// SPDX-License-Identifier: MIT
#include "core/statics/solver_buffer.hpp"

#include <cstdint>
#include <mutex>
#include <tuple>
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

// A block of `bytes` that starts with the `mapped` bytes of block p, moved (the kernel moves
// the page tables, nothing is copied or zeroed again) to the front of a fresh aligned mapping:
// only the rest is touched fresh. nullptr if the system refuses (p is then unmapped).
void* grown(void* p, std::size_t mapped, std::size_t bytes) noexcept {
  void* q = map_fresh(bytes);
  if (q && mremap(p, mapped, mapped, MREMAP_MAYMOVE | MREMAP_FIXED, q) != MAP_FAILED) return q;
  munmap(p, mapped);
  return q;
}
#else
void* map_fresh(std::size_t bytes) noexcept {
  void* p = nullptr;
  return posix_memalign(&p, HugePageAllocator<char>::kHugePageBytes, bytes) == 0 ? p : nullptr;
}

void unmap(void* p, std::size_t) noexcept { std::free(p); }

void* trimmed(void* p, std::size_t, std::size_t) noexcept { return p; }  // freed whole later

void* grown(void* p, std::size_t, std::size_t bytes) noexcept {
  std::free(p);
  return map_fresh(bytes);
}
#endif

// Freed blocks kept for the next allocation: an evaluation of a calibration or a surrogate
// allocates the arrays the previous one freed, and on virtual machines first touching fresh
// memory (the kernel zeroing it page by page) costs about as much as the solve that uses it.
// Bounded: when a block would take the kept total above kKeptBytes, the oldest blocks are
// returned to the system first. What is kept at exit goes back with the process.
class KeptBlocks {
 public:
  static constexpr std::size_t kKeptBytes = std::size_t{512} << 20;

  // A kept block of exactly `bytes`, else the smallest larger one trimmed to `bytes`, else the
  // largest smaller one grown to `bytes`; nullptr if none is kept.
  void* take(std::size_t bytes) noexcept {
    std::size_t mapped = 0;
    void* p = nullptr;
    {
      std::lock_guard<std::mutex> guard(lock_);
      if (blocks_.empty()) return nullptr;
      std::size_t best = blocks_.size();
      for (std::size_t k = blocks_.size(); k-- > 0;) {
        const std::size_t size = blocks_[k].second;
        if (size == bytes) {  // the most recently kept of this size
          best = k;
          break;
        }
        if (best == blocks_.size() || better_fit(size, blocks_[best].second, bytes)) best = k;
      }
      std::tie(p, mapped) = blocks_[best];
      blocks_.erase(blocks_.begin() + static_cast<std::ptrdiff_t>(best));
      total_ -= mapped;
    }
    return mapped >= bytes ? trimmed(p, mapped, bytes) : grown(p, mapped, bytes);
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

  void release() noexcept {
    std::lock_guard<std::mutex> guard(lock_);
    for (const auto& [p, size] : blocks_) unmap(p, size);
    blocks_.clear();
    total_ = 0;
  }

  std::size_t total() const noexcept {
    std::lock_guard<std::mutex> guard(lock_);
    return total_;
  }

 private:
  // Is a kept block of `size` bytes a better start for `bytes` than one of `other` bytes? Any
  // large enough beats any too small; then the smaller of the large enough (least trimmed), or
  // the larger of the too small (least grown).
  static bool better_fit(std::size_t size, std::size_t other, std::size_t bytes) {
    if ((size >= bytes) != (other >= bytes)) return size >= bytes;
    return size >= bytes ? size < other : size > other;
  }

  mutable std::mutex lock_;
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

std::size_t kept_huge_page_bytes() noexcept { return kept_blocks().total(); }

void release_kept_huge_pages() noexcept { kept_blocks().release(); }

}  // namespace dem
