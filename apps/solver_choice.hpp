// --solver of run and homogenize: the threaded SSOR-CG or, in an MPI build, PETSc.
// SPDX-License-Identifier: MIT
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "core/statics/static_solver.hpp"

namespace dem::app {

/// Adds --solver threaded | petsc-gamg | petsc-hypre | petsc-shell (default threaded) to `cmd`.
void add_solver_option(CLI::App* cmd, std::string& choice);

/// Sets the backend of `options` for `choice`.
/// @throws InputError for a PETSc choice in a build without MPI (-DDEM_WITH_MPI=ON).
void apply_solver_choice(const std::string& choice, StaticSolverOptions& options);

/// Whether this process writes results: rank 0 of an MPI run, or the only process.
bool writes_output();

}  // namespace dem::app
