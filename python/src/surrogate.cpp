// dempc.Surrogate: a packing's (K*, gap) -> (nu, E/E*, G/E*, Z) surrogate, loaded from its file.
// SPDX-License-Identifier: MIT
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>

#include "calibrate/phase_surrogate.hpp"
#include "core/error.hpp"
#include "python/src/bindings.hpp"
#include "surrogate/input_space.hpp"

namespace dem::python {
namespace {

using calibrate::PhaseSurrogate;
using calibrate::SurrogatePrediction;

// The fields of SurrogatePrediction, in its order, as the keys predict() returns.
constexpr const char* kPredictionNames[] = {"nu",           "E_ratio",  "G_ratio",
                                            "coordination", "dnu_dlnK", "dlnE_dlnK"};

void store(const SurrogatePrediction& p, double* out[6], std::size_t i) {
  const double values[6] = {p.nu, p.E_ratio, p.G_ratio, p.coordination, p.dnu_dlnK, p.dlnE_dlnK};
  for (int k = 0; k < 6; ++k) out[k][i] = values[k];
}

// Per output: degree, cv_rms and cv_max_abs_error; for a gap-node surrogate the largest over
// the nodes, with the per-node values beside.
py::dict cv_errors(const PhaseSurrogate& s) {
  py::dict d;
  if (!s.has_gap_nodes()) {
    const surrogate::PolynomialModel& model = s.model();
    for (std::size_t k = 0; k < model.output_count(); ++k) {
      const surrogate::OutputReport& o = model.report().outputs[k];
      py::dict entry;
      entry["degree"] = o.degree;
      entry["cv_rms"] = o.cv_rms;
      entry["cv_max_abs_error"] = o.cv_max_abs_error;
      d[py::str(model.output_names()[k])] = entry;
    }
    return d;
  }
  const surrogate::NodeModel& nodes = s.node_model();
  for (std::size_t k = 0; k < nodes.output_names().size(); ++k) {
    py::list degrees, rms, worst;
    int degree = 0;
    double rms_max = 0.0;
    for (std::size_t i = 0; i < nodes.node_count(); ++i) {
      const surrogate::OutputReport& o = nodes.model(i).report().outputs[k];
      degrees.append(o.degree);
      rms.append(o.cv_rms);
      worst.append(o.cv_max_abs_error);
      degree = std::max(degree, o.degree);
      rms_max = std::max(rms_max, o.cv_rms);
    }
    py::dict entry;
    entry["degree"] = degree;
    entry["cv_rms"] = rms_max;
    entry["cv_max_abs_error"] = nodes.max_cv_error(k);
    entry["degree_per_node"] = degrees;
    entry["cv_rms_per_node"] = rms;
    entry["cv_max_abs_error_per_node"] = worst;
    d[py::str(nodes.output_names()[k])] = entry;
  }
  return d;
}

py::dict predict(const PhaseSurrogate& s, const py::object& K_star, const py::object& gap) {
  py::module_ np = py::module_::import("numpy");
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const py::object both = np.attr("broadcast_arrays")(np.attr("asarray")(K_star, "float64"),
                                                      np.attr("asarray")(gap, "float64"));
  // The broadcast views repeat entries with stride 0; ensure() makes contiguous copies.
  const Array K = Array::ensure(both[py::int_(0)]), g = Array::ensure(both[py::int_(1)]);
  const std::vector<py::ssize_t> shape(K.shape(), K.shape() + K.ndim());
  const std::size_t n = static_cast<std::size_t>(K.size());
  std::vector<py::array_t<double>> columns;
  double* out[6];
  for (int k = 0; k < 6; ++k) {
    columns.emplace_back(shape);
    out[k] = columns.back().mutable_data();
  }
  const double* Kp = K.data();
  const double* gp = g.data();
  {
    py::gil_scoped_release release;
    try {
      for (std::size_t i = 0; i < n; ++i) store(s.predict(Kp[i], gp[i]), out, i);
    } catch (const surrogate::OutOfDomain& e) {
      throw InputError(e.what());  // as `dempc surrogate show --K --gap` refuses it
    }
  }
  py::dict result;
  for (int k = 0; k < 6; ++k) result[kPredictionNames[k]] = columns[k];
  return result;
}

double invert(const PhaseSurrogate& s, double nu, double gap) {
  if (s.has_gap_nodes() && !s.is_inside(s.K_min(), gap)) {
    throw InputError(
        "Surrogate.invert: gap must be one of the gap-node surrogate's nodes "
        "(Surrogate.gap_nodes), got " +
        std::to_string(gap));
  }
  if (!s.is_inside(s.K_min(), gap)) {
    throw InputError("Surrogate.invert: gap must be in [" + std::to_string(s.gap_min()) + ", " +
                     std::to_string(s.gap_max()) + "] (the surrogate's box), got " +
                     std::to_string(gap));
  }
  const surrogate::InversionResult r = calibrate::invert_nu(s, nu, gap);
  if (!r.converged) {
    throw InputError("Surrogate.invert: nu = " + std::to_string(nu) +
                     " is out of reach at gap ratio " + std::to_string(gap) + ": nu in [" +
                     std::to_string(r.reachable[0].min) + ", " +
                     std::to_string(r.reachable[0].max) + "] for K* in [" +
                     std::to_string(s.K_min()) + ", " + std::to_string(s.K_max()) + "]");
  }
  return r.inputs[0];
}

}  // namespace

void bind_surrogate(py::module_& m) {
  py::class_<PhaseSurrogate>(m, "Surrogate",
                             R"(The surrogate (K*, gap) -> (nu, E/E*, G/E*, Z) of one packing.

Polynomials in ln K* and the gap ratio fitted to cached DEM runs, as `dempc batch` and
`dempc surrogate build` write them (surrogates/<hash>.json); or, for a gap-node surrogate
(`--gap-nodes`), a polynomial in ln K* at each gap node, answering only at those gaps.
Apparent values are lab-test means: E = mean of the three uniaxial E_i, nu = mean of the
six uniaxial nu_ij, G = mean of C44, C55, C66; Z = 2 loaded bonds / loaded spheres. The gap is of the MEAN radius.)")
      .def_static(
          "load",
          [](const py::object& path) {
            return calibrate::load_phase_surrogate(
                py::module_::import("os").attr("fspath")(path).cast<std::string>());
          },
          py::arg("path"), "Reads a surrogate file. Raises InputError naming the file and key.")
      .def("predict", &predict, py::arg("K"), py::arg("gap"),
           R"(Predictions at K* [-] and gap ratio [-], broadcast like NumPy (scalars or arrays).

Returns a dict of float64 arrays of the broadcast shape (new arrays, owned): nu [-],
E_ratio = E/E* [-], G_ratio = G/E* [-], coordination Z [-], dnu_dlnK and dlnE_dlnK
(slopes at fixed gap) [-]. Raises InputError for a point outside the training box.)")
      .def("invert", &invert, py::kw_only(), py::arg("nu"), py::arg("gap"),
           R"(The K* [-] whose predicted nu equals nu [-] at the gap ratio gap [-], as batch design
finds it. Raises InputError if nu is out of reach there (naming the reachable range).)")
      .def_property_readonly(
          "domain",
          [](const PhaseSurrogate& s) {
            py::dict d;
            d["K_star"] = py::make_tuple(s.K_min(), s.K_max());
            d["gap_ratio"] = py::make_tuple(s.gap_min(), s.gap_max());
            return d;
          },
          "The training box: {\"K_star\": (min, max), \"gap_ratio\": (min, max)} [-].")
      .def_property_readonly(
          "gap_nodes", [](const PhaseSurrogate& s) { return py::tuple(py::cast(s.gap_nodes())); },
          "The gap nodes of a gap-node surrogate, increasing (it answers only at these gaps: "
          "predict and invert refuse others); () for one polynomial over the box [-].")
      .def_property_readonly(
          "cv_errors", &cv_errors,
          "Cross-validated errors per output (nu, ln_E_over_E_star, ln_G_over_E_star, "
          "coordination): degree, cv_rms and cv_max_abs_error in the output's units (for the ln "
          "outputs: the relative error of E/E* and G/E*). For a gap-node surrogate: the largest "
          "over the nodes (leave-one-out per node), with degree_per_node, cv_rms_per_node and "
          "cv_max_abs_error_per_node.")
      .def_property_readonly("packing_identity", &PhaseSurrogate::packing_identity,
                             "The run cache's identity of the training packing.")
      .def_property_readonly("solver_tolerance", &PhaseSurrogate::solver_tolerance,
                             "Static solver tolerance of the training runs [-].")
      .def_property_readonly("radius_factor", &PhaseSurrogate::radius_factor, "lambda [-].");
}

}  // namespace dem::python
