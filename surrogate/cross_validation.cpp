// Degree selection by k-fold or leave-one-out cross-validation, then the final least-squares fit.
// SPDX-License-Identifier: MIT
#include "surrogate/cross_validation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "surrogate/least_squares_fit.hpp"
#include "surrogate/polynomial_basis.hpp"

namespace dem::surrogate {

namespace {

constexpr double kRoundoffFloor = 1e-10;       // relative to max|y|, see CrossValidationOptions
constexpr double kMinOneMinusLeverage = 1e-8;  // below this a LOO error is not computable

// splitmix64 (Steele, Lea & Flood 2014): tiny, portable, well mixed.
std::uint64_t splitmix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Held-out errors (n x q) of a degree whose design is the first `terms` columns of `design`;
// false if this degree cannot be cross-validated.
bool held_out_errors(const Eigen::MatrixXd& design, Eigen::Index terms, const Eigen::MatrixXd& y,
                     const CrossValidationOptions& options, const std::vector<int>& folds,
                     Eigen::MatrixXd* errors) {
  const Eigen::Index n = design.rows();
  errors->resize(n, y.cols());
  if (options.method == CrossValidationMethod::kLeaveOneOut) {
    Eigen::MatrixXd c;
    Eigen::VectorXd h;
    if (!solve_least_squares(design.leftCols(terms), y, &c, &h)) return false;
    if (((1.0 - h.array()) < kMinOneMinusLeverage).any()) return false;
    const Eigen::MatrixXd residual = y - design.leftCols(terms) * c;
    // Closed form: the LOO error of sample s is e_s / (1 - h_ss).
    *errors = (1.0 - h.array()).inverse().matrix().asDiagonal() * residual;
    return true;
  }
  for (int f = 0; f < options.folds; ++f) {
    std::vector<Eigen::Index> train, test;
    for (Eigen::Index s = 0; s < n; ++s) {
      (folds[static_cast<std::size_t>(s)] == f ? test : train).push_back(s);
    }
    const auto n_train = static_cast<Eigen::Index>(train.size());
    if (n_train < terms) return false;
    Eigen::MatrixXd a(n_train, terms), b(n_train, y.cols());
    for (Eigen::Index r = 0; r < n_train; ++r) {
      a.row(r) = design.row(train[static_cast<std::size_t>(r)]).head(terms);
      b.row(r) = y.row(train[static_cast<std::size_t>(r)]);
    }
    Eigen::MatrixXd c;
    if (!solve_least_squares(a, b, &c)) return false;
    for (Eigen::Index s : test) {
      errors->row(s) = y.row(s) - design.row(s).head(terms) * c;
    }
  }
  return true;
}

}  // namespace

std::vector<int> fold_assignment(std::size_t sample_count, int folds, std::uint64_t seed) {
  if (folds < 2 || static_cast<std::size_t>(folds) > sample_count) {
    throw std::invalid_argument("cross-validation: " + std::to_string(folds) +
                                " folds need 2 <= folds <= " + std::to_string(sample_count) +
                                " (the number of samples)");
  }
  std::vector<std::size_t> perm(sample_count);
  std::iota(perm.begin(), perm.end(), std::size_t{0});
  std::uint64_t state = seed;
  for (std::size_t i = sample_count; i-- > 1;) {
    const std::size_t j = static_cast<std::size_t>(splitmix64(&state) % (i + 1));
    std::swap(perm[i], perm[j]);
  }
  std::vector<int> fold(sample_count);
  for (std::size_t s = 0; s < sample_count; ++s) {
    fold[perm[s]] = static_cast<int>(s % static_cast<std::size_t>(folds));
  }
  return fold;
}

PolynomialModel fit_with_cross_validation(const InputSpace& inputs,
                                          const std::vector<std::string>& output_names,
                                          const Eigen::MatrixXd& samples,
                                          const Eigen::MatrixXd& outputs,
                                          const CrossValidationOptions& options) {
  validate_training_data(inputs, output_names, samples, outputs);
  if (options.method == CrossValidationMethod::kNone) {
    throw std::invalid_argument(
        "fit_with_cross_validation: method 'none' given; use fit_polynomial for a fixed degree");
  }
  if (options.min_degree < 0 || options.max_degree < options.min_degree ||
      options.max_degree > PolynomialBasis::kMaxDegree) {
    throw std::invalid_argument(
        "fit_with_cross_validation: degrees [" + std::to_string(options.min_degree) + ", " +
        std::to_string(options.max_degree) +
        "] must satisfy 0 <= min <= max <= " + std::to_string(PolynomialBasis::kMaxDegree));
  }
  if (!(options.parsimony >= 0.0) || !std::isfinite(options.parsimony)) {
    throw std::invalid_argument("fit_with_cross_validation: parsimony must be finite and >= 0");
  }
  const std::size_t n = static_cast<std::size_t>(samples.rows());
  const std::size_t d = inputs.size();
  const std::vector<int> folds = options.method == CrossValidationMethod::kKFold
                                     ? fold_assignment(n, options.folds, options.seed)
                                     : std::vector<int>{};

  // The bases are nested, so one design matrix at the highest degree that could fit serves all.
  int top_degree = options.min_degree;
  while (top_degree < options.max_degree && PolynomialBasis::term_count(d, top_degree + 1) <= n) {
    ++top_degree;
  }
  const PolynomialBasis top_basis(d, top_degree);
  const Eigen::MatrixXd design = top_basis.design_matrix(scaled_samples(inputs, samples));

  const Eigen::Index q = outputs.cols();
  std::vector<int> tried;
  std::vector<Eigen::VectorXd> rms_rows, max_rows;
  for (int p = options.min_degree; p <= top_degree; ++p) {
    const auto terms = static_cast<Eigen::Index>(PolynomialBasis::term_count(d, p));
    Eigen::MatrixXd errors;
    if (!held_out_errors(design, terms, outputs, options, folds, &errors)) break;
    tried.push_back(p);
    rms_rows.push_back(
        (errors.colwise().squaredNorm() / static_cast<double>(n)).cwiseSqrt().transpose());
    max_rows.push_back(errors.cwiseAbs().colwise().maxCoeff().transpose());
  }
  if (tried.empty()) {
    throw std::invalid_argument(
        "fit_with_cross_validation: " + std::to_string(n) +
        " samples cannot cross-validate a degree-" + std::to_string(options.min_degree) +
        " polynomial in " + std::to_string(d) + " inputs (" +
        std::to_string(PolynomialBasis::term_count(d, options.min_degree)) +
        " terms; each training fold needs at least that many well-spread samples)");
  }

  FitReport report;
  report.method = options.method;
  report.folds =
      options.method == CrossValidationMethod::kKFold ? options.folds : static_cast<int>(n);
  report.seed = options.method == CrossValidationMethod::kKFold ? options.seed : 0;
  report.sample_count = n;
  report.degrees_tried = tried;
  report.cv_rms_by_degree.resize(static_cast<Eigen::Index>(tried.size()), q);
  for (std::size_t r = 0; r < tried.size(); ++r) {
    report.cv_rms_by_degree.row(static_cast<Eigen::Index>(r)) = rms_rows[r].transpose();
  }

  std::vector<int> degrees(static_cast<std::size_t>(q));
  std::vector<std::size_t> chosen_row(static_cast<std::size_t>(q));
  for (Eigen::Index k = 0; k < q; ++k) {
    const auto column = report.cv_rms_by_degree.col(k);
    const double best = column.minCoeff();
    const double margin =
        (1.0 + options.parsimony) * best + kRoundoffFloor * outputs.col(k).cwiseAbs().maxCoeff();
    std::size_t r = 0;
    while (column[static_cast<Eigen::Index>(r)] > margin) ++r;
    chosen_row[static_cast<std::size_t>(k)] = r;
    degrees[static_cast<std::size_t>(k)] = tried[r];
  }

  // Final fit on all samples, once per distinct chosen degree.
  const int model_degree = *std::max_element(degrees.begin(), degrees.end());
  const auto model_terms = static_cast<Eigen::Index>(PolynomialBasis::term_count(d, model_degree));
  Eigen::MatrixXd coefficients = Eigen::MatrixXd::Zero(model_terms, q);
  Eigen::MatrixXd residual(static_cast<Eigen::Index>(n), q);
  for (int p : tried) {
    std::vector<Eigen::Index> columns;
    for (Eigen::Index k = 0; k < q; ++k) {
      if (degrees[static_cast<std::size_t>(k)] == p) columns.push_back(k);
    }
    if (columns.empty()) continue;
    const auto terms = static_cast<Eigen::Index>(PolynomialBasis::term_count(d, p));
    Eigen::MatrixXd y(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(columns.size()));
    for (std::size_t c = 0; c < columns.size(); ++c) {
      y.col(static_cast<Eigen::Index>(c)) = outputs.col(columns[c]);
    }
    Eigen::MatrixXd c_p;
    if (!solve_least_squares(design.leftCols(terms), y, &c_p)) {
      // Cannot happen: a subset of these rows was already full rank during cross-validation.
      throw std::invalid_argument("fit_with_cross_validation: degree-" + std::to_string(p) +
                                  " design is rank deficient on the full sample set");
    }
    const Eigen::MatrixXd r_p = design.leftCols(terms) * c_p - y;
    for (std::size_t c = 0; c < columns.size(); ++c) {
      coefficients.col(columns[c]).head(terms) = c_p.col(static_cast<Eigen::Index>(c));
      residual.col(columns[c]) = r_p.col(static_cast<Eigen::Index>(c));
    }
  }

  for (Eigen::Index k = 0; k < q; ++k) {
    const std::size_t r = chosen_row[static_cast<std::size_t>(k)];
    OutputReport out;
    out.degree = degrees[static_cast<std::size_t>(k)];
    out.term_count = PolynomialBasis::term_count(d, out.degree);
    out.training_rms = std::sqrt(residual.col(k).squaredNorm() / static_cast<double>(n));
    out.cv_rms = rms_rows[r][k];
    out.cv_max_abs_error = max_rows[r][k];
    out.training_min = outputs.col(k).minCoeff();
    out.training_max = outputs.col(k).maxCoeff();
    report.outputs.push_back(out);
  }
  return PolynomialModel(inputs, output_names, degrees, coefficients, report);
}

}  // namespace dem::surrogate
