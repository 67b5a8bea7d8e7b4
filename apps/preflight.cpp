// Pre-run checks of outputs, tables and memory.
// SPDX-License-Identifier: MIT
#include "apps/preflight.hpp"

#include <unistd.h>

#include <filesystem>
#include <iomanip>
#include <sstream>

#include "calibrate/calibration_table_io.hpp"
#include "core/error.hpp"

namespace dem::app {
namespace {

namespace fs = std::filesystem;

// The nearest folder at or above `path` that exists (the working folder for a relative name).
fs::path nearest_existing(fs::path path) {
  std::error_code ec;
  while (!path.empty() && !fs::exists(path, ec)) path = path.parent_path();
  return path.empty() ? fs::path(".") : path;
}

void require_writable_parent(const fs::path& target, const std::string& option) {
  const fs::path parent = nearest_existing(target.parent_path());
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) {
    throw InputError(option + " " + target.string() + ": " + parent.string() +
                     " is not a folder, so it cannot be written");
  }
  if (access(parent.c_str(), W_OK | X_OK) != 0) {
    throw InputError(option + " " + target.string() + ": the folder " + parent.string() +
                     " is not writable");
  }
}

}  // namespace

void require_writable_file(const std::string& path, const std::string& option) {
  if (path.empty() || path == "-") return;
  std::error_code ec;
  const fs::path p(path);
  if (fs::is_directory(p, ec)) throw InputError(option + " " + path + " is a folder, not a file");
  if (fs::exists(p, ec) && access(path.c_str(), W_OK) != 0) {
    throw InputError(option + " " + path + " exists and is not writable");
  }
  require_writable_parent(p, option);
}

void require_writable_folder(const std::string& path, const std::string& option) {
  std::error_code ec;
  const fs::path p(path);
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) throw InputError(option + " " + path + " is not a folder");
    if (access(path.c_str(), W_OK | X_OK) != 0) {
      throw InputError(option + " " + path + " is not writable");
    }
    return;
  }
  require_writable_parent(p, option);
}

void require_valid_table(const std::string& path, const std::string& option) {
  if (path.empty()) return;
  require_writable_file(path, option);
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  try {
    (void)calibrate::load_calibration_table(path);
  } catch (const InputError& e) {
    throw InputError(option + ": the existing table is refused, nothing was run: " + e.what());
  }
}

void require_memory(double bytes, const std::string& what) {
  const double available = static_cast<double>(sysconf(_SC_PHYS_PAGES)) * sysconf(_SC_PAGE_SIZE);
  if (available > 0.0 && bytes > 0.8 * available) {
    std::ostringstream msg;
    msg << std::fixed << std::setprecision(1) << what << " needs about " << bytes / 1e9
        << " GB, more than 80 % of this machine's " << available / 1e9 << " GB";
    throw InputError(msg.str());
  }
}

void require_memory_for_spheres(std::size_t spheres, const std::string& what) {
  std::ostringstream name;
  name << what << " (" << spheres << " spheres at about " << kBytesPerSphere / 1e3 << " kB each)";
  require_memory(kBytesPerSphere * static_cast<double>(spheres), name.str());
}

}  // namespace dem::app
