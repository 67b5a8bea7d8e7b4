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

void EnergyStop::reset(double affine_rr) {
  start = affine_rr;
  estimate.decreases.clear();
  gamma = 0.0;
  below = 0;
  worst = INFINITY;
}

double EnergyStop::relaxed() const {
  double value = start;
  for (double decrease : estimate.decreases) value -= decrease;
  return value;
}

PetscErrorCode EnergyStop::test(KSP, PetscInt it, PetscReal norm, KSPConvergedReason* reason,
                                void* context) {
  PetscFunctionBeginUser;
  EnergyStop& s = *static_cast<EnergyStop*>(context);
  *reason = KSP_CONVERGED_ITERATING;
  if (!std::isfinite(norm)) {
    *reason = KSP_DIVERGED_NANORINF;
    PetscFunctionReturn(0);
  }
  if (it > 0 && *s.curvature > 0.0)
    s.estimate.decreases.push_back(s.gamma * s.gamma / *s.curvature / s.volume);
  s.gamma = double(norm) * double(norm);
  // A load that vanishes (a lattice whose symmetry admits no relaxation) needs no iteration.
  if (!(s.gamma > 1e-300)) {
    s.worst = 0.0;
    *reason = KSP_CONVERGED_ATOL;
    PetscFunctionReturn(0);
  }
  s.worst = s.estimate.remaining() / std::max(s.floor, s.relaxed());
  s.below = s.worst <= s.tolerance ? s.below + 1 : 0;
  if (s.below >= s.persistence) *reason = KSP_CONVERGED_RTOL;
  PetscFunctionReturn(0);
}

}  // namespace dem
