// Per-packing surrogate: the dimensionless map (K*, gap) -> (nu, E/E*, G/E*, Z) of one packing.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "calibrate/evaluator_pool.hpp"
#include "surrogate/model_inversion.hpp"
#include "surrogate/node_model.hpp"
#include "surrogate/polynomial_model.hpp"

namespace dem::calibrate {

/// The training design of a phase surrogate.
struct SurrogateDesign {
  double K_min = 1.0, K_max = 50.0;     ///< K* = k_n/k_s range, sampled uniformly in ln K* [-]
  double gap_min = 0.2, gap_max = 0.8;  ///< bonding gap / MEAN sphere radius range [-]
  double radius_factor = 1.0;           ///< lambda, fixed [-]
  /// DEM evaluations: the 4 corners of the box and the first (samples - 3) Sobol' points
  /// (point 0 of Sobol' is a corner) [-], >= 16.
  std::size_t samples = 256;
  int max_degree = 10;  ///< highest total degree cross-validation may choose [-]
  int folds = 8;        ///< k of the k-fold cross-validation [-]
  /// 0: one polynomial in (ln K*, gap) over the design above. >= 2: a gap-node surrogate, for
  /// boxes where the data are too rough in the gap for one polynomial (bonds enter one by one
  /// as the gap grows): at each of gap_nodes gaps (gap_node_values()) a polynomial in ln K*
  /// alone, its degree chosen by leave-one-out CV; `samples` and `folds` are then unused [-].
  std::size_t gap_nodes = 0;
  std::size_t node_K_samples = 17;  ///< K* samples per node (node_K_values()) [-], >= 4
  double node_gap = 0.4;            ///< a gap that is always a node (the default gap) [-]
};

/// Output names of the surrogate. E/E* and G/E* are fitted as logarithms so that the fit's
/// absolute error is their relative error. All apparent values are lab-test means of
/// dem::homogenize(): E = mean of the three uniaxial E_i, nu = mean of the six uniaxial
/// nu_ij = -eps_j/eps_i, G = mean of C44, C55, C66; Z = 2 loaded bonds / loaded spheres.
namespace surrogate_output {
constexpr const char* kNu = "nu";
constexpr const char* kLogE = "ln_E_over_E_star";
constexpr const char* kLogG = "ln_G_over_E_star";
constexpr const char* kCoordination = "coordination";
}  // namespace surrogate_output

/// Input names: ln-transformed K* and the gap ratio.
namespace surrogate_input {
constexpr const char* kK = "K_star";
constexpr const char* kGap = "gap_ratio";
}  // namespace surrogate_input

/// Apparent values the surrogate predicts at one (K*, gap).
struct SurrogatePrediction {
  double nu = 0.0;            ///< [-]
  double E_ratio = 0.0;       ///< E / E* [-]
  double G_ratio = 0.0;       ///< G / E* [-]
  double coordination = 0.0;  ///< Z [-]
  double dnu_dlnK = 0.0;      ///< d nu / d ln K* at fixed gap [-]
  double dlnE_dlnK = 0.0;     ///< d ln(E/E*) / d ln K* at fixed gap [-]
};

/// A fitted surrogate of one packing and what it was trained on. E/E*, G/E*, nu and Z do not
/// depend on E*, so one surrogate serves every phase calibrated on that packing. Two forms: one
/// polynomial over the (K*, gap) box, or (has_gap_nodes()) a polynomial in ln K* at each of a
/// list of gap nodes, which answers only at those gaps (OffNode elsewhere): between nodes the
/// DEM data are rough at the 0.1 % level, beyond what the surrogate is meant to deliver, so a
/// gap between nodes is left to the DEM calibrator rather than interpolated.
class PhaseSurrogate {
 public:
  /// @throws InputError if the model lacks the inputs, outputs or metadata of a phase surrogate.
  explicit PhaseSurrogate(surrogate::PolynomialModel model);
  /// A gap-node surrogate: node input gap_ratio, node models of K_star (log) alone.
  /// @throws InputError as above, for the node model's metadata and every node's model.
  explicit PhaseSurrogate(surrogate::NodeModel nodes);

