// FNV-1a 64-bit hashing of canonical strings and raw bytes, for cache keys and checksums.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace dem::calibrate {

/// Incremental FNV-1a 64 (Fowler, Noll, Vo): h <- (h xor byte) * 1099511628211, starting from
/// 14695981039346656037. Not cryptographic: it detects accidental corruption and spreads keys;
/// cache readers still compare the full key string, so a collision costs a recomputation only.
class Fnv1a64 {
 public:
  Fnv1a64& update(const void* data, std::size_t bytes);
  Fnv1a64& update(std::string_view text) { return update(text.data(), text.size()); }
  std::uint64_t value() const { return state_; }
  /// The value as 16 lower-case hex digits.
  std::string hex() const;

 private:
  std::uint64_t state_ = 14695981039346656037ull;
};

/// FNV-1a 64 of `text` as 16 hex digits.
std::string fnv1a64_hex(std::string_view text);

/// A double written exactly and portably (C99 hex float, e.g. 0x1.999999999999ap-2), so that
/// canonical key strings do not depend on decimal rounding.
std::string exact(double value);

}  // namespace dem::calibrate
