// Packing files: versioned JSON (the readable exchange format) and a binary form that loads in
// one read; both store a Packing so that it reloads bit for bit.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "core/packing/packing.hpp"

namespace dem {

/// Largest packing file load_packing() reads [bytes]: 4 GiB, the binary form of 1e8 spheres
/// (144 + 32 N bytes, the largest N a scene accepts) with room to spare. A JSON packing takes
/// about 100 bytes per sphere, and parsing it about ten times that in memory: above a few
/// million spheres, use the binary form.
constexpr std::size_t kMaxPackingFileBytes = std::size_t{4} << 30;

/// The two forms of a packing file. load_packing() tells them apart by content.
enum class PackingFormat {
  json,   ///< "dempc-packing" version 1 JSON, see save_packing()
  binary  ///< "dempc-packing" binary version 1, see packing_to_binary()
};

/// Writes `packing` as a "dempc-packing" version 1 JSON file (SI units):
///   {"format": "dempc-packing", "version": 1, "units": "SI",
///    "spec": {"particles", "mean_radius" [m], "radius_ratio" [-], "packing_fraction" [-], "seed"},
///    "cell": {"edges": [e0, e1, e2]},           edges[d] = edge vector d = column d of h [m]
///    "spheres": {"x": [[x, y, z], ...] [m], "radius": [r, ...] [m]}}
/// Numbers are written in the shortest form that reads back to the same double, so
/// load_packing(save_packing(p)) == p bitwise. The write is atomic: the text goes to
/// `path + ".tmp.<pid>"` in the same directory, is flushed, and is then renamed onto `path`.
/// @throws std::invalid_argument if x and radius differ in size or a position or radius is not
///         finite (JSON cannot hold such values).
/// @throws InputError naming the path if the file cannot be written; the temporary file is removed.
/// With PackingFormat::binary the same data go to the binary form (packing_to_binary()), with the
/// same atomic write and the same checks.
void save_packing(const Packing& packing, const std::string& path,
                  PackingFormat format = PackingFormat::json);

/// The binary form, all numbers little endian (bytes swapped on a big-endian host):
///   offset 0    8 bytes  magic 89 44 50 4B 0D 0A 1A 0A ("\x89DPK\r\n\x1a\n"; never valid JSON)
///   offset 8    u32      version = 1
///   offset 12   u32      reserved = 0
///   offset 16   u64      N, the number of spheres
///   offset 24   u64 spec.particles, f64 spec.mean_radius [m], f64 spec.radius_ratio [-],
///               f64 spec.packing_fraction [-], u64 spec.seed
///   offset 64   9 f64    cell edges: edge vector 0, 1, 2 (columns of h) [m]
///   offset 136  3N f64   centres x_0, y_0, z_0, x_1, ... [m]
///   then        N f64    radii [m]
///   last 8      u64      checksum: FNV-1a 64 taken over the preceding 8-byte words
///                        (h <- (h xor word) * 1099511628211), see packing_checksum()
/// Size 144 + 32 N bytes. It detects corruption and truncation, not deliberate edits.
/// @throws std::invalid_argument as save_packing().
std::string packing_to_binary(const Packing& packing);

/// The checksum of packing_to_binary() over `bytes` (a whole number of 8-byte words).
std::uint64_t packing_checksum(std::string_view bytes);

/// Reads a packing from the bytes of a file (JSON or binary, told apart by the first byte) with
/// every check of load_packing(); `source` names it in messages. Text that
/// foreign_packing_format() recognises (Yade, LAMMPS, PFC or CSV) is read by
/// parse_packing_file() (core/io/foreign_packing.hpp) with its checks, the cell from the file.
/// @throws InputError as load_packing().
Packing parse_packing(std::string_view bytes, const std::string& source);

/// Reads a file written by save_packing(), in either form (recognised by content: the binary
/// magic, otherwise JSON). The path must name a regular file. JSON: every key is required and an
/// unknown key is an error. Binary: magic, version, size 144 + 32 N and checksum.
/// Checked: format "dempc-packing", version 1, units "SI"; spec fields of the right type (the
/// spec is informative and not range-checked); edges a 3x3 array of finite numbers with
/// det(h) > 0; x an array of [x, y, z] finite triples [m]; radius an array of finite lengths
/// > 0 m, as many as x. Then the plausibility checks of check_loaded_packing()
/// (core/packing/packing_checks.hpp): sphere count and spec against the data, centres within one
/// cell width of the cell, radii against the cell and each other, overlaps at most 0.1 of the
/// smaller radius. A valid JSON document is read in one pass without a parse tree
/// (read_packing_json_direct, core/io/packing_json.hpp); anything else goes to the strict
/// parse-tree reader, which names the defect. Cost for 20k spheres: about 10 ms binary, a few ms
/// more JSON, most of it the overlap check's neighbour search.
/// @throws InputError naming the file, the key and the value, e.g.
///         "packing file p.json: spheres.radius[12] must be a finite length > 0 m, got -1".
Packing load_packing(const std::string& path);

}  // namespace dem
