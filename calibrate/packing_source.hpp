// Where the packing of a calibration comes from: generated from a spec, or read from a file.
// SPDX-License-Identifier: MIT
#pragma once
#include <functional>
#include <optional>
#include <string>

#include "core/packing/packing.hpp"

namespace dem::calibrate {

class RunCache;

/// How the packing was obtained.
enum class PackingOrigin {
  generated,      ///< generate_packing() in this process
  packing_cache,  ///< a generated packing saved earlier next to the run cache
  file,           ///< a user's packing file
  memory,         ///< handed over in memory (tests, other libraries)
};

/// "generated", "packing-cache", "file" or "memory".
std::string to_string(PackingOrigin origin);

/// FNV-1a 64 (hex) of a packing's data: sphere count, cell edges, centres and radii, as the bits
/// of their doubles. Equal for bitwise-equal packings whatever file they came from.
std::string packing_content_hash(const Packing& packing);

/// The packing of a set of evaluations, obtained on first use. A generated packing is keyed by
/// its spec (so it need not be generated to look up cached evaluations) and, with a run cache,
/// saved in <cache folder>/packings/<hash>.json with save_packing() so that later calibrations
/// load it instead of generating it again. A packing from a file or from memory is keyed by its
/// content hash.
class PackingSource {
 public:
  static PackingSource generated(const PackingSpec& spec);
  /// @throws InputError from load_packing() if the file cannot be read.
  static PackingSource file(const std::string& path);
  static PackingSource memory(Packing packing);

  /// Canonical identity for cache keys: "spec(N=...,mean_radius=...,...)" or "content(<hash>)".
  const std::string& identity() const { return identity_; }
  /// The spec: the generator's input, or the spec stored with a loaded packing (informative).
  const PackingSpec& spec() const { return spec_; }
  bool is_generated() const { return !loaded_ && origin_ == PackingOrigin::generated; }
  const std::string& path() const { return path_; }  ///< file, if any

  /// The packing; generated (or read from the packing cache of `cache`) on first call.
  const Packing& get(RunCache* cache, const std::function<void(const std::string&)>& progress);
  bool is_loaded() const { return loaded_.has_value(); }
  PackingOrigin origin() const { return origin_; }
  /// Content hash, if known (after get(), or from the packing cache entry).
  const std::string& content_hash() const { return content_hash_; }
  /// Wall time spent obtaining the packing [s].
  double seconds() const { return seconds_; }

 private:
  PackingSource() = default;
  std::string identity_;
  PackingSpec spec_;
  std::string path_;
  PackingOrigin origin_ = PackingOrigin::generated;
  std::optional<Packing> loaded_;
  std::string content_hash_;
  double seconds_ = 0.0;
};

}  // namespace dem::calibrate
