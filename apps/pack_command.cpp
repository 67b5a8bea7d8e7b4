// dempc pack: generate a packing once and save it, so runs and calibrations reuse it.
// SPDX-License-Identifier: MIT
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include "apps/commands.hpp"
#include "core/error.hpp"
#include "core/io/packing_io.hpp"
#include "core/packing/generator.hpp"

namespace dem::app {
namespace {

// MemAvailable of /proc/meminfo [bytes], or a negative value where the file is not there.
double available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  double kilobytes = 0.0;
  std::string unit;
  while (meminfo >> key >> kilobytes >> unit) {
    if (key == "MemAvailable:") return kilobytes * 1024.0;
  }
  return -1.0;
}

// Refuses a packing whose generation would not fit in the available memory, before allocating.
void check_memory(std::size_t particles) {
  const double needed = packing_memory_estimate(particles), available = available_memory_bytes();
  if (available >= 0.0 && needed > available) {
    char line[320];
    std::snprintf(line, sizeof line,
                  "--particles %zu needs about %.1f GB to generate and save (%.0f bytes per "
                  "sphere), but only %.1f GB are available (MemAvailable of /proc/meminfo); use "
                  "fewer particles",
                  particles, needed / 1e9, kPackingBytesPerSphere, available / 1e9);
    const std::string msg = line;
    throw InputError(msg);
  }
}

}  // namespace

void add_pack_command(CLI::App& app) {
  auto spec = std::make_shared<PackingSpec>();
  auto out = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("json");
  CLI::App* cmd = app.add_subcommand("pack", "Generate a periodic packing and save it (JSON)");
  cmd->add_option("--particles,-n", spec->particles, "Number of spheres")->required();
  cmd->add_option("--mean-radius", spec->mean_radius, "Mean radius [m]");
  cmd->add_option("--radius-ratio", spec->radius_ratio, "r_max / r_min");
  cmd->add_option("--fraction", spec->packing_fraction, "Packing fraction");
  cmd->add_option("--seed", spec->seed, "Random seed");
  cmd->add_option("--out,-o", *out, "Packing file to write")->required();
  cmd->add_option("--format", *format,
                  "json (readable exchange format) or binary (loads in one read); scenes and "
                  "every command read either, recognised by content")
      ->check(CLI::IsMember({"json", "binary"}));
  cmd->callback([spec, out, format]() {
    check_memory(spec->particles);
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
