// The binary packing form: fixed little-endian header, raw centres and radii, FNV-1a checksum.
// SPDX-License-Identifier: MIT
#include "core/io/packing_binary.hpp"

#include <Eigen/LU>  // Cell::Cell computes det(h)
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/error.hpp"
#include "core/io/packing_io.hpp"

namespace dem {
namespace {

static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "centres must be packed triples");
static_assert(sizeof(double) == 8 && sizeof(std::uint64_t) == 8, "64-bit words expected");

constexpr std::uint32_t kBinaryVersion = 1;
constexpr std::size_t kHeaderBytes = 136;  // magic .. cell edges

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
constexpr bool kIsBigEndian = true;
#else
constexpr bool kIsBigEndian = false;
#endif

std::uint64_t to_little(std::uint64_t v) { return kIsBigEndian ? __builtin_bswap64(v) : v; }
std::uint32_t to_little(std::uint32_t v) { return kIsBigEndian ? __builtin_bswap32(v) : v; }

// Swaps the bytes of `words` 8-byte values in place.
void swap_words(void* data, std::size_t words) {
  auto* w = static_cast<std::uint64_t*>(data);
  for (std::size_t k = 0; k < words; ++k) w[k] = __builtin_bswap64(w[k]);
}

// Copies `words` 8-byte values from `from` to `to`, swapping bytes on a big-endian host.
void copy_words(void* to, const void* from, std::size_t words) {
  std::memcpy(to, from, 8 * words);
  if (kIsBigEndian) swap_words(to, words);
}

class BinaryWriter {
 public:
  explicit BinaryWriter(std::size_t bytes) { out_.reserve(bytes); }
  void bytes(const void* data, std::size_t n) { out_.append(static_cast<const char*>(data), n); }
  void u32(std::uint32_t v) {
    v = to_little(v);
    bytes(&v, 4);
  }
  void u64(std::uint64_t v) {
    v = to_little(v);
    bytes(&v, 8);
  }
  void f64(double v) {
    std::uint64_t w;
    std::memcpy(&w, &v, 8);
    u64(w);
  }
  void words(const double* data, std::size_t n) {
    const std::size_t at = out_.size();
    out_.resize(at + 8 * n);
    copy_words(out_.data() + at, data, n);
  }
  std::string& text() { return out_; }

 private:
  std::string out_;
};

class BinaryReader {
 public:
  BinaryReader(std::string_view bytes, const std::string& source)
      : bytes_(bytes), source_(source) {}
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError("packing file " + source_ + " (binary): " + what);
  }
  std::uint32_t u32(std::size_t at) const {
    std::uint32_t v;
    std::memcpy(&v, bytes_.data() + at, 4);
    return to_little(v);
  }
  std::uint64_t u64(std::size_t at) const {
    std::uint64_t v;
    std::memcpy(&v, bytes_.data() + at, 8);
    return to_little(v);
  }
  double f64(std::size_t at) const {
    const std::uint64_t w = u64(at);
    double v;
    std::memcpy(&v, &w, 8);
    return v;
  }
  double finite(std::size_t at, const std::string& field) const {
    const double v = f64(at);
    if (!std::isfinite(v)) fail(field + " must be finite, got " + std::to_string(v));
    return v;
  }

 private:
  std::string_view bytes_;
  std::string source_;
};

}  // namespace

bool is_binary_packing(std::string_view bytes) {
  return bytes.size() >= sizeof kPackingMagic &&
         std::memcmp(bytes.data(), kPackingMagic, sizeof kPackingMagic) == 0;
}

