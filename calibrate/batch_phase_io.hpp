// The exact JSON form of one phase's batch outcome, for the MPI farm to move it between ranks.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

#include "calibrate/batch_design.hpp"

namespace dem::calibrate {

/// Compact JSON of `phase` (its calibration as a one-phase calibration table); every number
/// round-trips bit for bit.
std::string batch_phase_to_json(const BatchPhase& phase);

/// Parses batch_phase_to_json() text. @throws InputError naming the key if it is malformed.
BatchPhase batch_phase_from_json(const std::string& text);

}  // namespace dem::calibrate
