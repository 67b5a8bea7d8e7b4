// Per-input transforms applied before scaling to [-1, 1]: identity and natural log.
// SPDX-License-Identifier: MIT
#include "surrogate/input_transform.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace dem::surrogate {

double apply_transform(Transform transform, double x) {
  switch (transform) {
    case Transform::kIdentity:
      return x;
    case Transform::kLog:
      return std::log(x);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double inverse_transform(Transform transform, double t) {
  switch (transform) {
    case Transform::kIdentity:
      return t;
    case Transform::kLog:
      return std::exp(t);
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double transform_derivative(Transform transform, double x) {
  switch (transform) {
    case Transform::kIdentity:
      return 1.0;
    case Transform::kLog:
      return 1.0 / x;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::string transform_name(Transform transform) {
  switch (transform) {
    case Transform::kIdentity:
      return "identity";
    case Transform::kLog:
      return "log";
  }
  return "unknown";
}

Transform transform_from_name(const std::string& name) {
  if (name == "identity") return Transform::kIdentity;
  if (name == "log") return Transform::kLog;
  throw std::invalid_argument("unknown input transform '" + name +
                              "' (expected \"identity\" or \"log\")");
}

}  // namespace dem::surrogate
