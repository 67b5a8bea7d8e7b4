// One batch phase as JSON: the fields of BatchPhase, the calibration through the table format.
// SPDX-License-Identifier: MIT
#include "calibrate/batch_phase_io.hpp"

#include <limits>
#include <nlohmann/json.hpp>

#include "calibrate/calibration_table_io.hpp"
#include "core/io/json_fields.hpp"

namespace dem::calibrate {

std::string batch_phase_to_json(const BatchPhase& p) {
  nlohmann::json doc = {{"name", p.name},
                        {"method", p.method},
                        {"surrogate_K_star", p.surrogate_K_star},
                        {"surrogate_gap_ratio", p.surrogate_gap_ratio},
                        {"surrogate_E_star", p.surrogate_E_star},
                        {"surrogate_nu_miss", p.surrogate_nu_miss},
                        {"dem_runs", p.dem_runs},
                        {"seconds", p.seconds},
                        {"error", p.error},
                        {"calibration", nullptr}};
  if (p.calibration)
    doc["calibration"] = calibration_table_json(CalibrationTable{{*p.calibration}});
  return doc.dump();
}

BatchPhase batch_phase_from_json(const std::string& text) {
  const nlohmann::json doc = parse_json_text(text, "batch phase");
  JsonFields f(doc, "batch phase");
  const double big = std::numeric_limits<double>::max();
  BatchPhase p;
  p.name = f.text("name");
  p.method = f.text("method");
  p.surrogate_K_star = f.number("surrogate_K_star", -big, big);
  p.surrogate_gap_ratio = f.number("surrogate_gap_ratio", -big, big);
  p.surrogate_E_star = f.number("surrogate_E_star", -big, big);
  p.surrogate_nu_miss = f.number("surrogate_nu_miss", -big, big);
  p.dem_runs = f.integer("dem_runs", 0, std::numeric_limits<int>::max());
  p.seconds = f.number("seconds", 0.0, big);
  p.error = f.text("error");
  if (!f.member("calibration").is_null()) {
    p.calibration =
        parse_calibration_table(f.text("calibration"), "batch phase " + p.name).phases.at(0);
  }
  f.finish();
  return p;
}

}  // namespace dem::calibrate
