// Box domain of the surrogate's inputs: names, transforms, bounds and the map to [-1, 1]^d.
// SPDX-License-Identifier: MIT
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "surrogate/input_transform.hpp"

namespace dem::surrogate {

/// Thrown when a point lies outside the training domain: the surrogate never extrapolates silently.
class OutOfDomain : public std::domain_error {
 public:
  OutOfDomain(std::size_t input_index, std::string input_name, double value, double lower,
              double upper);

  std::size_t input_index() const { return input_index_; }  ///< offending input [-]
  const std::string& input_name() const { return input_name_; }
  double value() const { return value_; }  ///< offending value [input units]
  double lower() const { return lower_; }  ///< domain lower bound [input units]
  double upper() const { return upper_; }  ///< domain upper bound [input units]

 private:
  std::size_t input_index_;
  std::string input_name_;
  double value_, lower_, upper_;
};

/// One input: its name, transform and bounds in original (untransformed) units.
struct InputDimension {
  std::string name;
  Transform transform = Transform::kIdentity;
  double lower = 0.0;  ///< smallest value [input units]
  double upper = 1.0;  ///< largest value [input units]
};

/// Box [lower_i, upper_i] of d inputs and the affine-after-transform map to scaled coordinates
///   z_i = 2 (t_i(x_i) - t_i(lower_i)) / (t_i(upper_i) - t_i(lower_i)) - 1,  z_i in [-1, 1],
/// on which the polynomial basis lives. A point is inside when every |z_i| <= 1 + kTolerance, i.e.
/// within 1e-9 of the (transformed) width beyond either bound.
class InputSpace {
 public:
  /// Relative tolerance of the inside test, as a fraction of the transformed width [-].
  static constexpr double kTolerance = 1e-9;

  /// @throws std::invalid_argument if there are no inputs, a name is empty or repeated, a bound
  /// is not finite, lower >= upper (zero-width domain), or lower <= 0 with Transform::kLog.
  explicit InputSpace(std::vector<InputDimension> dimensions);

  /// Smallest box holding every row of `samples` (n_samples x n_inputs).
  /// @throws std::invalid_argument on size mismatch, non-finite samples or a zero-width column.
  static InputSpace bounding_box(const std::vector<std::string>& names,
                                 const std::vector<Transform>& transforms,
                                 const Eigen::MatrixXd& samples);

  std::size_t size() const { return dimensions_.size(); }  ///< number of inputs d
  const InputDimension& operator[](std::size_t i) const { return dimensions_[i]; }
  const std::vector<InputDimension>& dimensions() const { return dimensions_; }
  std::vector<std::string> names() const;

  /// Index of the input called `name`. @throws std::invalid_argument if there is none.
  std::size_t index_of(const std::string& name) const;

  /// True when x has size() entries and each lies within the domain (with kTolerance).
  bool is_inside(const Eigen::VectorXd& x) const;

  /// @throws std::invalid_argument if x.size() != size(); OutOfDomain for the first input outside.
  void check_inside(const Eigen::VectorXd& x) const;

  /// Scaled coordinate z_i of value x_i, not clamped and not checked.
  double scaled(std::size_t i, double x) const;

  /// z = scaled coordinates of x, clamped to [-1, 1].
  /// @throws std::invalid_argument on wrong size; OutOfDomain if x is outside.
  Eigen::VectorXd to_scaled(const Eigen::VectorXd& x) const;

  /// x(z) for z in [-1, 1]^d (entries outside are clamped); the result lies in [lower, upper].
  Eigen::VectorXd from_scaled(const Eigen::VectorXd& z) const;

  /// dz_i/dx_i at x, the diagonal of the Jacobian of x -> z [1/input units].
  Eigen::VectorXd scaled_derivative(const Eigen::VectorXd& x) const;

 private:
  std::vector<InputDimension> dimensions_;
  std::vector<double> t_lower_, t_upper_;  // transformed bounds, cached for scaled()
};

}  // namespace dem::surrogate
