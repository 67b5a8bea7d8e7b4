// Error types of the DEM core: bad user input versus numerical breakdown.
// SPDX-License-Identifier: MIT
#pragma once
#include <stdexcept>
#include <string>

namespace dem {

/// Bad external data (scene file, packing file, command-line value). The message names the field,
/// the value and the allowed range.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A state that cannot be computed with: degenerate cell, NaN force, a network that does not span.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dem
