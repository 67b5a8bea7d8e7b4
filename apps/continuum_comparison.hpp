// A sweep's DEM results held against the continuum (FFT) tensors of the same cells.
// SPDX-License-Identifier: MIT
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/continuum_io.hpp"
#include "core/rve/analysis.hpp"

namespace dem::app {

/// Per RVE the relative differences DEM / continuum - 1 of the cubic means C11, C12, C44 and of
/// the lab-test E and nu (both from C at the same geometric fraction), then their largest
/// magnitude and mean over the series, and the continuum's own deviations from the paper's
/// reference bound (Eq. 5-6, HS- or HS+ at the geometric fraction); written as text lines and
/// into `json`. RVEs whose fraction the table lacks, or that solved the normal load cases only,
/// are listed as such; a table made for other phase moduli (relative difference above 1e-6) is
/// not compared, and the text says so.
std::string compare_with_continuum(const ContinuumSeries& continuum,
                                   const std::vector<RveResult>& results, const RvePhases& phases,
                                   nlohmann::json& json);

}  // namespace dem::app