  bool has_gap_nodes() const { return nodes_.has_value(); }
  /// The one polynomial. @pre !has_gap_nodes() (std::logic_error otherwise).
  const surrogate::PolynomialModel& model() const;
  /// The node models. @pre has_gap_nodes() (std::logic_error otherwise).
  const surrogate::NodeModel& node_model() const;
  /// The gap nodes, increasing; empty for one polynomial.
  std::vector<double> gap_nodes() const;
  /// nu's range over the whole box (the nodes' ranges for a gap-node surrogate).
  surrogate::OutputRange nu_range() const;
  /// Largest cross-validated |error| of output k (over every node for a gap-node surrogate).
  double cv_max_error(std::size_t output) const;
  /// PackingSource::identity() of the training packing.
  const std::string& packing_identity() const { return packing_identity_; }
  double solver_tolerance() const { return solver_tolerance_; }  ///< of the training runs [-]
  double radius_factor() const { return radius_factor_; }        ///< lambda [-]
  /// key_text() of the contact law of the training runs (metadata "law"; flat_joint if absent).
  const std::string& law() const { return law_; }
  double K_min() const;
  double K_max() const;
  double gap_min() const;
  double gap_max() const;
  /// In the box; for a gap-node surrogate, at one of its gap nodes.
  bool is_inside(double K_star, double gap_ratio) const;

  /// @throws surrogate::OutOfDomain outside the training box (surrogate::OffNode at a gap that
  /// is not a node of a gap-node surrogate).
  SurrogatePrediction predict(double K_star, double gap_ratio) const;

 private:
  const std::map<std::string, std::string>& metadata() const;
  void read_metadata();
  std::optional<surrogate::PolynomialModel> model_;
  std::optional<surrogate::NodeModel> nodes_;
  std::string packing_identity_;
  double solver_tolerance_ = 0.0;
  double radius_factor_ = 1.0;
  std::string law_;
};

/// Evaluates the design with LoadCases::all at E* = kTrialModulus through the pool (cached:
/// a rebuild reads its runs back), over the job's MPI ranks with evaluate_farmed(), and fits
/// every output by k-fold cross-validation over degrees 1..max_degree, each output at its own
/// degree. With design.gap_nodes: node_K_values() at every gap node, node by node (an
/// evaluator rebuilds its network once per gap and only restiffens it per K*), each node's
/// outputs fitted in ln K* by leave-one-out cross-validation.
/// @param progress optional; one line per 16 evaluations and one for the fit.
/// @throws InputError for a bad design; NumericalError if a design point does not give a
/// spanning network (narrow the gap range) or a solve fails.
PhaseSurrogate build_phase_surrogate(EvaluatorPool& pool, const SurrogateDesign& design,
                                     const Progress& progress = {});

/// The K* (inputs[0]) at which the surrogate's nu equals `nu` at the gap ratio `gap_ratio`
/// (held): surrogate::invert() of the nu output to a relative tolerance of 1e-7. Batch design
/// starts each phase from it; check converged (else `reachable` gives nu's range at that gap).
/// inputs[0] of the result is K*. @throws surrogate::OffNode at a gap that is not a node.
surrogate::InversionResult invert_nu(const PhaseSurrogate& surrogate, double nu, double gap_ratio);

/// Where the surrogate of a packing lives in `folder`: <folder>/surrogates/<hash>.json, the
/// hash (FNV-1a 64) of the packing identity, the solver tolerance, the design and (other than
/// flat_joint) the contact law, so a different packing, design or law gets its own file (the
/// gap-node fields enter only when gap_nodes > 0: one-polynomial paths stay as before).
std::string phase_surrogate_path(const std::string& folder, const std::string& packing_identity,
                                 double solver_tolerance, const SurrogateDesign& design,
                                 const ContactLaw& law);

/// Writes the model file atomically (surrogate::save_model). @throws InputError naming the path.
void save_phase_surrogate(const PhaseSurrogate& surrogate, const std::string& path);

/// Reads a model file written by save_phase_surrogate().
/// @throws InputError naming the path and the key if it is unreadable or not a phase surrogate.
PhaseSurrogate load_phase_surrogate(const std::string& path);

/// The surrogate in `path` when the file exists, `is_rebuild` is false and it was trained on
/// the pool's packing at its solver tolerance with the design's lambda; otherwise one built
/// with build_phase_surrogate() and saved to `path` (by rank 0 only). `is_built` (optional)
/// says which.
/// @throws InputError if an existing file is not a phase surrogate (it is left untouched: give
/// another path or remove it), and as build_phase_surrogate().
PhaseSurrogate obtain_phase_surrogate(EvaluatorPool& pool, const SurrogateDesign& design,
                                      const std::string& path, bool is_rebuild,
                                      const Progress& progress = {}, bool* is_built = nullptr);

}  // namespace dem::calibrate
