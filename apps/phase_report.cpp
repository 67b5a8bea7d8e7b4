// Human-readable lines about calibrated phases.
// SPDX-License-Identifier: MIT
#include "apps/phase_report.hpp"

#include <cstdio>

#include "core/io/contact_law_io.hpp"

namespace dem::app {

void print_phase(const calibrate::PhaseCalibration& p, std::ostream& os) {
  char line[512];
  std::snprintf(line, sizeof line,
                "%s: E* = %.5g GPa, K* = %.5g, lambda = %.3g, gap ratio %.4g of the mean radius "
                "(%s), coordination %.3f\n"
                "  achieved (lab-test means, verification run): E = %.5f GPa (rel. error %+.1e), "
                "nu = %.6f (error %+.1e), G = %.5f GPa\n"
                "  %d DEM evaluations (%d computed, %d from cache), %.2f s%s\n",
                p.name.c_str(), p.material.E_star / 1e9, p.material.K_star,
                p.material.radius_factor, p.gap_ratio, p.gap_mode.c_str(), p.coordination,
                p.E / 1e9, p.E_error, p.nu, p.nu_error, p.G / 1e9, p.evaluations, p.computed,
                p.cache_hits, p.wall_seconds, p.is_converged ? "" : "  ** NOT within tolerance **");
  os << line;
  if (p.material.K_star < 1.0) {
    os << "  note: K* < 1, shear stiffer than normal (k_s = k_n / K* > k_n, as PFC's kratio "
          "allows)\n";
  }
  if (p.law.name != ContactLawName::flat_joint) {
    // E* and K* above are the law's modulus and k_n/k_s; here in the target code's names.
    const nlohmann::json law = law_json(p.law, p.material);
    os << "  law " << law.at("name").get<std::string>() << ": " << law.at("parameters").dump()
       << "\n";
  }
}

}  // namespace dem::app
