// Continuum tables ("format": "dempc-continuum", "version": 1): the FFT tensors of a sweep's
// cells, written by `dempc continuum --sweep` and read by `dempc sweep` to measure the DEM.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/continuum/reference.hpp"
#include "core/elasticity/elastic_tensor.hpp"

namespace dem::app {

/// One cell of a series: the extrapolated tensor and the finest solution.
struct ContinuumPoint {
  double fraction = 0.0;                 ///< geometric inclusion (pore) fraction [-]
  Matrix6d C = Matrix6d::Zero();         ///< extrapolated, Voigt [Pa]
  Matrix6d C_finest = Matrix6d::Zero();  ///< at the finest resolution [Pa]
  double extrapolation_step = 0.0;       ///< [-], see ContinuumEstimate
};

struct ContinuumSeries {
  std::string layout, kind, scheme;
  IsotropicModuli matrix, inclusion;  ///< [Pa]; inclusion all 0 for pores
  std::vector<int> resolutions;
  std::vector<ContinuumPoint> points;

  /// The point at this fraction (within 1e-9), or null.
  const ContinuumPoint* at(double fraction) const;
};

using ContinuumTable = std::map<std::string, ContinuumSeries>;  ///< by series name

/// JSON of one estimate: per resolution the cubic means, iterations, time; the extrapolated full
/// C and cubic means [GPa].
nlohmann::json continuum_estimate_json(const ContinuumEstimate& estimate);

/// The table document (tensors in GPa).
nlohmann::json continuum_table_json(const ContinuumTable& table, const std::string& source);

/// @throws InputError naming the path and key for a wrong format or version, unknown or missing
/// keys, or values out of range.
ContinuumTable load_continuum_table(const std::string& path);

}  // namespace dem::app
