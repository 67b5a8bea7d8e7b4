// dempc.calibrate, dempc.Phase and dempc.Table: `dempc calibrate` and calibration tables.
// SPDX-License-Identifier: MIT
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include "calibrate/calibration_run.hpp"
#include "calibrate/calibration_table_io.hpp"
#include "core/error.hpp"
#include "python/src/bindings.hpp"

namespace dem::python {
namespace {

struct CalibrateChoice {
  std::string name;
  double E = 0.0, nu = 0.0;
  std::optional<double> gap, coordination;
  bool is_free_gap = false;
  double modulus_ratio = 0.0;  // 0: not imposed (the free-gap rule)
  bool is_gap_kept = false;
  std::string table;
};

// `dempc calibrate --name N --E E --nu NU`: the options and calls of apps/calibrate_command.cpp
// run() for one phase; the phase record is the one its summary and the table hold.
calibrate::PhaseCalibration calibrate_one(const CalibrateChoice& o, calibrate::PackingSource source,
                                          const calibrate::EvaluatorOptions& eval_options) {
  if (o.is_free_gap + o.coordination.has_value() + o.gap.has_value() > 1) {
    throw InputError("calibrate: give at most one of gap, coordination and free_gap");
  }
  std::vector<calibrate::PhaseTarget> phases;
  phases.push_back({{o.name, o.E, o.nu}, {}, {}, false, {}, {}});
  calibrate::CalibrationOptions base;
  base.gap_ratio = o.gap.value_or(BondingOptions{}.gap_ratio);
  base.modulus_ratio = o.modulus_ratio;
  base.is_gap_move_allowed = !o.is_gap_kept;
  if (o.is_free_gap) base.gap_mode = calibrate::GapMode::free;
  if (o.coordination) {
    base.gap_mode = calibrate::GapMode::coordination;
    base.coordination = *o.coordination;
  }
  calibrate::Evaluator evaluator(std::move(source), eval_options);
  const calibrate::CalibrationRun result =
      calibrate::calibrate_phases(phases, base, evaluator, o.table, eval_options.progress);
  if (result.phases.empty()) throw InputError(result.failures[0].error);
  return result.phases.front();
}

py::array_t<double> matrix6(const Matrix6d& C) {
  py::array_t<double> out({6, 6});
  auto o = out.mutable_unchecked<2>();
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) o(i, j) = C(i, j);
  }
  return out;
}

using calibrate::CalibrationTable;
using calibrate::PhaseCalibration;

std::string fspath(const py::object& path) {
  return py::module_::import("os").attr("fspath")(path).cast<std::string>();
}

}  // namespace

