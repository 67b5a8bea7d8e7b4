// dempc.evaluate: many DEM evaluations of one packing on parallel threads through the run cache.
// SPDX-License-Identifier: MIT
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>

#include "calibrate/evaluator_pool.hpp"
#include "core/error.hpp"
#include "core/parallel.hpp"
#include "python/src/bindings.hpp"

namespace dem::python {
namespace {

using calibrate::Evaluation;
using calibrate::EvaluationPoint;

// Parameter names evaluate() takes, each a field of EvaluationPoint.
constexpr const char* kParameterNames = "E_star, K_star, radius_factor, gap_ratio";
// Output names, each a field of Evaluation.
constexpr const char* kOutputNames = "E, nu, G, coordination, bonds, loaded_bonds, iterations";

double* parameter_field(EvaluationPoint& p, const std::string& name) {
  if (name == "E_star") return &p.material.E_star;
  if (name == "K_star") return &p.material.K_star;
  if (name == "radius_factor") return &p.material.radius_factor;
  if (name == "gap_ratio") return &p.gap_ratio;
  throw InputError("evaluate: names holds \"" + name + "\", not one of " + kParameterNames);
}

double output_field(const Evaluation& e, const std::string& name) {
  if (name == "E") return e.E;
  if (name == "nu") return e.nu;
  if (name == "G") return e.G;
  if (name == "coordination") return e.coordination;
  if (name == "bonds") return static_cast<double>(e.bonds);
  if (name == "loaded_bonds") return static_cast<double>(e.loaded_bonds);
  if (name == "iterations") return e.iterations;
  throw InputError("evaluate: outputs holds \"" + name + "\", not one of " + kOutputNames);
}

using Matrix = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::array_t<double> evaluate(const Matrix& params, const std::vector<std::string>& names,
                             const py::object& packing, const std::vector<std::string>& outputs,
                             const std::string& load_cases, std::optional<int> jobs,
                             std::uint64_t seed, const py::object& cache, double solver_tolerance,
                             const py::object& progress) {
  if (params.ndim() != 2 || params.shape(1) != static_cast<py::ssize_t>(names.size())) {
    throw InputError("evaluate: params must have shape (m, k) with k = len(names) = " +
                     std::to_string(names.size()) + ", got " + std::to_string(params.ndim()) +
                     " dimensions");
  }
  if (load_cases != "all" && load_cases != "normal") {
    throw InputError("evaluate: load_cases must be \"all\" or \"normal\", got \"" + load_cases +
                     "\"");
  }
  const bool is_all = load_cases == "all";
  for (const std::string& name : outputs) {
    Evaluation probe;
    output_field(probe, name);  // InputError for an unknown name
    if (name == "G" && !is_all) {
      throw InputError("evaluate: outputs holds \"G\", which needs load_cases=\"all\"");
    }
  }
  const std::size_t m = static_cast<std::size_t>(params.shape(0));
  auto in = params.unchecked<2>();
  std::vector<EvaluationPoint> points(m);
  for (std::size_t i = 0; i < m; ++i) {
    points[i].cases = is_all ? LoadCases::all : LoadCases::normal;
    for (std::size_t k = 0; k < names.size(); ++k) {
      *parameter_field(points[i], names[k]) = in(i, k);
    }
  }
  if (jobs && *jobs < 1)
    throw InputError("evaluate: jobs must be >= 1, got " + std::to_string(*jobs));

  const calibrate::Progress report = python_progress(progress);
  calibrate::PackingSource source = packing_source(packing, seed);
  const calibrate::EvaluatorOptions options = evaluator_options(cache, solver_tolerance, report);
  std::vector<Evaluation> results(m);
  {
    py::gil_scoped_release release;
    // As `dempc batch` and `dempc surrogate build`: one evaluator per job, one job per thread.
    calibrate::EvaluatorPool pool(std::move(source), options, jobs.value_or(max_threads()));
    std::atomic<std::size_t> done{0};
    pool.for_each(m, [&](calibrate::Evaluator& evaluator, std::size_t i) {
      results[i] = evaluator.evaluate(points[i]);
      const std::size_t count = ++done;
      if (pool.progress() && (count % 16 == 0 || count == m)) {
        pool.progress()("evaluate: " + std::to_string(count) + " of " + std::to_string(m) +
                        " done");
      }
    });
  }
  py::array_t<double> out({static_cast<py::ssize_t>(m), static_cast<py::ssize_t>(outputs.size())});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t k = 0; k < outputs.size(); ++k) o(i, k) = output_field(results[i], outputs[k]);
  }
  return out;
}

}  // namespace

void bind_evaluate(py::module_& m) {
  m.def("evaluate", &evaluate, py::arg("params"), py::arg("names"), py::arg("packing") = py::none(),
        py::arg("outputs") = std::vector<std::string>{"E", "nu", "G", "coordination"},
        py::arg("load_cases") = "all", py::arg("jobs") = py::none(),
        py::arg("seed") = PackingSpec{}.seed, py::arg("cache") = true,
        py::arg("solver_tolerance") = StaticSolverOptions{}.tolerance,
        py::arg("progress") = py::none(),
        R"(DEM evaluations of one-phase samples of one packing, in parallel, through the run cache.

params: (m, k) float64, row i the parameters of evaluation i, column j named names[j], one of
E_star [Pa], K_star [-], radius_factor [-], gap_ratio (of the MEAN radius) [-]; a parameter not
named keeps its default (E_star 1e9 Pa, K_star 2.5, radius_factor 1, gap_ratio 0.4).
packing: a dempc.Packing, a packing file or a sphere count (with seed); default 20000, seed 1.
outputs: columns of the result, from E [Pa], nu [-], G [Pa] (lab-test means; G needs
load_cases="all"), coordination [-], bonds, loaded_bonds, iterations [-].
load_cases: "all" (six cases, E, nu and G) or "normal" (three, E and nu; cheaper).
jobs: parallel evaluations (default: one per OpenMP thread); the GIL is released meanwhile.
cache: True (the command line's run cache), False, or a cache file: a repeated evaluation is
read back bitwise. progress: optional callable (packing and cache notes, a count every 16).
Returns an (m, len(outputs)) float64 array (new, owned). The evaluations are those of
`dempc calibrate` and `dempc batch`: same cache keys, same values.
Raises InputError for unknown names or bad values, NumericalError for a network that does not
span the cell (the lowest failing row's error).)");
}

}  // namespace dem::python
