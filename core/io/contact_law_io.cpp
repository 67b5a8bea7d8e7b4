// Contact laws to and from JSON.
// SPDX-License-Identifier: MIT
#include "core/io/contact_law_io.hpp"

#include "core/error.hpp"

namespace dem {
namespace {

constexpr double kHuge = 1e300;

// The per-phase keys of a table row must be the ones its material gives, bit for bit.
void expect_equal(JsonFields& f, const std::string& key, double expected) {
  const double value = f.number(key, -kHuge, kHuge);
  if (value != expected) {
    throw InputError(f.path(key) + " = " + shown(nlohmann::json(value)) +
                     " disagrees with the row's local parameters (" +
                     shown(nlohmann::json(expected)) + "): the table was edited by hand");
  }
}

// Kb_per_Kr or Kt_per_Ks of a block that carries its own per-phase keys: the ratio, or LAMMPS'
// value itself (Kb = ratio Kr with `base` = Kr); given both, they must agree.
double ratio_or_value(JsonFields& k, const char* ratio_key, const char* value_key, double base) {
  if (!k.has(ratio_key)) return k.number(value_key, 0.0, kHuge) / base;
  const double ratio = k.number(ratio_key, 0.0, kHuge);
  if (k.has(value_key)) expect_equal(k, value_key, ratio * base);
  return ratio;
}

// The common keys of `law` (named already) from `k`; with `row`, the row's per-phase keys too.
// `block`: the per-phase material a hand-written block gave (read_law_block), whose LAMMPS Kt,
// Kb may stand for the ratios.
void read_law_keys(JsonFields& k, ContactLaw& law, const BondMaterial* row,
                   const BondMaterial* block = nullptr) {
  switch (law.name) {
    case ContactLawName::flat_joint:
      if (row) {
        expect_equal(k, "E_star", row->E_star);
        expect_equal(k, "K_star", row->K_star);
        expect_equal(k, "radius_factor", row->radius_factor);
      }
      return;
    case ContactLawName::yade_cohfrict:
      law.alpha_kr = k.number_or("alphaKr", law.alpha_kr, 0.0, kHuge);
      law.alpha_ktw = k.number_or("alphaKtw", law.alpha_ktw, 0.0, kHuge);
      law.interaction_detection_factor = k.number_or(
          "interactionDetectionFactor", law.interaction_detection_factor, 1.0, kHuge);
      law.avoid_granular_ratcheting =
          k.flag_or("avoidGranularRatcheting", law.avoid_granular_ratcheting);
      if (row) {
        expect_equal(k, "young", row->E_star);
        expect_equal(k, "poisson", 1.0 / row->K_star);
      }
      return;
    case ContactLawName::lammps_bpm_rotational:
      if (block) {
        law.Kb_per_Kr = ratio_or_value(k, "Kb_per_Kr", "Kb", block->E_star);
        law.Kt_per_Ks = ratio_or_value(k, "Kt_per_Ks", "Kt", block->E_star / block->K_star);
      } else {
        law.Kb_per_Kr = k.number("Kb_per_Kr", 0.0, kHuge);
        law.Kt_per_Ks = k.number("Kt_per_Ks", 0.0, kHuge);
      }
      law.normalize = k.flag_or("normalize", law.normalize);
      law.r_min = k.number("rmin", 0.0, kHuge);
      law.r_max = k.number("rmax", 0.0, kHuge);
      if (row) {
        const LammpsBondCoeff c = lammps_bond_coeff(law, *row);
        expect_equal(k, "Kr", c.Kr);
        expect_equal(k, "Ks", c.Ks);
        expect_equal(k, "Kt", c.Kt);
        expect_equal(k, "Kb", c.Kb);
      }
      return;
  }
}

}  // namespace

ContactLaw read_contact_law(const nlohmann::json& object, const std::string& where) {
  JsonFields f(object, where);
  ContactLaw law;
  law.name = contact_law_name_from_string(f.text("name"), f.path("name"));
  read_law_keys(f, law, nullptr);
  f.finish();
  validate(law, where);
  return law;
}

ContactLaw read_named_law(const nlohmann::json& object, const std::string& where) {
  JsonFields f(object, where);
  ContactLaw law;
  law.name = contact_law_name_from_string(f.text("name"), f.path("name"));
  const nlohmann::json none = nlohmann::json::object();
  JsonFields p(f.has("parameters") ? f.member("parameters") : none, f.path("parameters"));
  read_law_keys(p, law, nullptr);
  p.finish();
  f.finish();
  validate(law, f.path("parameters"));
  return law;
}

ContactLaw read_table_law(const nlohmann::json& object, const std::string& where,
                          const BondMaterial& material) {
  JsonFields f(object, where);
  ContactLaw law;
  law.name = contact_law_name_from_string(f.text("name"), f.path("name"));
  JsonFields p(f.member("parameters"), f.path("parameters"));
  read_law_keys(p, law, &material);
  p.finish();
  f.finish();
  validate(law, f.path("parameters"));
  return law;
}

ContactLaw read_law_block(const nlohmann::json& object, const std::string& where,
                          BondMaterial& material) {
  JsonFields f(object, where);
  ContactLaw law;
  law.name = contact_law_name_from_string(f.text("name"), f.path("name"));
  // A Yade user's own law: Yade's default kinematics when the key is absent, as export has
  // always read these blocks (scenes and calibrate rows keep dempc's default, false).
  law.avoid_granular_ratcheting = true;
  JsonFields p(f.member("parameters"), f.path("parameters"));
  material = read_law_material(p, law);
  read_law_keys(p, law, nullptr, &material);
  p.finish();
  f.finish();
  validate(law, f.path("parameters"));
  return law;
}

BondMaterial read_law_material(JsonFields& f, const ContactLaw& law) {
  BondMaterial m;
  switch (law.name) {
    case ContactLawName::flat_joint:
      m.E_star = f.number("E_star", ranges::kBondModulus);
      m.K_star = f.number("K_star", ranges::kStiffnessRatio);
      m.radius_factor = f.number_or("radius_factor", 1.0, 1e-6, 1.0);
      break;
    case ContactLawName::yade_cohfrict:
      m.E_star = f.number("young", ranges::kBondModulus);
      m.K_star = 1.0 / f.number("poisson", 1e-6, 1e6);
      break;
    case ContactLawName::lammps_bpm_rotational: {
      m.E_star = f.number("Kr", ranges::kBondModulus);
      m.K_star = m.E_star / f.number("Ks", ranges::kBondModulus);
      break;
    }
  }
  return m;
}

nlohmann::json law_json(const ContactLaw& law, const BondMaterial& material) {
  nlohmann::json p = nlohmann::json::object();
  switch (law.name) {
    case ContactLawName::flat_joint:
      p["E_star"] = material.E_star;
      p["K_star"] = material.K_star;
      p["radius_factor"] = material.radius_factor;
      break;
    case ContactLawName::yade_cohfrict:
      p["young"] = material.E_star;
      p["poisson"] = 1.0 / material.K_star;
      p["alphaKr"] = law.alpha_kr;
      p["alphaKtw"] = law.alpha_ktw;
      p["interactionDetectionFactor"] = law.interaction_detection_factor;
      p["avoidGranularRatcheting"] = law.avoid_granular_ratcheting;
      break;
    case ContactLawName::lammps_bpm_rotational: {
      const LammpsBondCoeff c = lammps_bond_coeff(law, material);
      p["Kr"] = c.Kr;
      p["Ks"] = c.Ks;
      p["Kt"] = c.Kt;
      p["Kb"] = c.Kb;
      p["Kb_per_Kr"] = law.Kb_per_Kr;
      p["Kt_per_Ks"] = law.Kt_per_Ks;
      p["normalize"] = law.normalize;
      p["rmin"] = law.r_min;
      p["rmax"] = law.r_max;
      break;
    }
  }
  return {{"name", to_string(law.name)}, {"parameters", p}};
}

}  // namespace dem
