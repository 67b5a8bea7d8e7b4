// Sweep files ("format": "dempc-sweep", "version": 1): RVE series over lists of fractions.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>
#include <vector>

namespace dem {

/// One series of a sweep: one scene with "inclusions", solved at each fraction.
struct SweepSeries {
  std::string name;               ///< short name, e.g. "ga" (file stems of the plots)
  std::string title;              ///< plot and summary title; the name when absent
  std::string scene;              ///< scene path, resolved against the sweep file's folder
  std::vector<double> fractions;  ///< inclusion or pore fractions [-], each in [0, 0.75]
  std::string paper_table;        ///< case of the reference file with the paper's deviations, or ""
};

/// Contents of a sweep file (keys documented in data/README.md):
///   { "format": "dempc-sweep", "version": 1, "reference": "../reference/paper.json",
///     "continuum": "../reference/continuum_fcc.json", "free_boundary": false,
///     "series": [ { "name", "title", "scene", "paper_table", "fractions": [f, ...] } ... ] }
struct SweepFile {
  bool is_free_boundary = false;  ///< add the free-boundary tension tests
  std::string reference;          ///< reference file resolved against the sweep's folder, or ""
  /// Continuum (FFT) tensors of the series' cells ("dempc-continuum", made by `dempc continuum
  /// --sweep`), resolved against the sweep's folder, or "".
  std::string continuum;
  std::vector<SweepSeries> series;
};

/// Parses sweep text; `source` prefixes messages and relative paths resolve against `base_dir`.
/// @throws InputError naming the key for invalid JSON, a wrong format or version, a missing or
/// unknown key, an empty series list, or a fraction that is not a number in [0, 0.75].
SweepFile parse_sweep_file(const std::string& text, const std::string& source,
                           const std::string& base_dir);

/// The same from a file; paths resolve against the file's folder.
/// @throws InputError naming the path if the file cannot be read or is invalid.
SweepFile load_sweep_file(const std::string& path);

}  // namespace dem
