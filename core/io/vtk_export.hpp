// ParaView output of an RVE: spheres and bonds as VTK XML unstructured grids (.vtu, ASCII).
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <vector>

#include "core/network/bond_network.hpp"
#include "core/network/topology.hpp"
#include "core/packing/packing.hpp"
#include "core/statics/static_solver.hpp"

namespace dem {

/// What to draw. Fields are those of load case `load_case` (Voigt order 0..5) of `solution`,
/// scaled to a macro strain of `strain` [-] (the solution is for unit strain).
struct VtkExportOptions {
  int load_case = 0;
  double strain = 1.0e-3;
};

/// Writes `<stem>_spheres.vtu` (one VTK_VERTEX per sphere that is not removed; point data radius
/// [m], phase [-], removed-from-load flag `loaded` [-], displacement u = G x + w [m]) and
/// `<stem>_bonds.vtu` (one VTK_LINE per bond from x_i to x_i + l, its own two points per bond so
/// that bonds across the periodic faces stay short; cell data normal force f.n, tension positive
/// [N], force vector on sphere i [N], and bond class when `bond_class` is not empty).
/// `removed` (may be empty) marks spheres left out; `topology` is that of `bonds` and must be the
/// one the solution was computed with.
/// @returns the two paths written. @throws InputError if a file cannot be written.
std::vector<std::string> write_vtk(const std::string& stem, const Packing& packing,
                                   const std::vector<int>& phase, const std::vector<char>& removed,
                                   const std::vector<Bond>& bonds,
                                   const std::vector<int>& bond_class,
                                   const NetworkTopology& topology, const StaticSolution& solution,
                                   const VtkExportOptions& options = {});

}  // namespace dem
