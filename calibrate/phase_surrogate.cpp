// Building, checking, saving and loading the surrogate of one packing.
// SPDX-License-Identifier: MIT
#include "calibrate/phase_surrogate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>

#include "calibrate/calibrator.hpp"
#include "calibrate/farmed_evaluations.hpp"
#include "calibrate/fnv_hash.hpp"
#include "calibrate/gap_node_design.hpp"
#include "calibrate/text_format.hpp"
#include "core/error.hpp"
#include "core/io/text_file.hpp"
#include "farm/rank_farm.hpp"
#include "surrogate/cross_validation.hpp"
#include "surrogate/model_io.hpp"
#include "surrogate/space_filling.hpp"

namespace dem::calibrate {
namespace {

constexpr const char* kKind = "dempc-phase-surrogate";

const std::vector<std::string>& output_names() {
  static const std::vector<std::string> names{surrogate_output::kNu, surrogate_output::kLogE,
                                              surrogate_output::kLogG,
                                              surrogate_output::kCoordination};
  return names;
}

void check(const SurrogateDesign& d) {
  auto positive_range = [](double lo, double hi) {
    return lo > 0.0 && hi > lo && std::isfinite(hi);
  };
  if (!positive_range(d.K_min, d.K_max)) {
    throw InputError("surrogate design: K* range [" + std::to_string(d.K_min) + ", " +
                     std::to_string(d.K_max) + "] must satisfy 0 < K_min < K_max");
  }
  if (!positive_range(d.gap_min, d.gap_max)) {
    throw InputError("surrogate design: gap range [" + std::to_string(d.gap_min) + ", " +
                     std::to_string(d.gap_max) + "] must satisfy 0 < gap_min < gap_max");
  }
  if (!(d.radius_factor > 0.0 && d.radius_factor <= 1.0)) {
    throw InputError("surrogate design: radius_factor must be in (0, 1], got " +
                     std::to_string(d.radius_factor));
  }
  if (d.samples < 16) {
    throw InputError("surrogate design: samples must be >= 16, got " + std::to_string(d.samples));
  }
  if (d.max_degree < 1 || d.max_degree > 12) {
    throw InputError("surrogate design: max_degree must be in [1, 12], got " +
                     std::to_string(d.max_degree));
  }
  if (d.folds < 2 || static_cast<std::size_t>(d.folds) > d.samples) {
    throw InputError("surrogate design: folds must be in [2, samples], got " +
                     std::to_string(d.folds));
  }
  if (d.gap_nodes == 0) return;
  if (d.gap_nodes < 2 || d.gap_nodes > 64) {
    throw InputError("surrogate design: gap_nodes must be 0 (one polynomial) or in [2, 64], got " +
                     std::to_string(d.gap_nodes));
  }
  if (d.node_K_samples < 4 || d.node_K_samples > 64) {
    throw InputError("surrogate design: node_K_samples must be in [4, 64], got " +
                     std::to_string(d.node_K_samples));
  }
  (void)gap_node_values(d);  // node_gap in the range, nodes distinct
}

// The design in (K*, gap): the box corners, then Sobol' points mapped with ln K* uniform.
Eigen::MatrixXd design_points(const SurrogateDesign& d) {
  const Eigen::MatrixXd u = surrogate::sobol_points(d.samples - 3, 2);
  Eigen::MatrixXd unit(d.samples, 2);
  unit.topRows(d.samples - 3) = u;
  unit.bottomRows(3) << 1.0, 0.0, 0.0, 1.0, 1.0, 1.0;
  Eigen::MatrixXd x(d.samples, 2);
  const double t0 = std::log(d.K_min), t1 = std::log(d.K_max);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    // Clamped so rounding of exp(ln K_max) cannot leave the box.
    x(i, 0) = std::clamp(std::exp(t0 + unit(i, 0) * (t1 - t0)), d.K_min, d.K_max);
    x(i, 1) = d.gap_min + unit(i, 1) * (d.gap_max - d.gap_min);
  }
  return x;
}

using Metadata = std::map<std::string, std::string>;

const std::string& metadata(const Metadata& m, const std::string& key) {
  const auto it = m.find(key);
  if (it == m.end()) throw InputError("not a phase surrogate: metadata." + key + " is missing");
  return it->second;
}

double metadata_number(const Metadata& m, const std::string& key) {
  const std::string& text = metadata(m, key);
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(value) || !(value > 0.0)) {
    throw InputError("phase surrogate: metadata." + key + " must be a number > 0, got '" + text +
                     "'");
  }
  return value;
}

