// The threaded solver's stopping rule ("C to the requested digits", from the energy decreases of
// CG) as a PETSc KSP convergence test, for the matrix-free CG of the load cases side by side.
// SPDX-License-Identifier: MIT
#pragma once
#include <petscksp.h>

#include <vector>

#include "core/statics/energy_stop_rule.hpp"

namespace dem {

/// The rule of core/statics (detail::ErrorEstimate per case, persistence from the stiffness
/// contrast, errors relative to the largest C_rr estimate) for KSPCG with KSP_NORM_NATURAL on the
/// cases side by side (I (x) K): the norm is sqrt(gamma), gamma = res.z over all cases, so step k
/// has the length alpha_k = gamma_k / sum_r p_r.K p_r, and lowers case r's C_rr by
///   (2 alpha_k p_r.res_r - alpha_k^2 p_r.K p_r) / V
/// (one step length for all cases, where the threaded lockstep takes one per case), the per-case
/// dots coming from the operator's last product (`curvature`, `descent`). Stops when the largest
/// estimated remaining decrease over the cases, relative to the largest C_rr estimate, stays
/// below the tolerance for `persistence` iterations.
struct EnergyStop {
  double tolerance = 0.0;     // [-]
  double volume = 0.0;        // [m^3]
  std::vector<double> start;  // C_rr at zero fluctuation (affine) [Pa]
  int persistence = 1;
  const std::vector<double>* curvature = nullptr;
  const std::vector<double>* descent = nullptr;
  // Per solve:
  std::vector<detail::ErrorEstimate> estimate;
  double gamma = 0.0;  // of the step not yet recorded
  int below = 0;
  double worst = 0.0;  // last estimated remaining error [-]

  /// Sets the test on `ksp` (with KSP_NORM_NATURAL); call reset() before each KSPSolve.
  void attach(KSP ksp);
  void reset(const std::vector<double>& affine_rr);

  static PetscErrorCode test(KSP ksp, PetscInt it, PetscReal norm, KSPConvergedReason* reason,
                             void* self);
};

}  // namespace dem
