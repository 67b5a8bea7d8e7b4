// Quality report of a surrogate fit: cross-validation and training errors per output.
// SPDX-License-Identifier: MIT
#include "surrogate/fit_report.hpp"

#include <stdexcept>

namespace dem::surrogate {

std::string cross_validation_method_name(CrossValidationMethod method) {
  switch (method) {
    case CrossValidationMethod::kNone:
      return "none";
    case CrossValidationMethod::kKFold:
      return "k-fold";
    case CrossValidationMethod::kLeaveOneOut:
      return "leave-one-out";
  }
  return "unknown";
}

CrossValidationMethod cross_validation_method_from_name(const std::string& name) {
  if (name == "none") return CrossValidationMethod::kNone;
  if (name == "k-fold") return CrossValidationMethod::kKFold;
  if (name == "leave-one-out") return CrossValidationMethod::kLeaveOneOut;
  throw std::invalid_argument("unknown cross-validation method '" + name +
                              "' (expected \"none\", \"k-fold\" or \"leave-one-out\")");
}

}  // namespace dem::surrogate
