// The JSON form of a contact law, shared by scenes, calibration tables and the command line.
// SPDX-License-Identifier: MIT
#pragma once
#include <nlohmann/json.hpp>

#include "core/io/json_fields.hpp"
#include "core/network/bond_material.hpp"
#include "core/network/contact_law.hpp"

namespace dem {

/// Reads a law object of a scene or the command line: "name" and the law's common keys
/// (data/README.md "Contact laws"):
///   yade_cohfrict: "alphaKr", "alphaKtw", "interactionDetectionFactor",
///                  "avoidGranularRatcheting" (defaults as ContactLaw);
///   lammps_bpm_rotational: "Kb_per_Kr", "Kt_per_Ks", "rmin", "rmax" (required), "normalize".
/// `where` names the object in messages (e.g. "scene.json: law").
/// @throws InputError naming the key and the allowed range; an unknown key is refused.
ContactLaw read_contact_law(const nlohmann::json& object, const std::string& where);

/// Reads a {"name", "parameters"} block holding the law's common keys only (read_contact_law's,
/// e.g. a phase's "law" in a phases file): the table's layout without per-phase keys, the same
/// keys as --law-parameters. "parameters" may be left out when the law needs none.
/// @throws InputError naming the key (e.g. "p.json: phases[1].law.parameters.rmax").
ContactLaw read_named_law(const nlohmann::json& object, const std::string& where);

/// Reads the law_json() form of a table row: {"name", "parameters"}. The per-phase keys
/// (young, poisson; Kr, Ks, Kt, Kb; E_star, K_star, radius_factor) must agree exactly with the
/// row's `material`.
ContactLaw read_table_law(const nlohmann::json& object, const std::string& where,
                          const BondMaterial& material);

/// Reads a {"name", "parameters"} block that carries its per-phase keys itself (a table without
/// a "local" row, e.g. a Yade user's law written by hand): the law, and its per-phase keys
/// (read_law_material's) into `material`. "avoidGranularRatcheting" defaults to true here
/// (Yade's default, as export read such blocks before), false elsewhere (ContactLaw). A LAMMPS
/// block may give bond_coeff's Kt and Kb in place of Kt_per_Ks and Kb_per_Kr (with both, they
/// must agree exactly).
ContactLaw read_law_block(const nlohmann::json& object, const std::string& where,
                          BondMaterial& material);

/// A material of a scene under `law`, in the law's own names: flat_joint "E_star", "K_star",
/// "radius_factor"; yade_cohfrict "young" [Pa], "poisson" (ks/kn) [-]; lammps_bpm_rotational
/// "Kr" [N/m, normalize: N], "Ks" (same unit).
BondMaterial read_law_material(JsonFields& f, const ContactLaw& law);

/// {"name": ..., "parameters": {...}}: the law and one phase's material under the target code's
/// names: yade_cohfrict young, poisson, alphaKr, alphaKtw, interactionDetectionFactor,
/// avoidGranularRatcheting; lammps_bpm_rotational Kr, Ks, Kt, Kb, Kb_per_Kr, Kt_per_Ks,
/// normalize, rmin, rmax; flat_joint E_star, K_star, radius_factor.
nlohmann::json law_json(const ContactLaw& law, const BondMaterial& material);

}  // namespace dem