void check_outputs(const surrogate::PolynomialModel& model, const std::string& where) {
  if (model.output_names() != output_names()) {
    throw InputError("phase surrogate" + where +
                     ": outputs must be nu, ln_E_over_E_star, ln_G_over_E_star, coordination");
  }
}

std::string decimal(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

}  // namespace

PhaseSurrogate::PhaseSurrogate(surrogate::PolynomialModel model) : model_(std::move(model)) {
  read_metadata();
  const surrogate::InputSpace& in = model_->inputs();
  if (in.size() != 2 || in[0].name != surrogate_input::kK || in[1].name != surrogate_input::kGap ||
      in[0].transform != surrogate::Transform::kLog) {
    throw InputError(std::string("phase surrogate: inputs must be [") + surrogate_input::kK +
                     " (log), " + surrogate_input::kGap + "]");
  }
  check_outputs(*model_, "");
}

PhaseSurrogate::PhaseSurrogate(surrogate::NodeModel nodes) : nodes_(std::move(nodes)) {
  read_metadata();
  if (nodes_->node_input() != surrogate_input::kGap) {
    throw InputError(std::string("phase surrogate: node_input must be ") + surrogate_input::kGap +
                     ", got " + nodes_->node_input());
  }
  const surrogate::InputSpace& in = nodes_->inputs();  // the same at every node
  if (in.size() != 1 || in[0].name != surrogate_input::kK ||
      in[0].transform != surrogate::Transform::kLog) {
    throw InputError(std::string("phase surrogate: the node models' inputs must be [") +
                     surrogate_input::kK + " (log)]");
  }
  check_outputs(nodes_->model(0), " node models");
  if (!(nodes_->nodes().front() > 0.0)) {
    throw InputError("phase surrogate: gap nodes must be > 0");
  }
}

const Metadata& PhaseSurrogate::metadata() const {
  return model_ ? model_->metadata() : nodes_->metadata();
}

void PhaseSurrogate::read_metadata() {
  const Metadata& m = metadata();
  if (calibrate::metadata(m, "kind") != kKind) {
    throw InputError("not a phase surrogate: metadata.kind is '" + calibrate::metadata(m, "kind") +
                     "', expected '" + kKind + "'");
  }
  packing_identity_ = calibrate::metadata(m, "packing");
  solver_tolerance_ = metadata_number(m, "solver_tolerance");
  radius_factor_ = metadata_number(m, "radius_factor");
  // Surrogates of flat joints, and those written before laws, carry no "law".
  const auto law = m.find("law");
  law_ = law == m.end() ? key_text(ContactLaw{}) : law->second;
}

const surrogate::PolynomialModel& PhaseSurrogate::model() const {
  if (!model_) throw std::logic_error("PhaseSurrogate::model(): a gap-node surrogate");
  return *model_;
}

const surrogate::NodeModel& PhaseSurrogate::node_model() const {
  if (!nodes_) throw std::logic_error("PhaseSurrogate::node_model(): not a gap-node surrogate");
  return *nodes_;
}

std::vector<double> PhaseSurrogate::gap_nodes() const {
  return nodes_ ? nodes_->nodes() : std::vector<double>{};
}

surrogate::OutputRange PhaseSurrogate::nu_range() const {
  if (model_) return surrogate::reachable_range(*model_, 0);
  surrogate::OutputRange all;
  for (std::size_t i = 0; i < nodes_->node_count(); ++i) {
    const surrogate::OutputRange r = surrogate::reachable_range(nodes_->model(i), 0);
    auto with_gap = [&](const Eigen::VectorXd& K) {
      return Eigen::Vector2d(K[0], nodes_->nodes()[i]);
    };
    if (i == 0 || r.min < all.min) {
      all.min = r.min;
      all.argmin = with_gap(r.argmin);
    }
    if (i == 0 || r.max > all.max) {
      all.max = r.max;
      all.argmax = with_gap(r.argmax);
    }
  }
  return all;
}

double PhaseSurrogate::cv_max_error(std::size_t output) const {
  return model_ ? model_->report().outputs.at(output).cv_max_abs_error
                : nodes_->max_cv_error(output);
}

double PhaseSurrogate::K_min() const {
  return (model_ ? model_->inputs() : nodes_->inputs())[0].lower;
}
double PhaseSurrogate::K_max() const {
  return (model_ ? model_->inputs() : nodes_->inputs())[0].upper;
}
double PhaseSurrogate::gap_min() const {
  return model_ ? model_->inputs()[1].lower : nodes_->nodes().front();
}
double PhaseSurrogate::gap_max() const {
  return model_ ? model_->inputs()[1].upper : nodes_->nodes().back();
}

