// The threaded solver's stopping rule ("C to the requested digits", from the energy decreases of
// CG) as a PETSc KSP convergence test, for the matrix-free CG of one load case.
// SPDX-License-Identifier: MIT
#pragma once
#include <petscksp.h>

#include "core/statics/energy_stop_rule.hpp"

namespace dem {

/// The rule of core/statics (detail::ErrorEstimate, persistence from the stiffness contrast) for
/// one case r of KSPCG with KSP_NORM_NATURAL, whose norm is sqrt(gamma), gamma = r.z: step k
/// lowers C_rr by alpha_k gamma_k / V = gamma_k^2 / (p_k.K p_k) / V, the curvature p_k.K p_k
/// coming from the operator's last product (`curvature`, set by each product of the CG).
/// Stops when the estimated remaining decrease, relative to `scale` = the largest C_rr estimate
/// (this case's, or a larger one of the cases solved before), stays below the tolerance for
/// `persistence` iterations. The threaded solver runs the cases in lockstep and takes the
/// largest C_rr over all of them; here they run one after the other.
struct EnergyStop {
  double tolerance = 0.0;  // [-]
  double volume = 0.0;     // [m^3]
  double start = 0.0;      // C_rr at zero fluctuation (affine) [Pa]
  double floor = 0.0;      // largest C_rr estimate of the cases solved before [Pa]
  int persistence = 1;
  const double* curvature = nullptr;
  // Per solve:
  detail::ErrorEstimate estimate;
  double gamma = 0.0;  // of the step not yet recorded
  int below = 0;
  double worst = 0.0;  // last estimated remaining error [-]

  /// Sets the test on `ksp` (with KSP_NORM_NATURAL); call reset() before each KSPSolve.
  void attach(KSP ksp);
  void reset(double affine_rr);
  double relaxed() const;  ///< C_rr estimate: start minus the decreases so far [Pa]

  static PetscErrorCode test(KSP ksp, PetscInt it, PetscReal norm, KSPConvergedReason* reason,
                             void* self);
};

}  // namespace dem
