// The allowed range of every user-given quantity, stated once: the CLI, the writers and the
// readers check the same interval and print it the way a person writes it ("> 0", "in (-1, 0.5)").
// SPDX-License-Identifier: MIT
#pragma once
#include <limits>
#include <string>

namespace dem {

/// An interval of allowed values, each end open or closed where the physics puts it.
struct ValueRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool is_min_open = false;  ///< min itself is not allowed
  bool is_max_open = false;  ///< max itself is not allowed
  const char* unit = "";     ///< printed after the range ("Pa"), empty for [-]

  /// True if x is finite and inside.
  bool contains(double x) const;
  /// "> 0 Pa", ">= 0", "in (-1, 0.5)", "in [1e-14, 0.1]": infinite ends are left out.
  std::string text() const;
};

/// "in [min, max]" for a closed interval, written without needless digits; the form every
/// legacy (min, max) check prints. Ends at +-1e300 or beyond, or the smallest positive normal
/// number as a lower end, are read as "unbounded" / "> 0".
ValueRange closed_range(double min, double max);

/// The quantities whose range a scene, a table, a phases file and the command line share.
namespace ranges {
inline constexpr double kInf = std::numeric_limits<double>::infinity();
/// Apparent (target) Young's modulus E > 0 [Pa].
inline constexpr ValueRange kYoungModulus{0.0, kInf, true, true, "Pa"};
/// Poisson ratio of an isotropic solid, -1 < nu < 0.5 (bulk and shear moduli positive) [-].
inline constexpr ValueRange kPoissonRatio{-1.0, 0.5, true, true, ""};
/// Local bond modulus E*: normal stiffness per area k_n = E*/L [Pa]. Bounded so that bond
/// stiffnesses stay far from the under- and overflow of double precision in the static solver
/// (1e-300 ended in a non-finite stiffness); every real solid lies well inside.
inline constexpr ValueRange kBondModulus{1e-6, 1e18, false, false, "Pa"};
/// Local stiffness ratio K* = k_n / k_s [-], bounded for the same reason (k_s = k_n / K*); the
/// calibrator searches [0.2, 1e4].
inline constexpr ValueRange kStiffnessRatio{1e-6, 1e6, false, false, ""};
/// Static solver tolerance: relative residual of the conjugate-gradient solve [-].
inline constexpr ValueRange kSolverTolerance{1e-14, 0.1, false, false, ""};
/// Bonding gap over the mean sphere radius [-].
inline constexpr ValueRange kGapRatio{0.0, 10.0, false, false, ""};
/// Coordination number targeted by a calibration: bonds per sphere [-].
inline constexpr ValueRange kCoordination{0.0, 100.0, true, false, ""};
/// E* / E imposed by a free-gap calibration [-].
inline constexpr ValueRange kModulusRatio{1e-6, 1e6, false, false, ""};
/// Spheres of a packing [-]: scenes, tables and the command line stop at the same number.
inline constexpr double kMaxParticles = 1e8;
}  // namespace ranges

}  // namespace dem
