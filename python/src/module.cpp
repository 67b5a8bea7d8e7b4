// The dempc Python module (dempc._core): errors, shared helpers and the module definition.
// SPDX-License-Identifier: MIT
#include <pybind11/stl.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "calibrate/run_cache.hpp"
#include "core/error.hpp"
#include "core/packing/packing.hpp"
#include "python/src/bindings.hpp"

namespace dem::python {

void bind_errors(py::module_& m) {
  // dempc's exceptions keep their messages; a Python caller catches them as the built-in kinds.
  auto& input = py::register_exception<InputError>(m, "InputError", PyExc_ValueError);
  input.attr("__doc__") =
      "Bad input to dempc (scene, packing, array, option): the message names the field, the "
      "value and the allowed range. A subclass of ValueError.";
  auto& numerical =
      py::register_exception<NumericalError>(m, "NumericalError", PyExc_ArithmeticError);
  numerical.attr("__doc__") =
      "A state dempc cannot compute with: a network that does not span the cell, a solver that "
      "does not converge, a diverging explicit run. A subclass of ArithmeticError.";
}

calibrate::Progress python_progress(const py::object& callback) {
  if (callback.is_none()) return {};
  // The callable is released under the GIL whichever thread drops the last copy.
  std::shared_ptr<py::object> held(new py::object(callback), [](py::object* o) {
    py::gil_scoped_acquire gil;
    delete o;
  });
  return [held](const std::string& line) {
    py::gil_scoped_acquire gil;
    (*held)(line);
  };
}

py::object to_python(const nlohmann::json& doc) {
  return py::module_::import("json").attr("loads")(doc.dump());
}

calibrate::PackingSource packing_source(const py::object& packing, std::uint64_t seed) {
  if (py::isinstance<Packing>(packing)) {
    return calibrate::PackingSource::memory(packing.cast<Packing>());
  }
  if (py::isinstance<py::str>(packing) || py::hasattr(packing, "__fspath__")) {
    return calibrate::PackingSource::file(
        py::module_::import("os").attr("fspath")(packing).cast<std::string>());
  }
  PackingSpec spec;  // the command line's --particles 20000 --seed 1 unless given
  if (!packing.is_none()) {
    if (!py::isinstance<py::int_>(packing) || packing.cast<long long>() < 1) {
      throw InputError(
          "packing must be a dempc.Packing, a packing file path or a sphere count "
          ">= 1, got " +
          py::repr(packing).cast<std::string>());
    }
    spec.particles = packing.cast<std::size_t>();
  }
  spec.seed = seed;
  return calibrate::PackingSource::generated(spec);
}

calibrate::EvaluatorOptions evaluator_options(const py::object& cache, double solver_tolerance,
                                              const calibrate::Progress& progress) {
  calibrate::EvaluatorOptions options;
  if (py::isinstance<py::bool_>(cache) || cache.is_none()) {
    if (!cache.is_none() && cache.cast<bool>()) {
      options.cache_path = calibrate::RunCache::default_path();
    }
  } else {
    options.cache_path = py::module_::import("os").attr("fspath")(cache).cast<std::string>();
  }
  if (!(solver_tolerance > 0.0)) {
    throw InputError("solver_tolerance must be a number > 0, got " +
                     std::to_string(solver_tolerance));
  }
  options.solver_tolerance = solver_tolerance;
  options.progress = progress;
  return options;
}

}  // namespace dem::python

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "dempc's C++ libraries: packings, scenes, runs, RVEs, calibration, tables, surrogates and "
      "batch evaluation. Import dempc, not this module.";
  m.attr("__version__") = DEM_VERSION;
  dem::python::bind_errors(m);
  dem::python::bind_packing(m);
  dem::python::bind_scene(m);
  dem::python::bind_calibration(m);
  dem::python::bind_surrogate(m);
  dem::python::bind_evaluate(m);
}