bool PhaseSurrogate::is_inside(double K_star, double gap_ratio) const {
  if (model_) return model_->is_inside(Eigen::Vector2d(K_star, gap_ratio));
  const std::optional<std::size_t> node = nodes_->find_node(gap_ratio);
  return node && nodes_->model(*node).is_inside(Eigen::VectorXd::Constant(1, K_star));
}

SurrogatePrediction PhaseSurrogate::predict(double K_star, double gap_ratio) const {
  Eigen::VectorXd y;
  Eigen::MatrixXd J;
  if (model_) {
    model_->evaluate(Eigen::Vector2d(K_star, gap_ratio), &y, &J);
  } else {
    nodes_->model_at(gap_ratio).evaluate(Eigen::VectorXd::Constant(1, K_star), &y, &J);
  }
  SurrogatePrediction p;
  p.nu = y[0];
  p.E_ratio = std::exp(y[1]);
  p.G_ratio = std::exp(y[2]);
  p.coordination = y[3];
  p.dnu_dlnK = J(0, 0) * K_star;  // d/d ln K = K d/dK
  p.dlnE_dlnK = J(1, 0) * K_star;
  return p;
}

namespace {

// What the surrogate was trained on, and how.
Metadata training_metadata(const Evaluator& evaluator, const SurrogateDesign& design,
                           const std::string& design_text, std::size_t samples, double seconds) {
  Metadata metadata{
      {"kind", kKind},
      {"packing", evaluator.packing_source().identity()},
      {"solver_tolerance", decimal(evaluator.options().solver_tolerance)},
      {"radius_factor", decimal(design.radius_factor)},
      {"interface_rule", "matrix (one phase)"},
      {"design", design_text},
      {"samples", std::to_string(samples)},
      {"E_star", decimal(kTrialModulus) + " Pa (E/E*, G/E*, nu and Z do not depend on it)"},
      {"definitions",
       "lab-test means of the static stiffness: E = mean of the three uniaxial E_i, nu = mean "
       "of the six uniaxial -eps_j/eps_i, G = mean of C44 C55 C66; Z = 2 loaded bonds / loaded "
       "spheres; gap_ratio of the MEAN radius"},
      {"build_seconds", decimal(seconds)},
      {"dempc_version", DEM_VERSION},
      {"core_fingerprint", core_fingerprint()},
  };
  if (evaluator.options().law.name != ContactLawName::flat_joint) {
    metadata["law"] = key_text(evaluator.options().law);
  }
  return metadata;
}

// The evaluations of `points` (all six load cases at kTrialModulus) as rows (nu, ln E/E*,
// ln G/E*, Z), with a progress line per 16.
Eigen::MatrixXd evaluate_outputs(EvaluatorPool& pool, const std::vector<EvaluationPoint>& points,
                                 const Progress& progress) {
  std::mutex progress_lock;
  const std::string of_rank =
      farm::size() > 1 ? " of rank " + std::to_string(farm::rank()) + "'s share" : "";
  const std::vector<Evaluation> evaluations =
      evaluate_farmed(pool, points, [&](std::size_t n, std::size_t of) {
        if (progress && (n % 16 == 0 || n == of)) {
          std::lock_guard<std::mutex> guard(progress_lock);
          progress("surrogate: " + std::to_string(n) + "/" + std::to_string(of) +
                   " DEM evaluations" + of_rank);
        }
      });
  Eigen::MatrixXd y(static_cast<Eigen::Index>(points.size()), 4);
  for (Eigen::Index i = 0; i < y.rows(); ++i) {
    const Evaluation& e = evaluations[static_cast<std::size_t>(i)];
    y(i, 0) = e.nu;
    y(i, 1) = std::log(e.E / kTrialModulus);
    y(i, 2) = std::log(e.G / kTrialModulus);
    y(i, 3) = e.coordination;
  }
  return y;
}

EvaluationPoint training_point(const SurrogateDesign& design, double K_star, double gap_ratio) {
  EvaluationPoint p;
  p.material = {kTrialModulus, K_star, design.radius_factor};
  p.gap_ratio = gap_ratio;
  p.cases = LoadCases::all;
  return p;
}

PhaseSurrogate build_gap_node_surrogate(EvaluatorPool& pool, const SurrogateDesign& design,
                                        const Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<double> gaps = gap_node_values(design);
  const std::vector<double> K = node_K_values(design);
  // Node-major: the pool's jobs work through one gap at a time, each evaluator building that
  // gap's network once and restiffening it for every K*.
  std::vector<EvaluationPoint> points;
  for (const double gap : gaps) {
    for (const double K_star : K) points.push_back(training_point(design, K_star, gap));
  }
  if (progress) {
    progress(fmt("surrogate: %zu gap nodes x %zu K* = %zu DEM evaluations", gaps.size(), K.size(),
                 points.size()));
  }
  const Eigen::MatrixXd y = evaluate_outputs(pool, points, progress);

  const surrogate::InputSpace inputs(
      {{surrogate_input::kK, surrogate::Transform::kLog, design.K_min, design.K_max}});
  Eigen::MatrixXd x(static_cast<Eigen::Index>(K.size()), 1);
  for (std::size_t j = 0; j < K.size(); ++j) x(static_cast<Eigen::Index>(j), 0) = K[j];
  surrogate::CrossValidationOptions cv;
  cv.method = surrogate::CrossValidationMethod::kLeaveOneOut;
  cv.max_degree = design.max_degree;
  std::vector<surrogate::PolynomialModel> models;
  const auto n = static_cast<Eigen::Index>(K.size());
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    models.push_back(surrogate::fit_with_cross_validation(
        inputs, output_names(), x, y.middleRows(static_cast<Eigen::Index>(i) * n, n), cv));
    models.back().set_metadata({{surrogate_input::kGap, decimal(gaps[i])}});
    if (progress) {
      const surrogate::FitReport& r = models.back().report();
      progress(
          fmt("surrogate: gap node %.4g (Z %.3f): leave-one-out max nu %.1e (degree %d), "
              "E/E* %.4f %% (degree %d)",
              gaps[i], y(static_cast<Eigen::Index>(i) * n, 3), r.outputs[0].cv_max_abs_error,
              r.outputs[0].degree, 100.0 * r.outputs[1].cv_max_abs_error, r.outputs[1].degree));
    }
  }
  surrogate::NodeModel nodes(surrogate_input::kGap, gaps, std::move(models));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  Metadata metadata = training_metadata(
      pool.primary(), design,
      fmt("gap nodes (uniform in ln gap on each side of the node gap %s, 3 significant digits); "
          "at each, %zu Chebyshev-Lobatto points in ln K*; leave-one-out CV per node; answers "
          "only at the nodes",
          decimal(design.node_gap).c_str(), K.size()),
      points.size(), seconds);
  metadata["node_gap"] = decimal(design.node_gap);
  nodes.set_metadata(std::move(metadata));
  if (progress) {
    progress(
        fmt("surrogate: fitted in %.1f s; leave-one-out max over %zu nodes: nu %.1e, "
            "E/E* %.4f %%",
            seconds, gaps.size(), nodes.max_cv_error(0), 100.0 * nodes.max_cv_error(1)));
  }
  return PhaseSurrogate(std::move(nodes));
}

}  // namespace

