// One phase of a calibration table as `dempc export` needs it: its contact law, the law's
// parameters under the target code's names, and the packing the calibration belongs to.
// SPDX-License-Identifier: MIT
#pragma once
#include <optional>
#include <string>

#include "core/network/bond_material.hpp"
#include "core/network/contact_law.hpp"
#include "core/packing/packing.hpp"

namespace dem::app {

/// PFC's flat joint, elastic part (today's "local" block): k_n = E*/(R1 + R2) per area,
/// k_s = k_n/K*, R_b = radius_factor * min(R1, R2); bonds where gap <= gap_ratio * mean radius.
struct FlatJointLaw {
  double E_star = 0.0;         ///< [Pa]
  double K_star = 0.0;         ///< k_n / k_s [-]
  double gap_ratio = 0.0;      ///< of the MEAN radius [-]
  double radius_factor = 1.0;  ///< PFC fj_rmul [-]
};

/// A phase under a law of core/network/contact_law.hpp, as contact_law_io reads it: the law and
/// the phase's material in dempc's terms (yade_cohfrict: young = E_star, poisson = 1/K_star;
/// lammps_bpm_rotational: lammps_bond_coeff gives Kr Ks Kt Kb).
struct LawPhase {
  ContactLaw law;
  BondMaterial material;
};

struct ExportPhase {
  std::string table, name;
  std::string law;  ///< "flat_joint", "yade_cohfrict" or "lammps_bpm_rotational"
  std::optional<FlatJointLaw> flat_joint;
  std::optional<LawPhase> yade_cohfrict;  ///< Yade 2023.02a CohFrictMat + CohFrictPhys
  std::optional<LawPhase> lammps_bpm;     ///< LAMMPS (>= 4 May 2022) bond_style bpm/rotational
  double E_target = 0.0, nu_target = 0.0;        ///< the calibration's targets [Pa, -]
  std::optional<PackingSpec> generated_packing;  ///< when the table's packing was generated
  std::string packing_file;  ///< when it came from a file: the path the table records
  std::string packing_hash;  ///< packing_content_hash of it, when the table records one
};

/// Reads phase `name` of the table at `path`: its "law" block {"name", "parameters"} (the layout
/// of calibrate --law; yade_cohfrict and lammps_bpm_rotational by contact_law_io, against the
/// "local" row when there is one), or, without one, its "local" block as the flat joint. Only
/// the keys export needs are read here; the lead unifies this with calibration_table_io at merge.
/// @throws InputError naming the table, the phase and the key for a missing phase, an unknown
/// law, or a parameter missing, unknown or out of range.
ExportPhase read_export_phase(const std::string& path, const std::string& name);

}  // namespace dem::app
