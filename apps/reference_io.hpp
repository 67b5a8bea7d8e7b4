// Published reference values ("format": "dempc-reference", "version": 1): cubic tensors of RVE
// cases and the paper's Table 5-6 deviation rows, every key checked on load.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace dem::app {

/// One published tensor: C11, C12, C44 [GPa].
struct ReferenceTensor {
  std::string name;
  Eigen::Vector3d cubic_GPa = Eigen::Vector3d::Zero();
};

/// An RVE case ("fraction", "tensors").
struct ReferenceCase {
  double fraction = 0.0;  ///< inclusion (or pore) volume fraction [-]
  std::vector<ReferenceTensor> tensors;
};

/// A row of Table 5 or 6: min, max, mean deviation of E and of nu from the bound [-].
struct DeviationRow {
  std::string name;
  Eigen::Vector3d E = Eigen::Vector3d::Zero();
  Eigen::Vector3d nu = Eigen::Vector3d::Zero();
};

/// A deviation table ("reference_bound", "rows").
struct DeviationTable {
  std::string reference_bound;  ///< "HS-" or "HS+"
  std::vector<DeviationRow> rows;
};

struct ReferenceFile {
  std::map<std::string, ReferenceCase> cases;
  std::map<std::string, DeviationTable> tables;
};

/// @throws InputError naming the path and key for a wrong format or version, unknown or missing
/// keys, and numbers that are not finite or out of range (tensors in (0, 1e4) GPa, fractions
/// and deviations in [0, 1] resp. [0, 10]).
ReferenceFile load_reference_file(const std::string& path);

}  // namespace dem::app
