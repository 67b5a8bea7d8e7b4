// Box domain of the surrogate's inputs: names, transforms, bounds and the map to [-1, 1]^d.
// SPDX-License-Identifier: MIT
#include "surrogate/input_space.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <utility>

namespace dem::surrogate {

namespace {

std::string format_double(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

std::string describe_input(std::size_t i, const std::string& name) {
  return "input " + std::to_string(i) + " ('" + name + "')";
}

}  // namespace

OutOfDomain::OutOfDomain(std::size_t input_index, std::string input_name, double value,
                         double lower, double upper)
    : std::domain_error(describe_input(input_index, input_name) + " = " + format_double(value) +
                        " is outside the training domain [" + format_double(lower) + ", " +
                        format_double(upper) + "]; the surrogate does not extrapolate"),
      input_index_(input_index),
      input_name_(std::move(input_name)),
      value_(value),
      lower_(lower),
      upper_(upper) {}

InputSpace::InputSpace(std::vector<InputDimension> dimensions)
    : dimensions_(std::move(dimensions)) {
  if (dimensions_.empty()) throw std::invalid_argument("InputSpace: at least one input is needed");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < dimensions_.size(); ++i) {
    const InputDimension& dim = dimensions_[i];
    const std::string where = "InputSpace: " + describe_input(i, dim.name);
    if (dim.name.empty()) throw std::invalid_argument(where + ": the name is empty");
    if (!seen.insert(dim.name).second) {
      throw std::invalid_argument(where + ": the name is used twice");
    }
    if (!std::isfinite(dim.lower) || !std::isfinite(dim.upper)) {
      throw std::invalid_argument(where + ": bounds [" + format_double(dim.lower) + ", " +
                                  format_double(dim.upper) + "] are not finite");
    }
    if (!(dim.lower < dim.upper)) {
      throw std::invalid_argument(where + ": zero-width or inverted domain [" +
                                  format_double(dim.lower) + ", " + format_double(dim.upper) +
                                  "] (need lower < upper)");
    }
    if (dim.transform == Transform::kLog && !(dim.lower > 0.0)) {
      throw std::invalid_argument(
          where + ": log transform needs lower > 0, got lower = " + format_double(dim.lower));
    }
    t_lower_.push_back(apply_transform(dim.transform, dim.lower));
    t_upper_.push_back(apply_transform(dim.transform, dim.upper));
    if (!(t_lower_.back() < t_upper_.back())) {
      // e.g. log of two values that differ only in the last bit
      throw std::invalid_argument(where + ": domain has zero width after the transform");
    }
  }
}

InputSpace InputSpace::bounding_box(const std::vector<std::string>& names,
                                    const std::vector<Transform>& transforms,
                                    const Eigen::MatrixXd& samples) {
  if (names.size() != transforms.size() ||
      static_cast<Eigen::Index>(names.size()) != samples.cols()) {
    throw std::invalid_argument("InputSpace::bounding_box: " + std::to_string(names.size()) +
                                " names, " + std::to_string(transforms.size()) +
                                " transforms and " + std::to_string(samples.cols()) +
                                " sample columns must agree");
  }
  if (samples.rows() == 0) throw std::invalid_argument("InputSpace::bounding_box: no samples");
  if (!samples.allFinite()) {
    throw std::invalid_argument("InputSpace::bounding_box: samples contain NaN or inf");
  }
  std::vector<InputDimension> dims;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto column = samples.col(static_cast<Eigen::Index>(i));
    dims.push_back({names[i], transforms[i], column.minCoeff(), column.maxCoeff()});
  }
  return InputSpace(std::move(dims));
}

std::vector<std::string> InputSpace::names() const {
  std::vector<std::string> result;
  for (const InputDimension& dim : dimensions_) result.push_back(dim.name);
  return result;
}

std::size_t InputSpace::index_of(const std::string& name) const {
  for (std::size_t i = 0; i < dimensions_.size(); ++i) {
    if (dimensions_[i].name == name) return i;
  }
  throw std::invalid_argument("InputSpace: no input is called '" + name + "'");
}

double InputSpace::scaled(std::size_t i, double x) const {
  const double t = apply_transform(dimensions_[i].transform, x);
  return 2.0 * (t - t_lower_[i]) / (t_upper_[i] - t_lower_[i]) - 1.0;
}

bool InputSpace::is_inside(const Eigen::VectorXd& x) const {
  if (static_cast<std::size_t>(x.size()) != size()) return false;
  // Written so that NaN (including log of a non-positive value) counts as outside.
  constexpr double kLimit = 1.0 + 2.0 * kTolerance;  // the scaled width is 2
  for (std::size_t i = 0; i < size(); ++i) {
    const double z = scaled(i, x[static_cast<Eigen::Index>(i)]);
    if (!(z >= -kLimit && z <= kLimit)) return false;
  }
  return true;
}

void InputSpace::check_inside(const Eigen::VectorXd& x) const {
  if (static_cast<std::size_t>(x.size()) != size()) {
    throw std::invalid_argument("InputSpace: point has " + std::to_string(x.size()) +
                                " entries, the model has " + std::to_string(size()) + " inputs");
  }
  constexpr double kLimit = 1.0 + 2.0 * kTolerance;
  for (std::size_t i = 0; i < size(); ++i) {
    const double xi = x[static_cast<Eigen::Index>(i)];
    const double z = scaled(i, xi);
    if (!(z >= -kLimit && z <= kLimit)) {
      throw OutOfDomain(i, dimensions_[i].name, xi, dimensions_[i].lower, dimensions_[i].upper);
    }
  }
}

Eigen::VectorXd InputSpace::to_scaled(const Eigen::VectorXd& x) const {
  check_inside(x);
  Eigen::VectorXd z(x.size());
  for (std::size_t i = 0; i < size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    z[k] = std::clamp(scaled(i, x[k]), -1.0, 1.0);
  }
  return z;
}

Eigen::VectorXd InputSpace::from_scaled(const Eigen::VectorXd& z) const {
  if (static_cast<std::size_t>(z.size()) != size()) {
    throw std::invalid_argument("InputSpace::from_scaled: point has " + std::to_string(z.size()) +
                                " entries, expected " + std::to_string(size()));
  }
  Eigen::VectorXd x(z.size());
  for (std::size_t i = 0; i < size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    const InputDimension& dim = dimensions_[i];
    const double zi = std::clamp(z[k], -1.0, 1.0);
    const double t = t_lower_[i] + 0.5 * (zi + 1.0) * (t_upper_[i] - t_lower_[i]);
    // Clamping keeps exp(log(lower)) from landing one ulp outside the box.
    x[k] = std::clamp(inverse_transform(dim.transform, t), dim.lower, dim.upper);
    if (zi == -1.0) x[k] = dim.lower;
    if (zi == 1.0) x[k] = dim.upper;
  }
  return x;
}

Eigen::VectorXd InputSpace::scaled_derivative(const Eigen::VectorXd& x) const {
  if (static_cast<std::size_t>(x.size()) != size()) {
    throw std::invalid_argument("InputSpace::scaled_derivative: point has " +
                                std::to_string(x.size()) + " entries, expected " +
                                std::to_string(size()));
  }
  Eigen::VectorXd dz(x.size());
  for (std::size_t i = 0; i < size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    dz[k] =
        2.0 / (t_upper_[i] - t_lower_[i]) * transform_derivative(dimensions_[i].transform, x[k]);
  }
  return dz;
}

}  // namespace dem::surrogate
