// Yade's default sphere kinematics (ScGeom6D avoidGranularRatcheting=True) on a bond network:
// a non-symmetric operator, solved apart from the symmetric solver.
// SPDX-License-Identifier: MIT
#pragma once
#include <vector>

#include "core/network/bond_network.hpp"
#include "core/statics/bond_operator.hpp"
#include "core/types.hpp"

namespace dem {

/// Linearised Yade 2023.02a kinematics about the unstressed state (pkg/dem/ScGeom.cpp,
/// ScGeom::getIncidentVel; Law2_ScGeom6D_CohFrictPhys_CohesionMoment). Per bond between spheres
/// i, j of radii R_i, R_j, centre distance d, unit normal n from i to j, P = I - n n^T:
///   du = G l + w_j - w_i                                     (relative translation)
///   normal:  dn = n . du                                     (from the distance, both modes)
///   shear:   ds = P (alpha du) + c_i n x theta_i + c_j n x theta_j
///            True:  alpha = (R_i + R_j) / d, rotation arms c = R (the radii)
///            False: alpha = 1, c = R + g/2 (the contact point mid-gap, g = d - R_i - R_j)
///   bending P (theta_j - theta_i), twisting n . (theta_j - theta_i), as BondOperator.
/// Forces and torques act at the contact point mid-gap (applyForceAtContactPoint) in both modes,
/// so the bond operator is B_F^T D B_k: B_F the mid-gap (False) kinematics, B_k the chosen one;
/// for True it is not symmetric. Shear increments rotated with the normal (ScGeom::rotate) are
/// second order about a force-free state and drop out. alpha d = R_i + R_j makes a rigid
/// rotation strain no bond in either mode.
struct RatchetingSolverOptions {
  bool avoid_granular_ratcheting = true;  ///< false: the symmetric kinematics (a check)
  /// Stop when |K q - b| <= tolerance |f| for every load case: b the macro load, f the bonds'
  /// contributions to it before they cancel at the spheres ((sum_b |f_b|^2)^1/2) [-].
  double tolerance = 1e-10;
  int max_iterations = 20000;
  int cases = 6;  ///< 6: every Voigt strain; 3: the normal ones (columns 0-2 of C)
};

struct RatchetingSolution {
  /// Column k: the Love-Weber stress of the equilibrium under unit Voigt strain k (engineering
  /// shear), tension positive [Pa]: sigma = (1/V) sum_b f_b (x) l_b, f_b the force on i, its
  /// symmetric part in Voigt order. C itself is not symmetrised (K is not symmetric).
  Matrix6d C = Matrix6d::Zero();
  int iterations = 0;              ///< largest BiCGStab iteration count over the cases
  double relative_residual = 0.0;  ///< max over cases at exit [-]
  double asymmetry = 0.0;          ///< max |C - C^T| / max |C| before symmetrising [-]
  bool converged = false;
};

/// Solves the loaded network of `op` (built from `bonds` on spheres of radii `radius` [m]) under
/// the kinematics of `options` by BiCGStab, preconditioned by the inverse 6x6 diagonal blocks of
/// the same operator: the cases in lockstep (one pass over the bonds for all their products),
/// one group of cases per thread, each case with serial sums in bond order: bitwise the same
/// result for any thread count.
RatchetingSolution solve_ratcheting(const BondOperator& op, const std::vector<Bond>& bonds,
                                    const std::vector<double>& radius,
                                    const RatchetingSolverOptions& options = {});

}  // namespace dem
