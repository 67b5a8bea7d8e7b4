// JSON form of an evaluation, as stored in the run cache.
// SPDX-License-Identifier: MIT
#include <nlohmann/json.hpp>

#include "calibrate/evaluation.hpp"
#include "core/error.hpp"
#include "core/io/json_fields.hpp"

namespace dem::calibrate {

std::string to_string(LoadCases cases) { return cases == LoadCases::all ? "all" : "normal"; }

std::string evaluation_to_json(const Evaluation& e) {
  nlohmann::json C = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < 6; ++j) row.push_back(e.C(i, j));
    C.push_back(row);
  }
  const nlohmann::json doc = {{"format", "dempc-evaluation"},
                              {"version", kEvaluationFormat},
                              {"E_star", e.point.material.E_star},
                              {"K_star", e.point.material.K_star},
                              {"radius_factor", e.point.material.radius_factor},
                              {"gap_ratio", e.point.gap_ratio},
                              {"interface_rule", dem::to_string(e.point.interface_rule)},
                              {"cases", to_string(e.point.cases)},
                              {"C", C},
                              {"E", e.E},
                              {"nu", e.nu},
                              {"G", e.G},
                              {"coordination", e.coordination},
                              {"bonds", e.bonds},
                              {"loaded_bonds", e.loaded_bonds},
                              {"iterations", e.iterations},
                              {"converged", e.is_converged},
                              {"estimated_error", e.estimated_error},
                              {"seconds", e.seconds}};
  // nlohmann writes doubles with 17 significant digits: they read back bit for bit.
  return doc.dump();
}

Evaluation evaluation_from_json(const std::string& text) {
  const nlohmann::json doc = parse_json_text(text, "evaluation");
  JsonFields f(doc, "evaluation");
  f.expect("format", "dempc-evaluation");
  f.integer("version", kEvaluationFormat, kEvaluationFormat);
  Evaluation e;
  const double big = 1e300;
  e.point.material.E_star = f.number("E_star", 0.0, big);
  e.point.material.K_star = f.number("K_star", 0.0, big);
  e.point.material.radius_factor = f.number("radius_factor", 0.0, 1.0);
  e.point.gap_ratio = f.number("gap_ratio", 0.0, big);
  e.point.interface_rule =
      interface_rule_from_string(f.text("interface_rule"), f.path("interface_rule"));
  const std::string cases = f.text("cases");
  if (cases != "all" && cases != "normal") {
    throw InputError(f.path("cases") + " must be \"all\" or \"normal\", got \"" + cases + "\"");
  }
  e.point.cases = cases == "all" ? LoadCases::all : LoadCases::normal;
  const nlohmann::json& C = f.member("C");
  if (!C.is_array() || C.size() != 6) throw InputError(f.path("C") + " must be a 6x6 array");
  for (int i = 0; i < 6; ++i) {
    if (!C[i].is_array() || C[i].size() != 6) throw InputError(f.path("C") + " must be 6x6");
    for (int j = 0; j < 6; ++j) {
      if (!C[i][j].is_number()) throw InputError(f.path("C") + " must hold numbers");
      e.C(i, j) = C[i][j].get<double>();
    }
  }
  if (!e.C.allFinite()) throw InputError(f.path("C") + " must be finite");
  e.E = f.number("E", 0.0, big);
  e.nu = f.number("nu", -1.0, 0.5);
  e.G = f.number("G", 0.0, big);
  e.coordination = f.number("coordination", 0.0, big);
  e.bonds = static_cast<std::size_t>(f.integer("bonds", 0, INT64_MAX));
  e.loaded_bonds = static_cast<std::size_t>(f.integer("loaded_bonds", 0, INT64_MAX));
  e.iterations = static_cast<int>(f.integer("iterations", 0, INT32_MAX));
  e.is_converged = f.flag_or("converged", false);
  e.estimated_error = f.number("estimated_error", 0.0, big);
  e.seconds = f.number("seconds", 0.0, big);
  f.finish();
  return e;
}

}  // namespace dem::calibrate