namespace {

constexpr std::uint64_t kChecksumStart = 14695981039346656037ULL;

// The checksum h carried on over `words` more 8-byte words as stored in the file.
std::uint64_t checksum_words(std::uint64_t h, const void* data, std::size_t words) {
  const char* bytes = static_cast<const char*>(data);
  for (std::size_t k = 0; k < words; ++k) {
    std::uint64_t w;
    std::memcpy(&w, bytes + 8 * k, 8);
    h = (h ^ to_little(w)) * 1099511628211ULL;
  }
  return h;
}

// Refuses a file of `file_bytes` bytes that cannot hold the header or the header's sphere count;
// returns that count. The count comes from the size first: a corrupt N must not allocate.
std::uint64_t checked_count(const BinaryReader& r, std::size_t file_bytes) {
  const std::uint32_t version = r.u32(8);
  if (version != kBinaryVersion) {
    r.fail("version must be 1, got " + std::to_string(version) +
           " (a newer dempc may have written it)");
  }
  if (r.u32(12) != 0) r.fail("reserved header word must be 0");
  const std::uint64_t n = r.u64(16);
  if (n > (file_bytes - kHeaderBytes - 8) / 32 || kHeaderBytes + 32 * n + 8 != file_bytes) {
    r.fail("size " + std::to_string(file_bytes) + " bytes does not match the header's " +
           std::to_string(n) + " spheres (144 + 32 N bytes); the file is truncated or corrupt");
  }
  return n;
}

void refuse_truncated(const BinaryReader& r, std::size_t file_bytes) {
  if (file_bytes < kHeaderBytes + 8) {
    r.fail("truncated: " + std::to_string(file_bytes) + " bytes, the header alone needs " +
           std::to_string(kHeaderBytes + 8));
  }
}

// The spec and cell from the header, then the checks of the centres and radii, already read in
// their stored byte order (swapped here on a big-endian host).
void finish(const BinaryReader& r, const char* header, Packing& packing) {
  if (kIsBigEndian && !packing.x.empty()) {
    swap_words(packing.x[0].data(), 3 * packing.x.size());
    swap_words(packing.radius.data(), packing.radius.size());
  }
  packing.spec.particles = r.u64(24);
  packing.spec.mean_radius = r.finite(32, "spec.mean_radius");
  packing.spec.radius_ratio = r.finite(40, "spec.radius_ratio");
  packing.spec.packing_fraction = r.finite(48, "spec.packing_fraction");
  packing.spec.seed = r.u64(56);
  Eigen::Matrix3d h;
  copy_words(h.data(), header + 64, 9);
  if (!h.allFinite()) r.fail("cell.edges must be finite numbers");
  try {
    packing.cell = Cell(h);
  } catch (const InputError& e) {
    r.fail(std::string("cell.edges: ") + e.what());
  }
  for (std::size_t p = 0; p < packing.x.size(); ++p) {
    if (!packing.x[p].allFinite()) {
      r.fail("spheres.x[" + std::to_string(p) + "] must be 3 finite numbers [m]");
    }
    const double radius = packing.radius[p];
    if (!(radius > 0.0) || !std::isfinite(radius)) {
      r.fail("spheres.radius[" + std::to_string(p) + "] must be a finite length > 0 m, got " +
             std::to_string(radius));
    }
  }
}

}  // namespace

std::uint64_t packing_checksum(std::string_view bytes) {
  return checksum_words(kChecksumStart, bytes.data(), bytes.size() / 8);
}

std::string packing_to_binary(const Packing& packing) {
  const std::size_t n = packing.x.size();
  if (packing.radius.size() != n) {
    throw std::invalid_argument("packing_to_binary: " + std::to_string(n) + " positions but " +
                                std::to_string(packing.radius.size()) + " radii");
  }
  BinaryWriter w(kHeaderBytes + 32 * n + 8);
  w.bytes(kPackingMagic, sizeof kPackingMagic);
  w.u32(kBinaryVersion);
  w.u32(0);
  w.u64(n);
  const PackingSpec& spec = packing.spec;
  w.u64(spec.particles);
  w.f64(spec.mean_radius);
  w.f64(spec.radius_ratio);
  w.f64(spec.packing_fraction);
  w.u64(spec.seed);
  w.words(packing.cell.h().data(), 9);  // column-major: edge vector 0, 1, 2
  if (n > 0) {
    w.words(packing.x[0].data(), 3 * n);
    w.words(packing.radius.data(), n);
  }
  w.u64(packing_checksum(w.text()));
  return std::move(w.text());
}

Packing parse_binary_packing(std::string_view bytes, const std::string& source) {
  const BinaryReader r(bytes, source);
  refuse_truncated(r, bytes.size());
  const std::uint64_t n = checked_count(r, bytes.size());
  const std::uint64_t stored = r.u64(bytes.size() - 8);
  if (packing_checksum(bytes.substr(0, bytes.size() - 8)) != stored) {
    r.fail("checksum mismatch; the file is corrupt");
  }
  Packing packing;
  packing.x.resize(n);
  packing.radius.resize(n);
  if (n > 0) {
    std::memcpy(packing.x[0].data(), bytes.data() + kHeaderBytes, 24 * n);
    std::memcpy(packing.radius.data(), bytes.data() + kHeaderBytes + 24 * n, 8 * n);
  }
  finish(r, bytes.data(), packing);
  return packing;
}

Packing read_binary_packing(InputFile& file, const std::string& source) {
  char header[kHeaderBytes];
  std::memcpy(header, kPackingMagic, sizeof kPackingMagic);
  const BinaryReader r(std::string_view(header, sizeof header), source);
  refuse_truncated(r, file.size());
  const std::size_t rest = sizeof header - sizeof kPackingMagic;
  if (file.read(header + sizeof kPackingMagic, rest) != rest) r.fail("changed while being read");
  const std::uint64_t n = checked_count(r, file.size());
  Packing packing;
  packing.x.resize(n);
  packing.radius.resize(n);
  std::uint64_t stored = 0;
  char beyond;
  if ((n > 0 && (file.read(packing.x[0].data(), 24 * n) != 24 * n ||
                 file.read(packing.radius.data(), 8 * n) != 8 * n)) ||
      file.read(&stored, 8) != 8 || file.read(&beyond, 1) != 0) {
    r.fail("changed while being read");
  }
  std::uint64_t h = checksum_words(kChecksumStart, header, kHeaderBytes / 8);
  if (n > 0) {
    h = checksum_words(h, packing.x[0].data(), 3 * n);
    h = checksum_words(h, packing.radius.data(), n);
  }
  if (h != to_little(stored)) r.fail("checksum mismatch; the file is corrupt");
  finish(r, header, packing);
  return packing;
}

}  // namespace dem
