// dempc.Packing: generated, loaded or built from arrays; its data as NumPy arrays.
// SPDX-License-Identifier: MIT
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <sstream>

#include "calibrate/packing_source.hpp"
#include "core/error.hpp"
#include "core/io/packing_io.hpp"
#include "core/packing/generator.hpp"
#include "python/src/bindings.hpp"

namespace dem::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// A read-only view of `count` rows of `columns` doubles at `data`, kept alive by `owner`.
py::array read_only_view(const double* data, std::size_t count, std::size_t columns,
                         py::handle owner) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(count)};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(columns * sizeof(double))};
  if (columns > 1) {
    shape.push_back(static_cast<py::ssize_t>(columns));
    strides.push_back(sizeof(double));
  }
  py::array view(py::dtype::of<double>(), shape, strides, data, owner);
  view.attr("setflags")(py::arg("write") = false);
  return view;
}

std::string shape_text(const py::array& a) {
  std::ostringstream os;
  os << "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) os << (d ? ", " : "") << a.shape(d);
  os << (a.ndim() == 1 ? ",)" : ")");
  return os.str();
}

void require_shape(const py::array& a, const std::string& field, std::vector<py::ssize_t> shape,
                   const std::string& wanted) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t d = 0; ok && d < shape.size(); ++d) ok = a.shape(d) == shape[d];
  if (!ok) {
    throw InputError("Packing.from_arrays: " + field + " must have shape " + wanted + ", got " +
                     shape_text(a));
  }
}

std::string number_text(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

// from_arrays: copies of x (N, 3) [m], r (N,) [m] and cell (3, 3) [m] (columns = edges).
Packing packing_from_arrays(const Array& x, const Array& r, const Array& cell) {
  const py::ssize_t n = r.ndim() == 1 ? r.shape(0) : -1;
  require_shape(r, "r", {n < 0 ? 0 : n}, "(N,)");
  require_shape(x, "x", {n, 3}, "(N, 3) with N = len(r) = " + std::to_string(n));
  require_shape(cell, "cell", {3, 3}, "(3, 3)");
  Eigen::Matrix3d h;
  auto c = cell.unchecked<2>();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) h(i, j) = c(i, j);
  }
  Packing packing;
  packing.cell = Cell(h);  // InputError if not finite or det(h) <= 0
  auto xs = x.unchecked<2>();
  auto rs = r.unchecked<1>();
  packing.x.resize(static_cast<std::size_t>(n));
  packing.radius.resize(static_cast<std::size_t>(n));
  for (py::ssize_t p = 0; p < n; ++p) {
    for (int d = 0; d < 3; ++d) {
      if (!std::isfinite(xs(p, d))) {
        throw InputError("Packing.from_arrays: x[" + std::to_string(p) + ", " + std::to_string(d) +
                         "] must be a finite position [m], got " + number_text(xs(p, d)));
      }
      packing.x[p][d] = xs(p, d);
    }
    if (!(std::isfinite(rs(p)) && rs(p) > 0.0)) {
      throw InputError("Packing.from_arrays: r[" + std::to_string(p) +
                       "] must be a finite radius > 0 m, got " + number_text(rs(p)));
    }
    packing.radius[p] = rs(p);
  }
  packing.spec.particles = static_cast<std::size_t>(n);
  return packing;
}

}  // namespace

