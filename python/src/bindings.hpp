// Shared pieces of the dempc Python module: the binders of each part and the helpers they share.
// SPDX-License-Identifier: MIT
#pragma once
#include <pybind11/pybind11.h>

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "calibrate/evaluator.hpp"
#include "calibrate/packing_source.hpp"

namespace dem::python {

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_packing(py::module_& m);
void bind_scene(py::module_& m);
void bind_calibration(py::module_& m);
void bind_surrogate(py::module_& m);
void bind_evaluate(py::module_& m);

/// A progress callback for the libraries that calls the Python callable `callback` (None: no
/// progress) with one line. Safe from any thread, with or without the GIL: every call and the
/// release of the callable take the GIL.
calibrate::Progress python_progress(const py::object& callback);

/// A JSON document as Python objects (dict, list, float, int, str, bool, None), through the
/// json module so that every number reads back to the same double.
py::object to_python(const nlohmann::json& doc);

/// The packing of an evaluation: a dempc.Packing (in memory, keyed by content), a path (a
/// packing file) or an int N (a packing generated with `seed`, keyed by its spec), or None:
/// the command line's default (20000 spheres, seed 1).
calibrate::PackingSource packing_source(const py::object& packing, std::uint64_t seed);

/// Evaluator options as the command line's --cache / --no-cache / --solver-tolerance give them:
/// cache True = the default run cache, False or None = none, a path = that file.
calibrate::EvaluatorOptions evaluator_options(const py::object& cache, double solver_tolerance,
                                              const calibrate::Progress& progress);

}  // namespace dem::python
