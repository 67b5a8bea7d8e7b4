// Internal to the packing readers: recognising and reading the binary form (packing_io.hpp).
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <string_view>

#include "core/io/text_file.hpp"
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

/// parse_binary_packing() of an open file whose first 8 bytes, the magic, are already read: the
/// centres and radii go straight from the file into the packing, with no copy of the file in
/// memory (first touches of fresh memory are costly). Same checks and messages.
/// @throws InputError as parse_binary_packing(), or if the file changes while it is read.
Packing read_binary_packing(InputFile& file, const std::string& source);

}  // namespace dem
