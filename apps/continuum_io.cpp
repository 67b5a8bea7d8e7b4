// Writing and reading continuum tables, every key checked on load.
// SPDX-License-Identifier: MIT
#include "apps/continuum_io.hpp"

#include <cmath>

#include "apps/report.hpp"
#include "core/error.hpp"
#include "core/io/json_fields.hpp"

namespace dem::app {
namespace {

const char* kDefinitions =
    "Effective stiffness of the continuum cell (the RVE's inclusion geometry, each phase "
    "isotropic with its target E and nu) by FFT-Galerkin on voxel images with composite voxels; "
    "C: first-order Richardson extrapolation of the two finest resolutions (Voigt order 11, 22, "
    "33, 23, 13, 12, engineering shear), C_finest: the finest resolution, extrapolation_step: "
    "the largest relative change of the cubic means C11, C12, C44 from C_finest to C.";

Matrix6d matrix_from(const nlohmann::json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 6) {
    throw InputError(where + " must be a 6x6 array of numbers [GPa], got " + shown(value));
  }
  Matrix6d C;
  for (int i = 0; i < 6; ++i) {
    const nlohmann::json& row = value[i];
    if (!row.is_array() || row.size() != 6) {
      throw InputError(where + "[" + std::to_string(i) + "] must be 6 numbers, got " + shown(row));
    }
    for (int j = 0; j < 6; ++j) {
      if (!row[j].is_number() || !std::isfinite(row[j].get<double>()) ||
          std::abs(row[j].get<double>()) > 1e4) {
        throw InputError(where + "[" + std::to_string(i) + "][" + std::to_string(j) +
                         "] must be a number in [-1e4, 1e4] GPa, got " + shown(row[j]));
      }
      C(i, j) = row[j].get<double>() * 1e9;
    }
  }
  return C;
}

nlohmann::json phase_json(const IsotropicModuli& m) { return {{"E_GPa", m.E / 1e9}, {"nu", m.nu}}; }

IsotropicModuli phase_from(JsonFields& parent, const std::string& key) {
  JsonFields f(parent.member(key), parent.path(key));
  const double E = f.number("E_GPa", 1e-6, 1e4) * 1e9;
  const double nu = f.number("nu", -0.999, 0.4999);
  f.finish();
  return from_bulk_shear(E / (3.0 * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu)));
}

}  // namespace

const ContinuumPoint* ContinuumSeries::at(double fraction) const {
  for (const ContinuumPoint& p : points)
    if (std::abs(p.fraction - fraction) <= 1e-9) return &p;
  return nullptr;
}

nlohmann::json continuum_estimate_json(const ContinuumEstimate& e) {
  nlohmann::json solutions = nlohmann::json::array();
  for (const ContinuumSolution& s : e.solutions) {
    const Eigen::Vector3d c = cubic_means(s.C) / 1e9;
    solutions.push_back({{"resolution", s.resolution},
                         {"C11_GPa", c[0]},
                         {"C12_GPa", c[1]},
                         {"C44_GPa", c[2]},
                         {"voxel_fraction", s.voxel_fraction},
                         {"composite_voxels", s.composite_voxels},
                         {"iterations", s.iterations},
                         {"seconds", s.seconds}});
  }
  const Eigen::Vector3d c = cubic_means(e.C) / 1e9;
  return {{"scheme", to_string(e.scheme)},
          {"solutions", solutions},
          {"C_GPa", matrix_json(e.C / 1e9)},
          {"C11_GPa", c[0]},
          {"C12_GPa", c[1]},
          {"C44_GPa", c[2]},
          {"extrapolation_step", e.extrapolation_step}};
}

nlohmann::json continuum_table_json(const ContinuumTable& table, const std::string& source) {
  nlohmann::json doc = {
      {"format", "dempc-continuum"}, {"version", 1},     {"units", "GPa for tensors and moduli"},
      {"definitions", kDefinitions}, {"source", source}, {"dempc_version", DEM_VERSION}};
  for (const auto& [name, s] : table) {
    nlohmann::json cells = nlohmann::json::array();
    for (const ContinuumPoint& p : s.points) {
      cells.push_back({{"fraction", p.fraction},
                       {"C_GPa", matrix_json(p.C / 1e9)},
                       {"C_finest_GPa", matrix_json(p.C_finest / 1e9)},
                       {"extrapolation_step", p.extrapolation_step}});
    }
    nlohmann::json entry = {{"layout", s.layout},
                            {"kind", s.kind},
                            {"scheme", s.scheme},
                            {"resolutions", s.resolutions},
                            {"matrix", phase_json(s.matrix)},
                            {"cells", cells}};
    if (s.kind == "solid") entry["inclusion"] = phase_json(s.inclusion);
    doc["series"][name] = entry;
  }
  return doc;
}

ContinuumTable load_continuum_table(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  JsonFields top(doc, path);
  top.expect("format", "dempc-continuum");
  top.integer("version", 1, 1);
  top.expect("units", "GPa for tensors and moduli");
  top.text_or("definitions", "");
  top.text_or("source", "");
  top.text_or("dempc_version", "");
  const nlohmann::json& series = top.member("series");
  JsonFields(series, top.path("series"));
  ContinuumTable table;
  for (const auto& entry : series.items()) {
    JsonFields f(entry.value(), top.path("series") + "." + entry.key());
    ContinuumSeries s;
    s.layout = f.text("layout");
    s.kind = f.text("kind");
    if (s.kind != "solid" && s.kind != "pore") {
      throw InputError(f.path("kind") + " must be \"solid\" or \"pore\", got \"" + s.kind + "\"");
    }
    s.scheme = f.text("scheme");
    const nlohmann::json& resolutions = f.member("resolutions");
    if (!resolutions.is_array() || resolutions.empty()) {
      throw InputError(f.path("resolutions") + " must be a non-empty array, got " +
                       shown(resolutions));
    }
    for (const nlohmann::json& n : resolutions) {
      if (!n.is_number_integer() || n.get<long long>() < 2 || n.get<long long>() > 4096) {
        throw InputError(f.path("resolutions") + " must hold integers in [2, 4096], got " +
                         shown(n));
      }
      s.resolutions.push_back(n.get<int>());
    }
    s.matrix = phase_from(f, "matrix");
    if (s.kind == "solid") s.inclusion = phase_from(f, "inclusion");
    const nlohmann::json& cells = f.member("cells");
    if (!cells.is_array()) throw InputError(f.path("cells") + " must be an array");
    for (std::size_t k = 0; k < cells.size(); ++k) {
      JsonFields c(cells[k], f.path("cells") + "[" + std::to_string(k) + "]");
      ContinuumPoint p;
      p.fraction = c.number("fraction", 0.0, 1.0);
      p.C = matrix_from(c.member("C_GPa"), c.path("C_GPa"));
      p.C_finest = matrix_from(c.member("C_finest_GPa"), c.path("C_finest_GPa"));
      p.extrapolation_step = c.number("extrapolation_step", 0.0, 1.0);
      c.finish();
      s.points.push_back(p);
    }
    f.finish();
    table.emplace(entry.key(), std::move(s));
  }
  top.finish();
  return table;
}

}  // namespace dem::app
