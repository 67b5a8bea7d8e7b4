// dempc.Scene, dempc.run and dempc.homogenize: the `dempc run` and `dempc homogenize` paths.
// SPDX-License-Identifier: MIT
#include "core/io/scene.hpp"

#include <pybind11/stl.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "apps/explicit_report.hpp"
#include "apps/report.hpp"
#include "apps/rve_report.hpp"
#include "apps/rve_setup.hpp"
#include "apps/sample_builder.hpp"
#include "apps/scene_run.hpp"
#include "calibrate/scene_calibration.hpp"
#include "core/error.hpp"
#include "core/io/foreign_packing.hpp"
#include "core/packing/generator.hpp"
#include "core/timing.hpp"
#include "python/src/bindings.hpp"

namespace dem::python {
namespace {

// A scene from a path or from a dict (JSON text; relative paths resolve against base_dir), with
// its table-calibrated materials resolved, as the commands do right after loading.
Scene make_scene(const py::object& source, const py::object& base_dir, const py::object& progress) {
  py::module_ os = py::module_::import("os");
  Scene scene;
  if (py::isinstance<py::dict>(source)) {
    const std::string text = py::module_::import("json").attr("dumps")(source).cast<std::string>();
    const std::string dir = base_dir.is_none() ? os.attr("getcwd")().cast<std::string>()
                                               : os.attr("fspath")(base_dir).cast<std::string>();
    scene = parse_scene(text, "<dict>", dir);
  } else if (py::isinstance<py::str>(source) || py::hasattr(source, "__fspath__")) {
    scene = load_scene(os.attr("fspath")(source).cast<std::string>());
  } else {
    throw InputError("Scene: the source must be a dict or a scene file path, got " +
                     py::repr(source).cast<std::string>());
  }
  const calibrate::Progress note = python_progress(progress);
  calibrate::resolve_calibrated_materials(scene, [&](const std::string& line) {
    if (note) note(line);
  });
  return scene;
}

// The scene's packing, as apps/sample_builder.cpp scene_packing() obtains it, with the
// generator's progress lines sent to the callback instead of stderr.
Packing packing_of(const Scene& scene, const calibrate::Progress& progress) {
  if (!scene.generate) return read_packing_file(scene.packing_file, scene.packing_read).packing;
  return generate_packing(*scene.generate, [&](const std::string& line) {
    if (progress) progress("packing: " + line);
  });
}

// `dempc run SCENE`: the command's own run_scene(), so the report is its --out document.
std::string run_report(const Scene& scene, const calibrate::Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  Packing packing = packing_of(scene, progress);
  return app::run_scene(scene, std::move(packing), scene.source, seconds_since(start), start)
      .report.dump();
}

struct HomogenizeChoice {
  std::optional<double> fraction;  ///< --fraction [-]
  std::string rule;                ///< --interface-rule (solid) or --pore-rule (pores)
  std::size_t realisations = 1;    ///< --realisations
  bool free_boundary = false;      ///< --fbc
};

// `dempc homogenize SCENE`: the same calls as apps/homogenize_command.cpp homogenize() without
// its console and VTK output; the report is its --out document.
std::string homogenize_report(const Scene& scene, const HomogenizeChoice& o,
                              const calibrate::Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  if (o.fraction && !(*o.fraction >= 0.0 && *o.fraction <= 0.75)) {
    throw InputError("homogenize: fraction must be in [0, 0.75], got " +
                     std::to_string(*o.fraction));
  }
  app::RveSetup setup = app::rve_setup(scene);
  if (o.fraction) setup.spec.fraction = *o.fraction;
  if (!o.rule.empty()) {
    if (setup.spec.kind == InclusionKind::pore) {
      setup.options.rules.pore = pore_rule_from_string(o.rule, "rule");
    } else {
      setup.options.rules.interface = interface_rule_from_string(o.rule, "rule");
    }
  }
  setup.options.free_boundary = o.free_boundary;
  if (progress) {
    progress("packing: " + std::to_string(setup.packing.x.size()) + " spheres, " +
             std::to_string(setup.base_bonds.size()) +
             " bonds; phase moduli: " + setup.phase_source);
  }
  const RveResult r = analyse_rve_realisations(setup.packing, setup.base_bonds, setup.spec,
                                               setup.phases, setup.options, o.realisations);
  nlohmann::json doc = app::rve_result_json(r, setup.phases);
  doc["scene"] = scene.source;
  doc["timings"]["total"] = seconds_since(start);
  return doc.dump();
}

py::dict material_dict(const BondMaterial& m) {
  py::dict d;
  d["E_star"] = m.E_star;
  d["K_star"] = m.K_star;
  d["radius_factor"] = m.radius_factor;
  return d;
}

}  // namespace

void bind_scene(py::module_& m) {
  py::class_<Scene>(m, "Scene",
                    R"(A scene: packing, bonding, materials, solver (and an RVE's inclusions).

Scene(source, base_dir=None, progress=None): source is a scene file path or a dict with the
keys of a "dempc-scene" file (data/README.md; SI units). A dict's relative paths resolve
against base_dir (default: the current folder). Materials given as "calibration": TABLE are
taken from their tables now, as the commands do. Raises InputError naming the key, the value
and the allowed range.)")
      .def(py::init(&make_scene), py::arg("source"), py::arg("base_dir") = py::none(),
           py::arg("progress") = py::none())
      .def_readonly("source", &Scene::source, "The file the scene was read from, or \"<dict>\".")
      .def_readonly("matrix", &Scene::matrix, "Name of the matrix (single-phase) material.")
      .def_property_readonly(
          "materials",
          [](const Scene& s) {
            py::dict d;
            for (const auto& [name, material] : s.materials)
              d[py::str(name)] = material_dict(material);
            return d;
          },
          "Local parameters per material: E_star [Pa], K_star [-], radius_factor [-] (a copy).")
      .def_property_readonly(
          "gap_ratio", [](const Scene& s) { return s.bonding.gap_ratio; },
          "Bonding gap / MEAN sphere radius [-].")
      .def_property_readonly(
          "is_rve", [](const Scene& s) { return s.rve.has_value(); },
          "True if the scene has inclusions or pores (for homogenize).")
      .def("__repr__", [](const Scene& s) { return "<dempc.Scene " + s.source + ">"; });

  m.def(
      "_run",
      [](const Scene& scene, const py::object& progress) {
        const calibrate::Progress report = python_progress(progress);
        std::string text;
        {
          py::gil_scoped_release release;
          text = run_report(scene, report);
        }
        return py::module_::import("json").attr("loads")(text);
      },
      py::arg("scene"), py::arg("progress") = py::none(),
      "The `dempc run` report of a scene as a dict (use dempc.run).");
  m.def(
      "_homogenize",
      [](const Scene& scene, std::optional<double> fraction, const std::string& rule,
         std::size_t realisations, bool free_boundary, const py::object& progress) {
        const calibrate::Progress report = python_progress(progress);
        const HomogenizeChoice choice{fraction, rule, realisations, free_boundary};
        std::string text;
        {
          py::gil_scoped_release release;
          text = homogenize_report(scene, choice, report);
        }
        return py::module_::import("json").attr("loads")(text);
      },
      py::arg("scene"), py::arg("fraction") = py::none(), py::arg("rule") = "",
      py::arg("realisations") = 1, py::arg("free_boundary") = false,
      py::arg("progress") = py::none(),
      "The `dempc homogenize --out` document of an RVE scene as a dict (use dempc.homogenize).");
}

}  // namespace dem::python
