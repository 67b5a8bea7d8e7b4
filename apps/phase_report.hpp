// Human-readable lines about calibrated phases, for stderr and `dempc table show`.
// SPDX-License-Identifier: MIT
#pragma once
#include <ostream>

#include "calibrate/phase_calibration.hpp"

namespace dem::app {

/// Three lines: the local parameters, what the verification run achieved, how it was found.
void print_phase(const calibrate::PhaseCalibration& phase, std::ostream& os);

}  // namespace dem::app
