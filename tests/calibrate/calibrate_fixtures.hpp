// Shared helpers of the calibration tests: a small packing generated once, scratch folders.
// SPDX-License-Identifier: MIT
#pragma once
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>

#include "core/packing/generator.hpp"
#include "core/statics/homogenization.hpp"

namespace dem::calibrate::testing {

/// Spheres of the test cell: small enough for a whole calibration in well under a second.
constexpr std::size_t kTestParticles = 1500;

/// The packing of every calibration test (PackingSpec defaults but N), generated once.
inline const Packing& test_packing() {
  static const Packing packing = [] {
    PackingSpec spec;
    spec.particles = kTestParticles;
    return generate_packing(spec);
  }();
  return packing;
}

/// An independent check of calibrated parameters: the test packing with one bond material,
/// straight through dem::homogenize with all six load cases.
inline Homogenization homogenize_test_packing(const BondMaterial& material, double gap_ratio) {
  Sample sample;
  sample.packing = test_packing();
  sample.phase.assign(sample.packing.x.size(), 0);
  sample.materials = {material};
  sample.bonding.gap_ratio = gap_ratio;
  return homogenize(sample, StaticSolverOptions{});
}

/// A fresh, empty folder under the system temp dir, removed when the object goes.
class ScratchFolder {
 public:
  ScratchFolder() {
    static std::atomic<int> counter{0};
    path_ =
        std::filesystem::temp_directory_path() /
        ("dempc-calibrate-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace dem::calibrate::testing
