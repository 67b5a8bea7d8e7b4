// Phase target files ("format": "dempc-phases", "version": 1): several phases to calibrate.
// SPDX-License-Identifier: MIT
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "calibrate/calibrator.hpp"
#include "core/network/contact_law.hpp"

namespace dem::calibrate {

/// One phase of a phases file: its targets and, optionally, its own gap choice.
///
/// File layout (SI units):
///   { "format": "dempc-phases", "version": 1, "units": "SI",
///     "phases": [ { "name": "glass", "E": 78e9, "nu": 0.206 },
///                 { "name": "alumina", "E": 340e9, "nu": 0.24, "gap_ratio": 0.4 },
///                 { "name": "x", "E": 1e11, "nu": 0.1, "coordination": 9.0 },
///                 { "name": "y", "E": 1e11, "nu": 0.2, "free_gap": true, "modulus_ratio": 1 },
///                 { "name": "z", "E": 7e10, "nu": 0.2, "law": { "name": "yade_cohfrict",
///                   "parameters": { "interactionDetectionFactor": 1.2 } } } ] }
/// At most one of gap_ratio, coordination, free_gap per phase; without any, the command-line
/// choice applies. "law" (read_named_law: the law's common keys, as --law-parameters) calibrates
/// the phase under its own contact law; without it the command line's --law applies.
struct PhaseTarget {
  CalibrationTarget target;
  std::optional<double> gap_ratio;      ///< fixed gap [-] (of the mean radius)
  std::optional<double> coordination;   ///< target coordination number [-]
  bool is_free_gap = false;             ///< free gap
  std::optional<double> modulus_ratio;  ///< E* / E for a free gap [-]
  std::optional<ContactLaw> law;        ///< the phase's own contact law
};

/// The options for `phase`: `base` with the phase's own gap choice applied.
CalibrationOptions options_for(const PhaseTarget& phase, CalibrationOptions base);

/// Parses phase target text; `source` (a path or a label) prefixes messages.
/// @throws InputError naming the source and key for invalid JSON, a wrong format, unknown or
/// missing keys, values out of range (E > 0 Pa, nu in (-1, 0.5)), two gap choices, or duplicate
/// names.
std::vector<PhaseTarget> parse_phase_targets(const std::string& text, const std::string& source);

/// parse_phase_targets() of a file's content.
/// @throws InputError naming the path if the file cannot be read or is invalid.
std::vector<PhaseTarget> load_phase_targets(const std::string& path);

}  // namespace dem::calibrate