PhaseSurrogate build_phase_surrogate(EvaluatorPool& pool, const SurrogateDesign& design,
                                     const Progress& progress) {
  check(design);
  if (design.gap_nodes > 0) return build_gap_node_surrogate(pool, design, progress);
  const auto start = std::chrono::steady_clock::now();
  const Eigen::MatrixXd x = design_points(design);
  std::vector<EvaluationPoint> points;
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    points.push_back(training_point(design, x(i, 0), x(i, 1)));
  }
  const Eigen::MatrixXd y = evaluate_outputs(pool, points, progress);

  const surrogate::InputSpace inputs({{surrogate_input::kK, surrogate::Transform::kLog,
                                       design.K_min, design.K_max},
                                      {surrogate_input::kGap, surrogate::Transform::kIdentity,
                                       design.gap_min, design.gap_max}});
  surrogate::CrossValidationOptions cv;
  cv.method = surrogate::CrossValidationMethod::kKFold;
  cv.folds = design.folds;
  cv.max_degree = design.max_degree;
  surrogate::PolynomialModel model =
      surrogate::fit_with_cross_validation(inputs, output_names(), x, y, cv);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  model.set_metadata(
      training_metadata(pool.primary(), design,
                        "4 box corners + Sobol' (Joe-Kuo) points, uniform in ln K* and gap_ratio",
                        design.samples, seconds));
  if (progress) {
    const surrogate::FitReport& r = model.report();
    char line[256];
    std::snprintf(line, sizeof line,
                  "surrogate: fitted in %.1f s; %d-fold CV RMS: nu %.1e (degree %d), E/E* %.2f %% "
                  "(degree %d)",
                  seconds, design.folds, r.outputs[0].cv_rms, r.outputs[0].degree,
                  100.0 * r.outputs[1].cv_rms, r.outputs[1].degree);
    progress(line);
  }
  return PhaseSurrogate(std::move(model));
}

