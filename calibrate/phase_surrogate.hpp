// Per-packing surrogate: the dimensionless map (K*, gap) -> (nu, E/E*, G/E*, Z) of one packing.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <string>

#include "calibrate/evaluator_pool.hpp"
#include "surrogate/model_inversion.hpp"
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
/// depend on E*, so one surrogate serves every phase calibrated on that packing.
class PhaseSurrogate {
 public:
  /// @throws InputError if the model lacks the inputs, outputs or metadata of a phase surrogate.
  explicit PhaseSurrogate(surrogate::PolynomialModel model);

  const surrogate::PolynomialModel& model() const { return model_; }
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
  bool is_inside(double K_star, double gap_ratio) const;

  /// @throws surrogate::OutOfDomain outside the training box.
  SurrogatePrediction predict(double K_star, double gap_ratio) const;

 private:
  surrogate::PolynomialModel model_;
  std::string packing_identity_;
  double solver_tolerance_ = 0.0;
  double radius_factor_ = 1.0;
  std::string law_;
};

/// Evaluates the design with LoadCases::all at E* = kTrialModulus through the pool (cached:
/// a rebuild reads its runs back), over the job's MPI ranks with evaluate_farmed(), and fits
/// every output by k-fold cross-validation over degrees 1..max_degree, each output at its own
/// degree.
/// @param progress optional; one line per 16 evaluations and one for the fit.
/// @throws InputError for a bad design; NumericalError if a design point does not give a
/// spanning network (narrow the gap range) or a solve fails.
PhaseSurrogate build_phase_surrogate(EvaluatorPool& pool, const SurrogateDesign& design,
                                     const Progress& progress = {});

/// The K* (inputs[0]) at which the surrogate's nu equals `nu` at the gap ratio `gap_ratio`
/// (held): surrogate::invert() of the nu output to a relative tolerance of 1e-7. Batch design
/// starts each phase from it; check converged (else `reachable` gives nu's range at that gap).
surrogate::InversionResult invert_nu(const PhaseSurrogate& surrogate, double nu, double gap_ratio);

/// Where the surrogate of a packing lives in `folder`: <folder>/surrogates/<hash>.json, the
/// hash (FNV-1a 64) of the packing identity, the solver tolerance, the design and (other than
/// flat_joint) the contact law, so a different packing, design or law gets its own file.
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
