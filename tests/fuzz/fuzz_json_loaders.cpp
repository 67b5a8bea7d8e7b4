// libFuzzer target: every JSON loader of dempc, the binary and the foreign (Yade, LAMMPS, PFC,
// CSV) packing readers, must refuse
// malformed input with its documented
// error type, never crash, hang, read out of bounds or throw anything else (an escaping exception
// aborts, which libFuzzer reports as a crash). Built with ASan + UBSan (DEM_FUZZ=ON).
// SPDX-License-Identifier: MIT
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "calibrate/calibration_table_io.hpp"
#include "calibrate/evaluation.hpp"
#include "calibrate/phase_targets_io.hpp"
#include "core/error.hpp"
#include "core/io/foreign_packing.hpp"
#include "core/io/packing_io.hpp"
#include "core/io/scene.hpp"
#include "core/io/sweep_file.hpp"
#include "surrogate/model_io.hpp"

namespace {

// Runs one loader; only `Error` (the loader's documented type) may come out.
template <typename Error, typename Load>
void refuses_only_with(Load&& load) {
  try {
    load();
  } catch (const Error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  using dem::InputError;
  // Scene files (dempc run / homogenize); paths in them are only resolved, not opened.
  refuses_only_with<InputError>([&] { dem::parse_scene(text, "fuzz-scene", "."); });
  // Sweep files (dempc sweep).
  refuses_only_with<InputError>([&] { dem::parse_sweep_file(text, "fuzz-sweep", "."); });
  // Calibration tables (dempc calibrate --table, scene materials "calibration").
  refuses_only_with<InputError>(
      [&] { dem::calibrate::parse_calibration_table(text, "fuzz-table"); });
  // Phase target files (dempc calibrate --phases).
  refuses_only_with<InputError>([&] { dem::calibrate::parse_phase_targets(text, "fuzz-phases"); });
  // Run-cache entries (the JSON stored per evaluation in the SQLite run cache).
  refuses_only_with<InputError>([&] { dem::calibrate::evaluation_from_json(text); });
  // Surrogate model files.
  refuses_only_with<dem::surrogate::ModelFileError>(
      [&] { dem::surrogate::model_from_json(text, "fuzz-model"); });
  // Packing files: the loader reads a path, so give it one.
  static const std::string path = "/tmp/dempc-fuzz-packing-" + std::to_string(::getpid());
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
    refuses_only_with<InputError>([&] { dem::load_packing(path); });
  }
  // Foreign packing files, recognised and named, without and with a cell from the caller (so that
  // files stating no cell reach the checks after it).
  using dem::PackingFileFormat;
  for (PackingFileFormat format :
       {PackingFileFormat::automatic, PackingFileFormat::yade, PackingFileFormat::lammps,
        PackingFileFormat::pfc, PackingFileFormat::csv}) {
    dem::PackingReadOptions options;
    options.format = format;
    refuses_only_with<InputError>([&] { dem::parse_packing_file(text, "fuzz-foreign", options); });
    options.cell = Eigen::Matrix3d::Identity();
    refuses_only_with<InputError>([&] { dem::parse_packing_file(text, "fuzz-foreign", options); });
  }
  // The same bytes as the body of a binary packing file (magic, then the input, then a valid
  // checksum), so that the header, size and value checks and the plausibility checks of
  // check_loaded_packing() see arbitrary data rather than stopping at the checksum. Inputs that
  // are a whole number of 8-byte words after the magic are sealed; others end in their checksum
  // test.
  std::string binary = std::string(
                           "\x89"
                           "DPK\r\n\x1a\n",
                           8) +
                       text;
  if (binary.size() % 8 == 0) {
    const std::uint64_t sum = dem::packing_checksum(binary);
    binary.append(reinterpret_cast<const char*>(&sum), 8);  // little-endian hosts (CI)
  }
  refuses_only_with<InputError>([&] { dem::parse_packing(binary, "fuzz-binary-packing"); });
  return 0;
}
