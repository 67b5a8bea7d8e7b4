// Reading phase target files.
// SPDX-License-Identifier: MIT
#include "calibrate/phase_targets_io.hpp"

#include <nlohmann/json.hpp>
#include <set>

#include "core/error.hpp"
#include "core/io/contact_law_io.hpp"
#include "core/io/json_fields.hpp"

namespace dem::calibrate {

CalibrationOptions options_for(const PhaseTarget& phase, CalibrationOptions base) {
  if (phase.gap_ratio) {
    base.gap_mode = GapMode::fixed;
    base.gap_ratio = *phase.gap_ratio;
  } else if (phase.coordination) {
    base.gap_mode = GapMode::coordination;
    base.coordination = *phase.coordination;
  } else if (phase.is_free_gap) {
    base.gap_mode = GapMode::free;
  }
  if (phase.modulus_ratio) base.modulus_ratio = *phase.modulus_ratio;
  return base;
}

std::vector<PhaseTarget> parse_phase_targets(const std::string& text, const std::string& source) {
  const nlohmann::json doc = parse_json_text(text, source);
  JsonFields f(doc, source);
  f.expect("format", "dempc-phases");
  f.integer("version", 1, 1);
  f.expect("units", "SI");
  const nlohmann::json& phases = f.member("phases");
  f.finish();
  if (!phases.is_array() || phases.empty()) {
    throw InputError(f.path("phases") + " must be a non-empty array");
  }
  std::vector<PhaseTarget> out;
  std::set<std::string> names;
  for (std::size_t k = 0; k < phases.size(); ++k) {
    JsonFields p(phases[k], f.path("phases") + "[" + std::to_string(k) + "]");
    PhaseTarget t;
    t.target.name = p.text("name");
    if (t.target.name.empty()) throw InputError(p.path("name") + " must not be empty");
    if (!names.insert(t.target.name).second) {
      throw InputError(p.path("name") + " \"" + t.target.name + "\" appears twice");
    }
    t.target.E = p.number("E", ranges::kYoungModulus);
    t.target.nu = p.number("nu", ranges::kPoissonRatio);
    int choices = 0;
    if (p.has("gap_ratio")) {
      t.gap_ratio = p.number("gap_ratio", ranges::kGapRatio);
      ++choices;
    }
    if (p.has("coordination")) {
      t.coordination = p.number("coordination", ranges::kCoordination);
      ++choices;
    }
    t.is_free_gap = p.flag_or("free_gap", false);
    if (t.is_free_gap) ++choices;
    if (p.has("modulus_ratio")) t.modulus_ratio = p.number("modulus_ratio", ranges::kModulusRatio);
    if (p.has("law")) t.law = read_named_law(p.member("law"), p.path("law"));
    if (choices > 1) {
      throw InputError(p.path("gap_ratio") +
                       ": give at most one of gap_ratio, coordination and free_gap");
    }
    p.finish();
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<PhaseTarget> load_phase_targets(const std::string& path) {
  return parse_phase_targets(read_text_file(path), path);
}

}  // namespace dem::calibrate
