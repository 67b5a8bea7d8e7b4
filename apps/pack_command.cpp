// dempc pack: generate a packing once and save it, so runs and calibrations reuse it.
// SPDX-License-Identifier: MIT
#include <iostream>

#include "apps/commands.hpp"
#include "core/io/packing_io.hpp"
#include "core/packing/generator.hpp"

namespace dem::app {

void add_pack_command(CLI::App& app) {
  auto spec = std::make_shared<PackingSpec>();
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("pack", "Generate a periodic packing and save it (JSON)");
  cmd->add_option("--particles,-n", spec->particles, "Number of spheres")->required();
  cmd->add_option("--mean-radius", spec->mean_radius, "Mean radius [m]");
  cmd->add_option("--radius-ratio", spec->radius_ratio, "r_max / r_min");
  cmd->add_option("--fraction", spec->packing_fraction, "Packing fraction");
  cmd->add_option("--seed", spec->seed, "Random seed");
  cmd->add_option("--out,-o", *out, "Packing file to write")->required();
  cmd->callback([spec, out]() {
    const Packing p = generate_packing(
        *spec, [](const std::string& line) { std::cerr << "packing: " << line << "\n"; });
    save_packing(p, *out);
    const PackingStats stats = packing_stats(p);
    std::cout << "{\"particles\": " << p.x.size()
              << ", \"packing_fraction\": " << stats.packing_fraction
              << ", \"max_overlap\": " << stats.max_overlap << ", \"file\": \"" << *out << "\"}\n";
  });
}

}  // namespace dem::app
