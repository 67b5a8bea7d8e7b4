// The solver's large-block allocator: freed blocks are reused, grown, bounded and thread-safe.
#include <catch2/catch.hpp>
#include <cstddef>
#include <cstdint>
#include <thread>
#include <vector>

#include "core/statics/solver_buffer.hpp"

namespace {

constexpr std::size_t kMiB = std::size_t{1} << 20;
using Bytes = dem::HugePageAllocator<unsigned char>;

}  // namespace

TEST_CASE("a freed large block is handed out again, whole or trimmed", "[solver_buffer]") {
  dem::release_kept_huge_pages();  // blocks of earlier tests would be handed out first
  Bytes a;
  unsigned char* p = a.allocate(6 * kMiB);
  p[0] = 7;
  a.deallocate(p, 6 * kMiB);
  unsigned char* same = a.allocate(6 * kMiB);
  CHECK(same == p);
  CHECK(same[0] == 7);  // not zeroed again: the reuse is the point
  a.deallocate(same, 6 * kMiB);
  unsigned char* smaller = a.allocate(3 * kMiB);
  CHECK(smaller == p);
  smaller[3 * kMiB - 1] = 1;  // the whole request is writable
  a.deallocate(smaller, 3 * kMiB);
}

#if defined(__linux__)  // elsewhere a block that does not fit is freed and mapped afresh
TEST_CASE("a block larger than every kept one starts with a kept block's pages",
          "[solver_buffer]") {
  dem::release_kept_huge_pages();
  Bytes a;
  unsigned char* p = a.allocate(2 * kMiB);
  for (std::size_t k = 0; k < 2 * kMiB; k += 4096) p[k] = static_cast<unsigned char>(k / 4096);
  a.deallocate(p, 2 * kMiB);
  unsigned char* grown = a.allocate(8 * kMiB);
  for (std::size_t k = 0; k < 2 * kMiB; k += 4096)
    REQUIRE(grown[k] == static_cast<unsigned char>(k / 4096));
  for (std::size_t k = 2 * kMiB; k < 8 * kMiB; k += 4096) REQUIRE(grown[k] == 0);  // fresh
  grown[8 * kMiB - 1] = 1;
  a.deallocate(grown, 8 * kMiB);
}
#endif

TEST_CASE("kept blocks stay within their bound and can be released", "[solver_buffer]") {
  dem::release_kept_huge_pages();
  Bytes a;
  // Mapped but never touched: costs address space only.
  std::vector<unsigned char*> blocks;
  for (int k = 0; k < 12; ++k) blocks.push_back(a.allocate(64 * kMiB));
  for (unsigned char* p : blocks) a.deallocate(p, 64 * kMiB);
  CHECK(dem::kept_huge_page_bytes() <= 512 * kMiB);
  CHECK(dem::kept_huge_page_bytes() >= 448 * kMiB);  // the newest are kept
  unsigned char* huge = a.allocate(600 * kMiB);  // larger than the bound: never kept
  a.deallocate(huge, 600 * kMiB);
  CHECK(dem::kept_huge_page_bytes() <= 512 * kMiB);
  dem::release_kept_huge_pages();
  CHECK(dem::kept_huge_page_bytes() == 0);
}

TEST_CASE("threads allocating and freeing large blocks never share one", "[solver_buffer]") {
  std::vector<int> failures(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([t, &failures] {
      for (int round = 0; round < 50; ++round) {
        const auto size_class = static_cast<std::size_t>(1 + (t + round) % 3);
        const std::size_t n = (std::size_t{1} << 17) * size_class;
        dem::Buffer<std::uint64_t> v(n);
        const std::uint64_t mark = 1000u * static_cast<std::uint64_t>(t) + round;
        for (std::size_t k = 0; k < n; k += 512) v[k] = mark;
        std::this_thread::yield();
        for (std::size_t k = 0; k < n; k += 512) failures[t] += v[k] != mark;
      }
    });
  }
  for (std::thread& th : threads) th.join();
  for (int f : failures) CHECK(f == 0);
}
