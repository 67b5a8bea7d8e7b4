// Per-input transforms applied before scaling to [-1, 1]: identity and natural log.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

namespace dem::surrogate {

/// Map t(x) applied to one input before it is scaled to [-1, 1]. The polynomial is a polynomial in
/// t(x), so Transform::kLog makes f = a + b log(x) exactly representable at degree 1.
enum class Transform {
  kIdentity,  ///< t(x) = x
  kLog,       ///< t(x) = ln(x), requires x > 0
};

/// t(x). For kLog and x <= 0 the result is NaN or -inf (the caller checks domains first).
double apply_transform(Transform transform, double x);

/// x = t^-1(t).
double inverse_transform(Transform transform, double t);

/// dt/dx at x.
double transform_derivative(Transform transform, double x);

/// Name used in model files: "identity" or "log".
std::string transform_name(Transform transform);

/// Inverse of transform_name().
/// @throws std::invalid_argument for any other name.
Transform transform_from_name(const std::string& name);

}  // namespace dem::surrogate