surrogate::InversionResult invert_nu(const PhaseSurrogate& s, double nu, double gap_ratio) {
  surrogate::InversionTarget target;
  target.outputs = {0};
  target.values = Eigen::VectorXd::Constant(1, nu);
  surrogate::InversionOptions options;
  options.relative_tolerance = 1e-7;
  if (s.has_gap_nodes()) {
    return surrogate::invert(s.node_model().model_at(gap_ratio), target, options);
  }
  target.fixed_inputs = {{1, gap_ratio}};
  return surrogate::invert(s.model(), target, options);
}

std::string phase_surrogate_path(const std::string& folder, const std::string& packing_identity,
                                 double solver_tolerance, const SurrogateDesign& d,
                                 const ContactLaw& law) {
  // Flat-joint paths stay as before laws, so existing surrogates are found.
  const std::string law_key =
      law.name == ContactLawName::flat_joint ? std::string() : " " + key_text(law);
  const std::string key =
      std::string(kKind) + " v1 packing=" + packing_identity + law_key +
      " tolerance=" + exact(solver_tolerance) + " K=" + exact(d.K_min) + "," + exact(d.K_max) +
      " gap=" + exact(d.gap_min) + "," + exact(d.gap_max) + " lambda=" + exact(d.radius_factor) +
      " samples=" + std::to_string(d.samples) + " degree=" + std::to_string(d.max_degree) +
      " folds=" + std::to_string(d.folds) +
      (d.gap_nodes == 0 ? std::string()
                        : " gap_nodes=" + std::to_string(d.gap_nodes) + " node_K_samples=" +
                              std::to_string(d.node_K_samples) + " node_gap=" + exact(d.node_gap));
  return (std::filesystem::path(folder) / "surrogates" / (fnv1a64_hex(key) + ".json")).string();
}

void save_phase_surrogate(const PhaseSurrogate& surrogate, const std::string& path) {
  try {
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    if (surrogate.has_gap_nodes()) {
      surrogate::save_node_model(surrogate.node_model(), path);
    } else {
      surrogate::save_model(surrogate.model(), path);
    }
  } catch (const std::exception& e) {
    throw InputError("cannot write the surrogate " + path + ": " + e.what());
  }
}

PhaseSurrogate load_phase_surrogate(const std::string& path) {
  try {
    // One read decides the form: a file without "form" is one polynomial (as before forms).
    if (surrogate::load_model_form(path) == surrogate::ModelForm::kNodes) {
      return PhaseSurrogate(surrogate::load_node_model(path));
    }
    return PhaseSurrogate(surrogate::load_model(path));
  } catch (const surrogate::ModelFileError& e) {
    throw InputError(e.what());
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

PhaseSurrogate obtain_phase_surrogate(EvaluatorPool& pool, const SurrogateDesign& design,
                                      const std::string& path, bool is_rebuild,
                                      const Progress& progress, bool* is_built) {
  if (is_built) *is_built = false;
  Evaluator& evaluator = pool.primary();
  // Temporaries of this model left by writers killed before their rename.
  const std::filesystem::path file(path);
  if (farm::is_writer()) {
    remove_orphaned_temporaries(file.has_parent_path() ? file.parent_path().string() : ".",
                                file.filename().string() + ".tmp-");
  }
  if (!is_rebuild && std::filesystem::exists(path)) {
    PhaseSurrogate s = load_phase_surrogate(path);
    const bool is_same = s.packing_identity() == evaluator.packing_source().identity() &&
                         s.solver_tolerance() == evaluator.options().solver_tolerance &&
                         s.radius_factor() == design.radius_factor &&
                         s.law() == key_text(evaluator.options().law);
    if (is_same) {
      if (progress) progress("surrogate: " + path);
      return s;
    }
    if (progress) {
      progress("surrogate " + path + " was trained on another packing, tolerance, lambda or law: "
               "rebuilding it");
    }
  }
  if (progress) {
    const std::size_t samples =
        design.gap_nodes > 0 ? design.gap_nodes * design.node_K_samples : design.samples;
    progress("surrogate: building from " + std::to_string(samples) +
             " DEM evaluations (cached ones are read back)");
  }
  PhaseSurrogate s = build_phase_surrogate(pool, design, progress);
  if (farm::is_writer()) save_phase_surrogate(s, path);
  if (is_built) *is_built = true;
  return s;
}

}  // namespace dem::calibrate