void bind_calibration(py::module_& m) {
  py::class_<PhaseCalibration>(m, "Phase", R"(One calibrated phase: a row of a calibration table.

Apparent values are lab-test means of the verification run: E = mean of the three uniaxial E_i
[Pa], nu = mean of the six uniaxial nu_ij = -eps_j/eps_i [-], G = mean of C44, C55, C66 [Pa].
as_dict() gives the whole record as the table file and `dempc calibrate` hold it.)")
      .def_readonly("name", &PhaseCalibration::name)
      .def_readonly("E_target", &PhaseCalibration::E_target, "[Pa]")
      .def_readonly("nu_target", &PhaseCalibration::nu_target, "[-]")
      .def_property_readonly(
          "E_star", [](const PhaseCalibration& p) { return p.material.E_star; },
          "Local modulus E* [Pa].")
      .def_property_readonly(
          "K_star", [](const PhaseCalibration& p) { return p.material.K_star; },
          "Stiffness ratio K* = k_n / k_s [-].")
      .def_property_readonly(
          "radius_factor", [](const PhaseCalibration& p) { return p.material.radius_factor; },
          "lambda: bond radius / smaller sphere radius [-].")
      .def_readonly("gap_ratio", &PhaseCalibration::gap_ratio,
                    "Bonding gap / MEAN sphere radius [-].")
      .def_readonly("E", &PhaseCalibration::E, "Achieved E [Pa].")
      .def_readonly("nu", &PhaseCalibration::nu, "Achieved nu [-].")
      .def_readonly("G", &PhaseCalibration::G, "Achieved G [Pa].")
      .def_readonly("E_error", &PhaseCalibration::E_error, "(E - E_target) / E_target [-].")
      .def_readonly("nu_error", &PhaseCalibration::nu_error, "nu - nu_target [-].")
      .def_readonly("coordination", &PhaseCalibration::coordination,
                    "2 loaded bonds / loaded spheres [-].")
      .def_readonly("is_converged", &PhaseCalibration::is_converged,
                    "Both errors within their tolerances (1e-4 by default).")
      .def_readonly("gap_mode", &PhaseCalibration::gap_mode,
                    "\"fixed\", \"moved\", \"free\" or \"coordination\".")
      .def_readonly("evaluations", &PhaseCalibration::evaluations, "DEM evaluations requested [-].")
      .def_property_readonly(
          "C", [](const PhaseCalibration& p) { return matrix6(p.C); },
          "Verified stiffness, (6, 6) float64 [Pa], Voigt 11 22 33 23 13 12, "
          "engineering shear. A copy.")
      .def(
          "as_dict",
          [](const PhaseCalibration& p) {
            return to_python(nlohmann::json::parse(calibrate::phase_calibration_json(p)));
          },
          "The whole record as a dict (the object a table file holds).")
      .def("__repr__", [](const PhaseCalibration& p) {
        return "<dempc.Phase " + p.name + ": E* = " + std::to_string(p.material.E_star / 1e9) +
               " GPa, K* = " + std::to_string(p.material.K_star) + ">";
      });

  py::class_<CalibrationTable>(m, "Table",
                               R"(A calibration table: phases by name ("dempc-calibration" JSON).

Table() is empty; Table.load(path) reads a file; table["glass"] is a Phase (KeyError naming
the phases held if absent); add(phase) replaces a phase of the same name; save(path) writes
atomically.)")
      .def(py::init<>())
      .def_static(
          "load",
          [](const py::object& path) { return calibrate::load_calibration_table(fspath(path)); },
          py::arg("path"), "Reads a table file. Raises InputError naming the file and the key.")
      .def(
          "save",
          [](const CalibrationTable& t, const py::object& path) {
            calibrate::save_calibration_table(t, fspath(path));
          },
          py::arg("path"), "Writes the table atomically.")
      .def(
          "__getitem__",
          [](const CalibrationTable& t, const std::string& name) {
            try {
              return calibrate::find_phase(t, name);
            } catch (const InputError& e) {
              throw py::key_error(e.what());  // the message lists the phases the table holds
            }
          },
          py::arg("name"))
      .def("__contains__", [](const CalibrationTable& t,
                              const std::string& name) { return calibrate::has_phase(t, name); })
      .def("__len__", [](const CalibrationTable& t) { return t.phases.size(); })
      .def_property_readonly(
          "names",
          [](const CalibrationTable& t) {
            std::vector<std::string> names;
            for (const PhaseCalibration& p : t.phases) names.push_back(p.name);
            return names;
          },
          "Phase names in table order.")
      .def(
          "add",
          [](CalibrationTable& t, const PhaseCalibration& p) { calibrate::merge_phase(t, p); },
          py::arg("phase"), "Adds a phase, replacing one of the same name in place.")
      .def(
          "as_dict",
          [](const CalibrationTable& t) {
            return to_python(nlohmann::json::parse(calibrate::calibration_table_json(t)));
          },
          "The table as the dict its file holds.");

  m.def(
      "calibrate",
      [](const std::string& name, double E, double nu, const py::object& packing,
         std::optional<double> gap, const py::object& table, std::uint64_t seed,
         std::optional<double> coordination, bool free_gap, double modulus_ratio, bool keep_gap,
         const py::object& cache, double solver_tolerance, const py::object& progress) {
        CalibrateChoice o{name,
                          E,
                          nu,
                          gap,
                          coordination,
                          free_gap,
                          modulus_ratio,
                          keep_gap,
                          table.is_none() ? std::string() : fspath(table)};
        calibrate::PackingSource source = packing_source(packing, seed);
        const calibrate::EvaluatorOptions options =
            evaluator_options(cache, solver_tolerance, python_progress(progress));
        py::gil_scoped_release release;
        return calibrate_one(o, std::move(source), options);
      },
      py::arg("name"), py::arg("E"), py::arg("nu"), py::arg("packing") = py::none(),
      py::arg("gap") = py::none(), py::arg("table") = py::none(),
      py::arg("seed") = PackingSpec{}.seed, py::arg("coordination") = py::none(),
      py::arg("free_gap") = false, py::arg("modulus_ratio") = 0.0, py::arg("keep_gap") = false,
      py::arg("cache") = true, py::arg("solver_tolerance") = StaticSolverOptions{}.tolerance,
      py::arg("progress") = py::none(),
      R"(Local bond parameters (E*, K*, gap) giving a phase its apparent E [Pa] and nu [-].

The same calibration as `dempc calibrate --name NAME --E E --nu NU`: packing as the command's
--packing (a dempc.Packing or a file) or --particles (an int; with seed); default 20000
spheres, seed 1. gap: bonding gap / MEAN radius [-] (default 0.4), or coordination=Z, or
free_gap=True (the given gap if nu is reachable there, else the nearest gap that is; with
modulus_ratio > 0, E* = modulus_ratio E imposed instead). keep_gap: refuse a target out of reach at the gap.
table: a table file the phase is merged into (atomically) when within tolerance. cache: True
(the command line's run cache, $XDG_CACHE_HOME/dempc/runs.sqlite), False, or a cache file.
progress: optional callable, one line per DEM evaluation.
Returns the Phase record (check is_converged). Raises InputError for bad targets or a target
out of reach (the message gives the reachable range), NumericalError from the DEM runs.)");
}

}  // namespace dem::python
