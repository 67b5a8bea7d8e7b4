// Large numeric arrays for the solver: huge-page backed, and not zero-filled when the caller
// overwrites them anyway.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace dem {

/// Allocator for large solver arrays. Blocks of at least kHugePageThreshold are 2 MiB aligned and
/// advised as transparent huge pages (Linux): first-touching a fresh 4 KiB-paged array costs ~3 ms
/// per MiB in page faults on virtual machines like the one the targets were measured on (more
/// than the whole solve), while huge pages cost ~0.1 ms per MiB. Freed large blocks are kept
/// (up to a bound) and handed out again, so repeated solves (a calibration's evaluations) reuse
/// memory already touched. `construct()` without arguments default-initialises, so
/// `Buffer<double>(n)` leaves the values indeterminate (a reused block holds old values): fill
/// before reading.
template <typename T>
class HugePageAllocator {
 public:
  using value_type = T;
  static constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;
  /// Blocks from this size up are rounded up to whole huge pages: zeroing the rest of a huge page
  /// costs less than the 4 KiB faults it saves.
  static constexpr std::size_t kHugePageThreshold = std::size_t{512} << 10;

  HugePageAllocator() noexcept = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}  // NOLINT: allocator rebind

  T* allocate(std::size_t n);
  void deallocate(T* p, std::size_t n) noexcept;

  template <typename U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible<U>::value) {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
  template <typename U>
  bool operator!=(const HugePageAllocator<U>&) const noexcept {
    return false;
  }
};

/// `bytes` (a multiple of kHugePageBytes) aligned to a huge page: a block freed earlier through
/// unmap_huge_pages() (its old contents left in place), else fresh zeroed memory mapped and
/// advised as transparent huge pages; nullptr when the system refuses. Thread-safe.
void* map_huge_pages(std::size_t bytes) noexcept;
/// Frees a block from map_huge_pages() (given its size): kept for reuse while the kept blocks
/// total at most 512 MiB, the oldest going back to the system first. Thread-safe.
void unmap_huge_pages(void* p, std::size_t bytes) noexcept;
/// Bytes of the freed blocks kept for reuse now (at most 512 MiB).
std::size_t kept_huge_page_bytes() noexcept;
/// Returns every kept block to the system (e.g. before work that needs the memory elsewhere).
void release_kept_huge_pages() noexcept;

/// Rounded up to whole huge pages so the tail does not fall back to small pages.
inline std::size_t huge_page_rounded(std::size_t bytes) noexcept {
  constexpr std::size_t page = HugePageAllocator<char>::kHugePageBytes;
  return (bytes + page - 1) / page * page;
}

template <typename T>
void HugePageAllocator<T>::deallocate(T* p, std::size_t n) noexcept {
  const std::size_t bytes = n * sizeof(T);
  if (bytes >= kHugePageThreshold) {
    unmap_huge_pages(p, huge_page_rounded(bytes));
  } else {
    std::free(p);
  }
}

template <typename T>
T* HugePageAllocator<T>::allocate(std::size_t n) {
  if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
  const std::size_t bytes = n * sizeof(T);
  void* p = nullptr;
  if (bytes >= kHugePageThreshold) {
    // Mapped by us, not malloc: freed blocks are kept for reuse only up to a bound, whatever
    // malloc's tunables, so a long calibration's heap does not fill with solver arrays.
    p = map_huge_pages(huge_page_rounded(bytes));
  } else {
    const std::size_t align = alignof(T) > 64 ? alignof(T) : 64;
    if (posix_memalign(&p, align, bytes == 0 ? align : bytes) != 0) p = nullptr;
  }
  if (!p) throw std::bad_alloc();
  return static_cast<T*>(p);
}

/// Contiguous solver array (see HugePageAllocator).
template <typename T>
using Buffer = std::vector<T, HugePageAllocator<T>>;

}  // namespace dem
