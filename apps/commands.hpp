// The subcommands of dempc. Each registers itself on the CLI11 app and runs from its callback.
// SPDX-License-Identifier: MIT
#pragma once
#include <CLI/CLI.hpp>

namespace dem::app {

void add_run_command(CLI::App& app);    ///< dempc run SCENE.json
void add_bench_command(CLI::App& app);  ///< dempc bench
void add_pack_command(CLI::App& app);   ///< dempc pack --particles N --out FILE
/// dempc pack convert IN --out FILE (under `pack`)
void add_pack_convert_command(CLI::App& pack);
void add_homogenize_command(CLI::App& app);  ///< dempc homogenize SCENE.json (RVEs)
void add_sweep_command(CLI::App& app);       ///< dempc sweep SWEEP.json
void add_continuum_command(CLI::App& app);   ///< dempc continuum SCENE.json | --sweep SWEEP.json
void add_calibrate_command(CLI::App& app);  ///< dempc calibrate --name N --E E --nu NU
void add_batch_command(CLI::App& app);      ///< dempc batch PHASES.json
void add_surrogate_command(CLI::App& app);  ///< dempc surrogate build|show
void add_table_command(CLI::App& app);      ///< dempc table list|show
void add_export_command(CLI::App& app);     ///< dempc export TABLE PHASE --to CODE

}  // namespace dem::app
