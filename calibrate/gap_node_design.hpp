// Where a gap-node surrogate samples: its gap nodes and the K* values at each node.
// SPDX-License-Identifier: MIT
#pragma once
#include <vector>

#include "calibrate/phase_surrogate.hpp"

namespace dem::calibrate {

/// The gap nodes of `design` (design.gap_nodes of them), increasing: gap_min, node_gap and
/// gap_max are nodes; between gap_min and node_gap and between node_gap and gap_max the nodes
/// are uniform in ln gap (denser at small gaps, where the coordination changes fastest), the
/// node_count - 1 intervals shared between the two sides in proportion to their ln lengths, each
/// inner node rounded to 3 significant digits (so that they read and type back exactly).
/// @throws InputError if node_gap lies outside [gap_min, gap_max] or the nodes collide.
std::vector<double> gap_node_values(const SurrogateDesign& design);

/// The K* values sampled at every node: design.node_K_samples Chebyshev-Lobatto points in
/// ln K* over [K_min, K_max] (the ends included; denser near them, where a polynomial fit is
/// least constrained), increasing.
std::vector<double> node_K_values(const SurrogateDesign& design);

}  // namespace dem::calibrate
