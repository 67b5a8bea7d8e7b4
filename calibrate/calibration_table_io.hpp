// Calibration table files ("format": "dempc-calibration", "version": 1): atomic, merged, checked.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <vector>

#include "calibrate/calibration_table.hpp"

namespace dem::calibrate {

/// Version of the table layout this program reads and writes.
constexpr int kCalibrationTableVersion = 1;

/// What the table's apparent values mean, written into every phase as "definitions" and
/// required verbatim on load (a table of other definitions is another quantity).
namespace definitions {
constexpr const char* kE =
    "lab-test mean: mean of the three uniaxial E_i (tension along i, lateral stresses zero, "
    "shear strains zero), from the static stiffness C [Pa]";
constexpr const char* kNu =
    "lab-test mean: mean of the six uniaxial nu_ij = -eps_j/eps_i in those tests [-]";
constexpr const char* kG =
    "lab-test mean: mean of the three simple-shear G_ij = C44, C55, C66 [Pa]";
constexpr const char* kGapRatio =
    "bond if surface gap <= gap_ratio * MEAN sphere radius (not the diameter) [-]";
constexpr const char* kEError = "(E - E_target) / E_target [-]";
constexpr const char* kNuError = "nu - nu_target [-]";
constexpr const char* kCoordination =
    "2 * bonds of the load-carrying network / spheres of that network [-]";
constexpr const char* kStiffness =
    "Voigt order 11 22 33 23 13 12, engineering shear strains, tension positive [Pa]";
}  // namespace definitions

/// The table as JSON text (2-space indent, keys in a fixed order).
std::string calibration_table_json(const CalibrationTable& table);

/// One phase as JSON text, the same object the table holds.
std::string phase_calibration_json(const PhaseCalibration& phase);

/// Parses table text; `source` prefixes messages.
///
/// Checksum: a table carries "checksum", FNV-1a 64 (16 hex digits) of its "phases" array as
/// compact JSON with sorted keys, as cache rows carry theirs. A table whose phases do not match
/// it is refused: a hand-edited value would otherwise be carried into every later merge, and
/// refusing (not flagging) keeps a wrong K* from ever being used. Migration: a table without
/// "checksum" (written by an older dempc, or whose line a user deleted to adopt an edit) is
/// accepted with has_checksum = false; the next write adds the checksum.
/// @throws InputError naming the key for a wrong format or version, a missing or unknown key,
/// a value that is not a finite number in range, a duplicate phase name, or a checksum that
/// does not match.
CalibrationTable parse_calibration_table(const std::string& text, const std::string& source);

/// Reads a table file (a regular file of at most kMaxTextFileBytes). A table without checksum
/// is accepted with a warning on stderr.
/// @throws InputError naming the path (and key) if the file cannot be read or is invalid.
CalibrationTable load_calibration_table(const std::string& path);

/// Writes the table atomically (write_file_atomically: a reader sees the old or the new file).
void save_calibration_table(const CalibrationTable& table, const std::string& path);

/// Adds `phases` to the table file at `path` (created, with its folders, if absent), each
/// replacing the phase of the same name, and writes it back atomically. Holds an advisory lock
/// (flock on its folder) across read-merge-write, so two processes adding phases to one table
/// keep each other's. Under that lock it first removes `<path>.tmp.<pid>` files of writers
/// that no longer run (killed between write and rename). Returns the merged table.
/// @throws InputError if the existing file is invalid (it is then left untouched).
CalibrationTable merge_into_table_file(const std::string& path,
                                       const std::vector<PhaseCalibration>& phases);

}  // namespace dem::calibrate
