// The contact laws' stiffness formulas and installation rules (sources in README "Contact laws").
// SPDX-License-Identifier: MIT
#include "core/network/contact_law.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/network/bond_network.hpp"
#include "core/packing/packing.hpp"

namespace dem {
namespace {

// 2 a b / (a + b): Yade's combination of the two spheres' E R, E R v and alphas.
double harmonic(double a, double b) { return a + b > 0.0 ? 2.0 * a * b / (a + b) : 0.0; }

std::string exact_text(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

}  // namespace

std::string to_string(ContactLawName name) {
  switch (name) {
    case ContactLawName::flat_joint:
      return "flat_joint";
    case ContactLawName::yade_cohfrict:
      return "yade_cohfrict";
    case ContactLawName::lammps_bpm_rotational:
      return "lammps_bpm_rotational";
  }
  return "unknown";
}

ContactLawName contact_law_name_from_string(const std::string& name, const std::string& field) {
  for (ContactLawName n : {ContactLawName::flat_joint, ContactLawName::yade_cohfrict,
                           ContactLawName::lammps_bpm_rotational}) {
    if (name == to_string(n)) return n;
  }
  throw InputError(field + ": unknown contact law \"" + name +
                   "\" (allowed: \"flat_joint\", \"yade_cohfrict\", \"lammps_bpm_rotational\")");
}

void validate(const ContactLaw& law, const std::string& field) {
  auto fail = [&](const char* key, double value, const char* range) {
    std::ostringstream msg;
    msg << field << "." << key << " must be " << range << ", got " << value;
    throw InputError(msg.str());
  };
  auto finite_at_least = [&](const char* key, double value, double min, const char* range) {
    if (!(value >= min) || !std::isfinite(value)) fail(key, value, range);
  };
  switch (law.name) {
    case ContactLawName::flat_joint:
      return;
    case ContactLawName::yade_cohfrict:
      finite_at_least("alphaKr", law.alpha_kr, 0.0, "a finite number >= 0");
      finite_at_least("alphaKtw", law.alpha_ktw, 0.0, "a finite number >= 0");
      finite_at_least("interactionDetectionFactor", law.interaction_detection_factor, 1.0,
                      "a finite factor >= 1");
      return;
    case ContactLawName::lammps_bpm_rotational:
      finite_at_least("Kb_per_Kr", law.Kb_per_Kr, 0.0, "a finite ratio >= 0 [m^2, normalize: m]");
      finite_at_least("Kt_per_Ks", law.Kt_per_Ks, 0.0, "a finite ratio >= 0 [m^2, normalize: m]");
      finite_at_least("rmin", law.r_min, 0.0, "a finite distance >= 0 m");
      if (!(law.r_max > law.r_min) || !std::isfinite(law.r_max)) {
        fail("rmax", law.r_max, "a finite distance > rmin m");
      }
      return;
  }
}

std::string key_text(const ContactLaw& law) {
  std::ostringstream s;
  s << "law=" << to_string(law.name);
  if (law.name == ContactLawName::yade_cohfrict) {
    s << " alphaKr=" << exact_text(law.alpha_kr) << " alphaKtw=" << exact_text(law.alpha_ktw)
      << " interactionDetectionFactor=" << exact_text(law.interaction_detection_factor)
      << " avoidGranularRatcheting=" << law.avoid_granular_ratcheting;
  } else if (law.name == ContactLawName::lammps_bpm_rotational) {
    s << " Kb_per_Kr=" << exact_text(law.Kb_per_Kr) << " Kt_per_Ks=" << exact_text(law.Kt_per_Ks)
      << " normalize=" << law.normalize << " rmin=" << exact_text(law.r_min)
      << " rmax=" << exact_text(law.r_max);
  }
  return s.str();
}

Bond law_bond(const ContactLaw& law, double r1, const BondMaterial& m1, double r2,
              const BondMaterial& m2, double length) {
  Bond b;
  switch (law.name) {
    case ContactLawName::flat_joint:
      return flat_joint_bond(r1, m1, r2, m2);
    case ContactLawName::yade_cohfrict: {
      const double poisson1 = 1.0 / m1.K_star, poisson2 = 1.0 / m2.K_star;
      b.normal = harmonic(m1.E_star * r1, m2.E_star * r2);
      b.shear = harmonic(m1.E_star * r1 * poisson1, m2.E_star * r2 * poisson2);
      b.bending = law.alpha_kr * b.shear * r1 * r2;
      b.twisting = law.alpha_ktw * b.shear * r1 * r2;
      return b;
    }
    case ContactLawName::lammps_bpm_rotational: {
      // One material: Kr and Ks as given; two: their half-springs in series.
      const bool is_one = m1.E_star == m2.E_star && m1.K_star == m2.K_star;
      const double Kr = is_one ? m1.E_star : 1.0 / (0.5 / m1.E_star + 0.5 / m2.E_star);
      const double Ks = is_one ? m1.E_star / m1.K_star
                               : 1.0 / (0.5 * m1.K_star / m1.E_star + 0.5 * m2.K_star / m2.E_star);
      const double per_length = law.normalize ? 1.0 / length : 1.0;
      b.normal = Kr * per_length;
      b.shear = Ks * per_length;
      b.bending = law.Kb_per_Kr * Kr;
      b.twisting = law.Kt_per_Ks * Ks;
      return b;
    }
  }
  return b;
}

LammpsBondCoeff lammps_bond_coeff(const ContactLaw& law, const BondMaterial& material) {
  LammpsBondCoeff c;
  c.Kr = material.E_star;
  c.Ks = material.E_star / material.K_star;
  c.Kt = law.Kt_per_Ks * c.Ks;
  c.Kb = law.Kb_per_Kr * c.Kr;
  return c;
}

ContactPoint contact_point(const ContactLaw& law) {
  return law.name == ContactLawName::lammps_bpm_rotational ? ContactPoint::bond_midpoint
                                                           : ContactPoint::mid_gap;
}

bool is_bonded(const ContactLaw& law, double r1, double r2, double length,
               double flat_joint_max_gap) {
  switch (law.name) {
    case ContactLawName::flat_joint:
      return length - r1 - r2 <= flat_joint_max_gap;
    case ContactLawName::yade_cohfrict:
      return length <= law.interaction_detection_factor * (r1 + r2);
    case ContactLawName::lammps_bpm_rotational:
      return length >= law.r_min && length <= law.r_max;
  }
  return false;
}

double search_gap(const ContactLaw& law, double r_small, double r_large,
                  double flat_joint_max_gap) {
  switch (law.name) {
    case ContactLawName::flat_joint:
      return flat_joint_max_gap;
    case ContactLawName::yade_cohfrict:
      return (law.interaction_detection_factor - 1.0) * 2.0 * r_large;
    case ContactLawName::lammps_bpm_rotational:
      return law.r_max - 2.0 * r_small;
  }
  return 0.0;
}

std::vector<double> bond_lengths(const Packing& packing, const std::vector<Bond>& bonds) {
  std::vector<double> length(bonds.size());
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const Bond& b = bonds[k];
    length[k] = packing.cell.branch(packing.x[b.i], packing.x[b.j], b.image).norm();
  }
  return length;
}

}  // namespace dem
