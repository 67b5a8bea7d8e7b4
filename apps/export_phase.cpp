// Reads the law block of one phase of a calibration table for `dempc export`.
// SPDX-License-Identifier: MIT
#include "apps/export_phase.hpp"

#include "core/error.hpp"
#include "core/io/contact_law_io.hpp"
#include "core/io/json_fields.hpp"
#include "core/io/value_range.hpp"

namespace dem::app {
namespace {

constexpr double kHuge = 1e300;

FlatJointLaw flat_joint_law(JsonFields f) {
  FlatJointLaw law;
  law.E_star = f.number("E_star", 1e-300, kHuge);
  law.K_star = f.number("K_star", 1e-3, 1e6);
  law.gap_ratio = f.number("gap_ratio", 0.0, 10.0);
  law.radius_factor = f.number_or("radius_factor", 1.0, 1e-3, 10.0);
  f.text_or("interface_rule", "matrix");  // one phase is exported: no interfaces
  f.finish();
  return law;
}

// With a "local" row (calibrate --law) the law block must agree with it; a table written by
// hand carries the per-phase keys in the law block only.
LawPhase law_phase(JsonFields& phase, const std::string& where) {
  LawPhase out;
  if (phase.has("local")) {
    JsonFields local(phase.member("local"), where + ".local");
    out.material.E_star = local.number("E_star", ranges::kBondModulus);
    out.material.K_star = local.number("K_star", ranges::kStiffnessRatio);
    out.material.radius_factor = local.number_or("radius_factor", 1.0, 1e-6, 1.0);
    out.law = read_table_law(phase.member("law"), where + ".law", out.material);
  } else {
    out.law = read_law_block(phase.member("law"), where + ".law", out.material);
  }
  return out;
}

}  // namespace

ExportPhase read_export_phase(const std::string& path, const std::string& name) {
  const nlohmann::json doc = read_json_file(path);
  JsonFields table(doc, path);
  table.expect("format", "dempc-calibration");
  const nlohmann::json& phases = table.member("phases");
  if (!phases.is_array()) throw InputError(path + ": phases must be an array");
  const nlohmann::json* found = nullptr;
  for (const nlohmann::json& p : phases)
    if (p.is_object() && p.value("name", "") == name) found = &p;
  if (!found) throw InputError(path + ": no phase named \"" + name + "\" (dempc table list)");
  const std::string where = path + ": phase " + name;
  ExportPhase out;
  out.table = path;
  out.name = name;
  JsonFields phase(*found, where);
  JsonFields targets(phase.member("targets"), where + ".targets");
  out.E_target = targets.number("E", 1e-300, kHuge);
  out.nu_target = targets.number("nu", -1.0, 0.5);
  if (phase.has("law")) {
    JsonFields law(phase.member("law"), where + ".law");
    const ContactLawName name = contact_law_name_from_string(law.text("name"), law.path("name"));
    out.law = to_string(name);
    if (name == ContactLawName::yade_cohfrict) {
      out.yade_cohfrict = law_phase(phase, where);
    } else if (name == ContactLawName::lammps_bpm_rotational) {
      out.lammps_bpm = law_phase(phase, where);
    } else {
      out.flat_joint =
          flat_joint_law(JsonFields(law.member("parameters"), law.path("parameters")));
    }
  } else {
    out.law = "flat_joint";
    out.flat_joint = flat_joint_law(JsonFields(phase.member("local"), where + ".local"));
  }
  if (phase.has("packing")) {
    const nlohmann::json& p = phase.member("packing");
    if (!p.is_object()) throw InputError(where + ".packing must be an object");
    const std::string origin = p.value("origin", "");
    if (p.contains("content_hash") && p["content_hash"].is_string())
      out.packing_hash = p["content_hash"].get<std::string>();
    if (origin == "file" && p.contains("file") && p["file"].is_string())
      out.packing_file = p["file"].get<std::string>();
    if (origin == "generated" || origin == "packing-cache") {
      JsonFields spec(p, where + ".packing");
      PackingSpec s;
      s.particles = static_cast<std::size_t>(spec.integer("particles", 1, 100000000));
      s.mean_radius = spec.number("mean_radius", 1e-300, kHuge);
      s.radius_ratio = spec.number("radius_ratio", 1.0, 100.0);
      s.packing_fraction = spec.number("packing_fraction", 0.01, 0.75);
      s.seed = static_cast<std::uint64_t>(spec.integer("seed", 0, INT64_MAX));
      out.generated_packing = s;
    }
  }
  return out;
}

}  // namespace dem::app
