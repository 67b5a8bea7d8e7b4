// libFuzzer target: every JSON loader of dempc must refuse malformed input with its own error
// type, never crash, hang or read out of bounds (run under AddressSanitizer and UBSan).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "calibrate/calibration_table_io.hpp"
#include "core/error.hpp"
#include "core/packing_io.hpp"
#include "core/scene.hpp"
#include "surrogate/model_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    dem::parse_scene(text, "fuzz-scene", ".");
  } catch (const dem::InputError&) {
  }
  try {
    dem::calibrate::parse_calibration_table(text, "fuzz-table");
  } catch (const dem::InputError&) {
  }
  try {
    dem::surrogate::model_from_json(text, "fuzz-model");
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  // The packing loader reads files: give it one.
  static const std::string path = "/tmp/dempc-fuzz-packing-" + std::to_string(::getpid());
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
    try {
      dem::load_packing(path);
    } catch (const dem::InputError&) {
    }
  }
  return 0;
}
