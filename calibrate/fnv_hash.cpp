// FNV-1a 64 hashing and exact number formatting for canonical keys.
// SPDX-License-Identifier: MIT
#include "calibrate/fnv_hash.hpp"

#include <cstdio>

namespace dem::calibrate {

Fnv1a64& Fnv1a64::update(const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < bytes; ++k) {
    state_ ^= p[k];
    state_ *= 1099511628211ull;
  }
  return *this;
}

std::string Fnv1a64::hex() const {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(state_));
  return text;
}

std::string fnv1a64_hex(std::string_view text) { return Fnv1a64().update(text).hex(); }

std::string exact(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%a", value);
  return text;
}

}  // namespace dem::calibrate