void bind_packing(py::module_& m) {
  py::class_<Packing>(m, "Packing", R"(A periodic cell and its spheres (SI units).

x, r: read-only NumPy views of the packing's own memory (no copy), valid as long as the
view exists (it keeps the Packing alive). cell: a fresh copy at each access.)")
      .def_static(
          "generate",
          [](std::size_t n, std::uint64_t seed, double mean_radius, double radius_ratio,
             double packing_fraction, const py::object& progress) {
            PackingSpec spec;
            spec.particles = n;
            spec.seed = seed;
            spec.mean_radius = mean_radius;
            spec.radius_ratio = radius_ratio;
            spec.packing_fraction = packing_fraction;
            const calibrate::Progress report = python_progress(progress);
            py::gil_scoped_release release;
            return generate_packing(spec, report);
          },
          py::arg("n"), py::arg("seed") = PackingSpec{}.seed,
          py::arg("mean_radius") = PackingSpec{}.mean_radius,
          py::arg("radius_ratio") = PackingSpec{}.radius_ratio,
          py::arg("packing_fraction") = PackingSpec{}.packing_fraction,
          py::arg("progress") = py::none(),
          R"(Dense random packing of n spheres in a periodic cube, as `dempc pack` makes it.

n: spheres [-]; seed: random seed (equal arguments give bitwise-equal packings);
mean_radius [m]; radius_ratio r_max/r_min [-]; packing_fraction: solid volume / cell volume [-].
progress: optional callable receiving one line (str) about once a second.
Raises InputError for a value out of range, NumericalError if the relaxation jams.)")
      .def_static(
          "load",
          [](const py::object& path) {
            const std::string file =
                py::module_::import("os").attr("fspath")(path).cast<std::string>();
            py::gil_scoped_release release;
            return load_packing(file);
          },
          py::arg("path"),
          "A packing file (\"dempc-packing\" JSON, as `dempc pack` writes). Raises InputError "
          "naming the file and the key.")
      .def_static("from_arrays", &packing_from_arrays, py::arg("x"), py::arg("r"), py::arg("cell"),
                  R"(A packing from arrays, copied: x (N, 3) centres [m], r (N,) radii [m] and
cell (3, 3) [m], whose column d is edge vector d. Raises InputError naming the array and the
entry for a wrong shape, a non-finite value, a radius <= 0 or a cell with det <= 0.)")
      .def(
          "save",
          [](const Packing& p, const py::object& path, const std::string& format) {
            if (format != "json" && format != "binary") {
              throw InputError("format must be \"json\" or \"binary\", got \"" + format + "\"");
            }
            save_packing(p, py::module_::import("os").attr("fspath")(path).cast<std::string>(),
                         format == "binary" ? PackingFormat::binary : PackingFormat::json);
          },
          py::arg("path"), py::arg("format") = "json",
          "Writes a \"dempc-packing\" file atomically, as `dempc pack --format` does: \"json\" "
          "(readable) or \"binary\" (loads in one read); either reloads bitwise.")
      .def_property_readonly(
          "x",
          [](py::object self) {
            const Packing& p = self.cast<const Packing&>();
            return read_only_view(p.x.empty() ? nullptr : p.x.front().data(), p.x.size(), 3, self);
          },
          "Sphere centres, (N, 3) float64 [m]: a read-only view (no copy).")
      .def_property_readonly(
          "r",
          [](py::object self) {
            const Packing& p = self.cast<const Packing&>();
            return read_only_view(p.radius.data(), p.radius.size(), 1, self);
          },
          "Sphere radii, (N,) float64 [m]: a read-only view (no copy).")
      .def_property_readonly(
          "cell",
          [](const Packing& p) {
            py::array_t<double> h({3, 3});
            auto out = h.mutable_unchecked<2>();
            for (int i = 0; i < 3; ++i) {
              for (int j = 0; j < 3; ++j) out(i, j) = p.cell.h()(i, j);
            }
            return h;
          },
          "Cell edge matrix h, (3, 3) float64 [m]: column d is edge vector d. A copy.")
      .def_property_readonly(
          "spec",
          [](const Packing& p) {
            py::dict d;
            d["particles"] = p.spec.particles;
            d["mean_radius"] = p.spec.mean_radius;
            d["radius_ratio"] = p.spec.radius_ratio;
            d["packing_fraction"] = p.spec.packing_fraction;
            d["seed"] = p.spec.seed;
            return d;
          },
          "How the packing was made (generator input; informative for loaded packings): "
          "particles [-], mean_radius [m], radius_ratio [-], packing_fraction [-], seed.")
      .def_property_readonly("content_hash", &calibrate::packing_content_hash,
                             "FNV-1a 64 of the packing data (hex): the run cache's identity of "
                             "a packing given in memory or as a file.")
      .def("__len__", [](const Packing& p) { return p.x.size(); })
      .def("__repr__", [](const Packing& p) {
        return "<dempc.Packing of " + std::to_string(p.x.size()) + " spheres, cell volume " +
               number_text(p.cell.volume()) + " m^3>";
      });
}

}  // namespace dem::python
