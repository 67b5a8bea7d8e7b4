// Internal to the packing readers: recognising and reading the binary form (packing_io.hpp).
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <string_view>

#include "core/packing/packing.hpp"

namespace dem {

/// First 8 bytes of a binary packing file; 0x89 is never the first byte of JSON text.
constexpr char kPackingMagic[8] = {'\x89', 'D', 'P', 'K', '\r', '\n', '\x1a', '\n'};

/// True if `bytes` start with kPackingMagic.
bool is_binary_packing(std::string_view bytes);

/// Reads the binary form: magic, version, size, checksum, finite values, radii > 0. The
/// plausibility checks (check_loaded_packing) are the caller's.
/// @throws InputError naming `source` and the field.
Packing parse_binary_packing(std::string_view bytes, const std::string& source);

}  // namespace dem
