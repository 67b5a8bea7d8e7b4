// dempc pack: generate a packing once and save it, so runs and calibrations reuse it.
// SPDX-License-Identifier: MIT
#include <iostream>
#include <sstream>
#include <string>

#include "apps/commands.hpp"
#include "apps/preflight.hpp"
#include "apps/range_check.hpp"
#include "core/error.hpp"
#include "core/io/packing_io.hpp"
#include "core/packing/generator.hpp"

namespace dem::app {

void add_pack_command(CLI::App& app) {
  auto spec = std::make_shared<PackingSpec>();
  auto out = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("json");
  CLI::App* cmd = app.add_subcommand(
      "pack", "Generate a periodic packing and save it (JSON), or convert one (pack convert)");
  // Required unless `pack convert` runs, so checked in the callback rather than by CLI11.
  cmd->add_option("--particles,-n", spec->particles, "Number of spheres");
  cmd->add_option("--mean-radius", spec->mean_radius, "Mean radius [m]");
  cmd->add_option("--radius-ratio", spec->radius_ratio, "r_max / r_min");
  cmd->add_option("--fraction", spec->packing_fraction, "Packing fraction");
  cmd->add_option("--seed", spec->seed, "Random seed");
  cmd->add_option("--out,-o", *out, "Packing file to write");
  cmd->add_option("--format", *format,
                  "json (readable exchange format) or binary (loads in one read); scenes and "
                  "every command read either, recognised by content")
      ->check(CLI::IsMember({"json", "binary"}));
  add_pack_convert_command(*cmd);
  cmd->callback([cmd, spec, out, format]() {
    if (cmd->got_subcommand("convert")) return;
    for (const char* name : {"--particles", "--out"}) {
      if (cmd->count(name) == 0) throw CLI::RequiredError(name);
    }
    // Generation and saving need far less than a run (kPackingBytesPerSphere, not
    // kBytesPerSphere), so pack may make packings larger than one machine can solve.
    std::ostringstream what;
    what << "--particles " << spec->particles << " (generate and save, about "
         << kPackingBytesPerSphere << " B per sphere)";
    require_memory(packing_memory_estimate(spec->particles), what.str());
    const Packing p = generate_packing(
        *spec, [](const std::string& line) { std::cerr << "packing: " << line << "\n"; });
    save_packing(p, *out, *format == "binary" ? PackingFormat::binary : PackingFormat::json);
    const PackingStats stats = packing_stats(p);
    std::cout << "{\"particles\": " << p.x.size()
              << ", \"packing_fraction\": " << stats.packing_fraction
              << ", \"max_overlap\": " << stats.max_overlap << ", \"file\": \"" << *out
              << "\", \"format\": \"" << *format << "\"}\n";
  });
}

}  // namespace dem::app
