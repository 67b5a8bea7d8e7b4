// Packings for calibration: generated once per spec and kept next to the run cache.
// SPDX-License-Identifier: MIT
#include "calibrate/packing_source.hpp"

#include <chrono>
#include <filesystem>
#include <sstream>

#include "calibrate/evaluator.hpp"
#include "calibrate/fnv_hash.hpp"
#include "calibrate/run_cache.hpp"
#include "core/error.hpp"
#include "core/io/packing_io.hpp"
#include "core/packing/generator.hpp"
#include "core/timing.hpp"

namespace dem::calibrate {
namespace {

// Bump when the packing-cache entry's text changes.
constexpr int kPackingEntryVersion = 1;

// Everything generate_packing() depends on: the spec, the generator's tolerance and the code.
std::string spec_identity(const PackingSpec& spec) {
  std::ostringstream s;
  s << "spec(N=" << spec.particles << ",mean_radius=" << exact(spec.mean_radius)
    << ",radius_ratio=" << exact(spec.radius_ratio)
    << ",packing_fraction=" << exact(spec.packing_fraction) << ",seed=" << spec.seed
    << ",overlap_tolerance=" << exact(kPackingOverlapTolerance) << ",dempc=" << DEM_VERSION << ")";
  return s.str();
}

// The packing-cache entry: "version=1\nfile=<name relative to the cache
// folder>\ncontent_hash=<hex>\n".
struct PackingEntry {
  std::string file, content_hash;
};

std::string entry_text(const PackingEntry& e) {
  return "version=" + std::to_string(kPackingEntryVersion) + "\nfile=" + e.file +
         "\ncontent_hash=" + e.content_hash + "\n";
}

bool parse_entry(const std::string& text, PackingEntry& e) {
  std::istringstream in(text);
  std::string line, version;
  while (std::getline(in, line)) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) return false;
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (key == "version")
      version = value;
    else if (key == "file")
      e.file = value;
    else if (key == "content_hash")
      e.content_hash = value;
    else
      return false;
  }
  return version == std::to_string(kPackingEntryVersion) && !e.file.empty() &&
         e.content_hash.size() == 16 && e.file.find("..") == std::string::npos;
}

}  // namespace

std::string to_string(PackingOrigin origin) {
  switch (origin) {
    case PackingOrigin::generated:
      return "generated";
    case PackingOrigin::packing_cache:
      return "packing-cache";
    case PackingOrigin::file:
      return "file";
    case PackingOrigin::memory:
      return "memory";
  }
  return "unknown";
}

std::string packing_content_hash(const Packing& packing) {
  Fnv1a64 h;
  const std::uint64_t n = packing.x.size();
  h.update(&n, sizeof n);
  const Eigen::Matrix3d& edges = packing.cell.h();
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) h.update(&edges(r, c), sizeof(double));
  for (const Eigen::Vector3d& x : packing.x) h.update(x.data(), 3 * sizeof(double));
  h.update(packing.radius.data(), packing.radius.size() * sizeof(double));
  return h.hex();
}

PackingSource PackingSource::generated(const PackingSpec& spec) {
  PackingSource s;
  s.spec_ = spec;
  s.origin_ = PackingOrigin::generated;
  s.identity_ = spec_identity(spec);
  return s;
}

PackingSource PackingSource::file(const std::string& path) {
  PackingSource s;
  const auto start = std::chrono::steady_clock::now();
  s.loaded_ = load_packing(path);
  s.seconds_ = seconds_since(start);
  s.path_ = path;
  s.spec_ = s.loaded_->spec;
  s.origin_ = PackingOrigin::file;
  s.content_hash_ = packing_content_hash(*s.loaded_);
  s.identity_ = "content(" + s.content_hash_ + ")";
  return s;
}

PackingSource PackingSource::memory(Packing packing) {
  PackingSource s;
  s.spec_ = packing.spec;
  s.content_hash_ = packing_content_hash(packing);
  s.loaded_ = std::move(packing);
  s.origin_ = PackingOrigin::memory;
  s.identity_ = "content(" + s.content_hash_ + ")";
  return s;
}

const Packing& PackingSource::get(RunCache* cache,
                                  const std::function<void(const std::string&)>& progress) {
  if (loaded_) return *loaded_;
  const auto start = std::chrono::steady_clock::now();
  auto generate = [&]() {
    Packing p = generate_packing(spec_, [&](const std::string& line) {
      if (progress) progress("packing: " + line);
    });
    content_hash_ = packing_content_hash(p);
    origin_ = PackingOrigin::generated;
    return p;
  };
  if (!cache) {
    loaded_ = generate();
    seconds_ = seconds_since(start);
    return *loaded_;
  }
  // The core fingerprint too: a changed generator must not be served an old packing.
  const CacheKey key{"dempc-packing v" + std::to_string(kPackingEntryVersion) +
                         " core=" + core_fingerprint() + " " + identity_,
                     "dempc-packings"};
  const std::string name = "packings/" + fnv1a64_hex(key.text) + ".json";
  const std::filesystem::path full = std::filesystem::path(cache->folder()) / name;
  for (int attempt = 0; attempt < 2 && !loaded_; ++attempt) {
    bool is_generated_here = false;
    const std::string text = cache->get_or_compute(
        key,
        [&]() {
          Packing p = generate();
          std::filesystem::create_directories(full.parent_path());
          save_packing(p, full.string());  // atomic: readers never see a partial file
          loaded_ = std::move(p);
          is_generated_here = true;
          return entry_text({name, content_hash_});
        },
        [&](const std::string& value) {
          PackingEntry e;
          return parse_entry(value, e) &&
                 std::filesystem::exists(std::filesystem::path(cache->folder()) / e.file);
        });
    if (is_generated_here) break;
    PackingEntry e;
    parse_entry(text, e);
    try {
      Packing p = load_packing((std::filesystem::path(cache->folder()) / e.file).string());
      if (p.x.size() == spec_.particles && packing_content_hash(p) == e.content_hash) {
        content_hash_ = e.content_hash;
        origin_ = PackingOrigin::packing_cache;
        loaded_ = std::move(p);
        break;
      }
    } catch (const InputError&) {
      // a damaged file: forget the entry and generate again
    }
    if (progress) progress("packing cache: " + full.string() + " is damaged; regenerating");
    cache->erase(key);
  }
  if (!loaded_) loaded_ = generate();  // the packing cache keeps failing: do without it
  seconds_ = seconds_since(start);
  return *loaded_;
}

}  // namespace dem::calibrate
