// The stopping rule of the static CG solvers: "C to the requested digits", estimated from the
// energy decreases of CG (the threaded solver's, and the PETSc matrix-free one's).
// SPDX-License-Identifier: MIT
#pragma once
#include <vector>

#include "core/statics/operator_layout.hpp"

namespace dem::detail {

/// Per-case remaining-error estimate from the history of energy decreases of CG: the last decrease
/// times rho/(1 - rho), a geometric tail with ratio rho. The ratio of successive decreases grows
/// during the first iterations (from ~0.05 to ~0.5-0.8 on random packings), so rho is the larger
/// of the last two ratios plus their recent rise: without that rise the estimate stopped 1-2
/// iterations early at loose tolerances (true error 2-4x the tolerance at 1e-4), while at 1e-5 and
/// below it stops at the same iteration (measured on 5k-68k packings, K* = 1-12, gap 0.2-0.4).
struct ErrorEstimate {
  std::vector<double> decreases;  ///< of C_rr per CG step, alpha gamma / V [Pa]
  double remaining() const;       ///< INFINITY before 3 decreases
};

/// Iterations the error estimate must stay below the tolerance before CG stops, from the stiffness
/// contrast c = max / median over spheres of the trace of the translational diagonal block. Stiff
/// clusters in a soft network (inclusions 1e2-1e6 times stiffer) make CG converge in bursts: the
/// energy decreases fall geometrically for several iterations, then rise by orders of magnitude
/// when CG resolves the near-rigid motions of a cluster. Inside such a trough the geometric tail
/// reads converged while the true error is 1e2-1e3 times the tolerance (measured on 1500-sphere FCC
/// RVEs at 30 %: troughs stay below the tolerance for up to ~2 log10(c) iterations). Requiring the
/// estimate to hold that long waits out the trough; below c = 10 (one-phase packings, the paper's
/// glass/alumina) a single iteration suffices.
int persistence_for_contrast(double contrast);

/// persistence_for_contrast of the operator's diagonal blocks (1 without spheres).
int stop_persistence(const OperatorLayout& layout);
/// The same from the translational traces of all spheres' blocks, in any order (a distributed
/// operator's, gathered).
int stop_persistence(std::vector<double> traces);
/// Trace of the translational part of sphere s's diagonal block [N/m].
double translational_trace(const OperatorLayout& layout, std::size_t s);

}  // namespace dem::detail
