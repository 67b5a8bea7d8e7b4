// Checks made before the first DEM run: every input valid, every output writable, enough memory.
// A command that would fail at its end fails at its start instead, with nothing written.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <string>

namespace dem::app {

/// @throws InputError naming `option` if the file at `path` could not be written: it is a folder,
/// or the nearest existing folder above it is not a writable folder. Creates nothing; "" and "-"
/// (stdout) pass.
void require_writable_file(const std::string& path, const std::string& option);

/// @throws InputError naming `option` if the folder `path` could not be created or written: it is
/// a file, or the nearest existing folder above it is not writable. Creates nothing.
void require_writable_folder(const std::string& path, const std::string& option);

/// An existing calibration table at `path` is loaded and checked, so a corrupt one is refused
/// before any run rather than at the final merge; an absent one passes (it will be created).
/// @throws InputError naming `option` and the table's own complaint.
void require_valid_table(const std::string& path, const std::string& option);

/// About 300 bytes per FFT voxel (fft_homogenize) [B].
constexpr double kBytesPerVoxel = 300.0;
/// Peak memory per sphere of a scene-driven run (packing, bond network, static solver): peak RSS
/// / N was 3.9 kB for `run` and 4.1 kB for `homogenize --fbc`-free RVEs on the bundled 20k
/// packing, rounded up [B].
constexpr double kBytesPerSphere = 5000.0;

/// @throws InputError naming `what` with both numbers if `bytes` exceed 80 % of this machine's
/// physical memory.
void require_memory(double bytes, const std::string& what);

/// require_memory for a DEM run on `spheres` spheres; `what` names where N came from.
void require_memory_for_spheres(std::size_t spheres, const std::string& what);

}  // namespace dem::app
