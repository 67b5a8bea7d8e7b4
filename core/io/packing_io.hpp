// Packing files: versioned JSON that stores a Packing so that it reloads bit for bit.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

#include "core/packing/packing.hpp"

namespace dem {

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
void save_packing(const Packing& packing, const std::string& path);

/// Reads a file written by save_packing(). Every key is required and an unknown key is an error.
/// Checked: format "dempc-packing", version 1, units "SI"; spec fields of the right type (the
/// spec is informative and not range-checked); edges a 3x3 array of finite numbers with
/// det(h) > 0; x an array of [x, y, z] finite triples [m]; radius an array of finite lengths
/// > 0 m, as many as x.
/// @throws InputError naming the file, the key and the value, e.g.
///         "packing file p.json: spheres.radius[12] must be a finite length > 0 m, got -1".
Packing load_packing(const std::string& path);

}  // namespace dem
