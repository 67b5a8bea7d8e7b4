// Energy-decrease convergence test of the matrix-free PETSc CG.
// SPDX-License-Identifier: MIT
#include "distributed/petsc_energy_stop.hpp"

#include <algorithm>
#include <cmath>

#include "distributed/petsc_session.hpp"

namespace dem {

void EnergyStop::attach(KSP ksp) {
  petsc_check(KSPSetNormType(ksp, KSP_NORM_NATURAL), "KSPSetNormType");
  petsc_check(KSPSetConvergenceTest(ksp, test, this, nullptr), "KSPSetConvergenceTest");
}

void EnergyStop::reset(const std::vector<double>& affine_rr) {
  start = affine_rr;
  estimate.assign(start.size(), {});
  gamma = 0.0;
  below = 0;
  worst = INFINITY;
}

PetscErrorCode EnergyStop::test(KSP, PetscInt it, PetscReal norm, KSPConvergedReason* reason,
                                void* context) {
  PetscFunctionBeginUser;
  EnergyStop& s = *static_cast<EnergyStop*>(context);
  const std::size_t cases = s.start.size();
  *reason = KSP_CONVERGED_ITERATING;
  if (!std::isfinite(norm)) {
    *reason = KSP_DIVERGED_NANORINF;
    PetscFunctionReturn(0);
  }
  if (it > 0) {
    double total_curvature = 0.0;
    for (double c : *s.curvature) total_curvature += c;
    if (total_curvature > 0.0) {
      const double alpha = s.gamma / total_curvature;
      for (std::size_t r = 0; r < cases; ++r)
        s.estimate[r].decreases.push_back(
            (2.0 * alpha * (*s.descent)[r] - alpha * alpha * (*s.curvature)[r]) / s.volume);
    }
  }
  s.gamma = double(norm) * double(norm);
  // Loads that vanish (a lattice whose symmetry admits no relaxation) need no iteration.
  if (!(s.gamma > 1e-300)) {
    s.worst = 0.0;
    *reason = KSP_CONVERGED_ATOL;
    PetscFunctionReturn(0);
  }
  double scale = 0.0, remaining = 0.0;
  for (std::size_t r = 0; r < cases; ++r) {
    double relaxed = s.start[r];
    for (double decrease : s.estimate[r].decreases) relaxed -= decrease;
    scale = std::max(scale, relaxed);
    remaining = std::max(remaining, s.estimate[r].remaining());
  }
  s.worst = remaining / scale;
  s.below = s.worst <= s.tolerance ? s.below + 1 : 0;
  if (s.below >= s.persistence) *reason = KSP_CONVERGED_RTOL;
  PetscFunctionReturn(0);
}

}  // namespace dem
