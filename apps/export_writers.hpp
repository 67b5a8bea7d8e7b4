// The inputs `dempc export` writes, one writer per target code. Each returns the files as
// (name, text) pairs; the command writes them only once every one was made (nothing
// half-written).
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "apps/export_phase.hpp"
#include "core/packing/packing.hpp"

namespace dem::app {

using ExportFiles = std::vector<std::pair<std::string, std::string>>;

/// Nominal density in the generated inputs (glass) [kg/m^3]: statics do not depend on it.
constexpr double kExportDensity = 2500.0;

/// Yade: packing.txt (SpherePack text, "##PERIODIC:: a b c" then "x y z r"; full precision, a
/// diagonal cell), uniaxial_yade.py (peers/yade/export_uniaxial.py with the phase's parameters)
/// and, for avoidGranularRatcheting=False, dempc_prediction.json (dempc's C, E, nu of the same
/// network, which the script prints next to its own).
/// @pre phase.law is yade_cohfrict (export_command checks it).
/// @throws InputError if the cell is not diagonal.
ExportFiles yade_export(const ExportPhase& phase, const Packing& packing);

/// LAMMPS (>= 4 May 2022, BPM package): packing.data (atom_style bpm/sphere, orthogonal or
/// triclinic box) and in.uniaxial (bond_style bpm/rotational, create_bonds many, fix deform).
/// @pre phase.law is lammps_bpm_rotational.
/// @throws InputError if the cell is not upper triangular (LAMMPS' restricted triclinic form).
ExportFiles lammps_export(const ExportPhase& phase, const Packing& packing);

/// PFC 7/9: balls.csv (id, x, y, z, radius) and uniaxial_pfc.py (itasca Python: flat-joint
/// cmat with emod = E*, kratio = K*, fj_rmul = radius factor, bond gap = gap ratio * mean radius).
/// @pre phase.law is flat_joint.  @throws InputError if the cell is not diagonal.
ExportFiles pfc_export(const ExportPhase& phase, const Packing& packing);

/// Packing rows "x y z r" (or with `separator`) at full precision (%.17g), one per line.
std::string sphere_rows(const Packing& packing, const std::string& separator, bool with_id);

}  // namespace dem::app
