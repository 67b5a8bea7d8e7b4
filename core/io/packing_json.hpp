// Internal to the packing readers: the two readers of the JSON form (packing_io.hpp).
// SPDX-License-Identifier: MIT
#pragma once
#include <optional>
#include <string>
#include <string_view>

#include "core/packing/packing.hpp"

namespace dem {

/// Reads a valid "dempc-packing" version 1 document straight into a Packing, without a parse
/// tree: keys in any order, numbers in any JSON form, any whitespace. Returns nullopt for
/// anything else (a defect, or a form it does not take, such as escapes in strings or a byte
/// order mark): read_packing_json_tree() then reads the text and names the defect. When it
/// returns a Packing, that is bitwise the one read_packing_json_tree() returns.
/// The plausibility checks (check_loaded_packing) are the caller's.
std::optional<Packing> read_packing_json_direct(std::string_view text);

/// The strict reader through a JSON parse tree (nlohmann): every check of load_packing() on the
/// JSON form, except check_loaded_packing, with the messages it documents.
/// @throws InputError naming `source`, the key and the value.
Packing read_packing_json_tree(std::string_view text, const std::string& source);

}  // namespace dem
