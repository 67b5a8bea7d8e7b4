// Validation and naming of bond materials and interface rules.
// SPDX-License-Identifier: MIT
#include "core/network/bond_material.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace dem {

std::string to_string(InterfaceRule rule) {
  switch (rule) {
    case InterfaceRule::matrix:
      return "matrix";
    case InterfaceRule::series:
      return "series";
    case InterfaceRule::split:
      return "split";
    case InterfaceRule::majority:
      return "majority";
  }
  return "unknown";
}

InterfaceRule interface_rule_from_string(const std::string& name, const std::string& field) {
  if (name == "matrix") return InterfaceRule::matrix;
  if (name == "series") return InterfaceRule::series;
  if (name == "split") return InterfaceRule::split;
  if (name == "majority") return InterfaceRule::majority;
  throw InputError(field + ": unknown interface rule \"" + name +
                   "\" (allowed: \"matrix\", \"series\", \"split\", \"majority\")");
}

bool needs_geometry(InterfaceRule rule) {
  return rule == InterfaceRule::split || rule == InterfaceRule::majority;
}

void validate(const BondMaterial& material, const std::string& field) {
  auto fail = [&](const char* key, double value, const char* range) {
    std::ostringstream msg;
    msg << field << "." << key << " must be " << range << ", got " << value;
    throw InputError(msg.str());
  };
  if (!(material.E_star > 0.0) || !std::isfinite(material.E_star)) {
    fail("E_star", material.E_star, "a finite modulus > 0 Pa");
  }
  if (!(material.K_star > 0.0) || !std::isfinite(material.K_star)) {
    fail("K_star", material.K_star, "a finite ratio > 0");
  }
  if (!(material.radius_factor > 0.0) || !(material.radius_factor <= 1.0)) {
    fail("radius_factor", material.radius_factor, "in (0, 1]");
  }
}

}  // namespace dem
