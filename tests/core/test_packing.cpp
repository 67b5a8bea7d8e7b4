// Packing generation (fraction, radii, overlaps, determinism) and packing files (round trip).
// SPDX-License-Identifier: MIT
#include <unistd.h>

#include <Eigen/LU>
#include <array>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "core/error.hpp"
#include "core/io/packing_io.hpp"
#include "core/packing/generator.hpp"
#include "core/packing/neighbour_search.hpp"
#include "core/types.hpp"

namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;

dem::PackingSpec small_spec(std::size_t particles = 1000, std::uint64_t seed = 1) {
  dem::PackingSpec spec;
  spec.particles = particles;
  spec.seed = seed;
  return spec;
}

bool same_bits(const dem::Packing& a, const dem::Packing& b) {
  // memcmp must not see the null data() of an empty vector (UBSan: nonnull argument).
  return a.x.size() == b.x.size() && a.radius.size() == b.radius.size() &&
         (a.x.empty() ||
          std::memcmp(a.x.data(), b.x.data(), a.x.size() * sizeof(Eigen::Vector3d)) == 0) &&
         (a.radius.empty() ||
          std::memcmp(a.radius.data(), b.radius.data(), a.radius.size() * sizeof(double)) == 0) &&
         std::memcmp(a.cell.h().data(), b.cell.h().data(), 9 * sizeof(double)) == 0;
}

// A fresh path in the system temporary folder, removed again by the destructor.
struct TempFile {
  std::string path;
  explicit TempFile(const std::string& name)
      : path((std::filesystem::temp_directory_path() /
              ("dempc_test_packing_" + std::to_string(::getpid()) + "_" + name))
                 .string()) {}
  ~TempFile() { std::filesystem::remove(path); }
  void write(const std::string& text) const { std::ofstream(path, std::ios::binary) << text; }
};

// The 1000-sphere default packing, generated once for the file tests.
const dem::Packing& shared_packing() {
  static const dem::Packing packing = dem::generate_packing(small_spec());
  return packing;
}

// Text of a valid packing file for `packing`, as a JSON document to edit.
nlohmann::json saved_json(const dem::Packing& packing) {
  TempFile file("doc.json");
  dem::save_packing(packing, file.path);
  std::ifstream in(file.path);
  return nlohmann::json::parse(in);
}

// load_packing() of `doc` must throw InputError whose message contains every one of `parts`.
void check_rejected(const std::string& text, std::initializer_list<const char*> parts) {
  TempFile file("bad.json");
  file.write(text);
  CHECK_THROWS_AS(dem::load_packing(file.path), dem::InputError);
  try {
    dem::load_packing(file.path);
  } catch (const dem::InputError& e) {
    const std::string message = e.what();
    CHECK_THAT(message, Contains(file.path));
    for (const char* part : parts) CHECK_THAT(message, Contains(part));
  }
}

}  // namespace

TEST_CASE("A generated packing fills a cube at exactly the specified packing fraction",
          "[core][packing]") {
  // The edge is a = cbrt(sum(4/3 pi r^3) / phi), so phi is met up to the rounding of a cube root
  // and of the two summations (a few ulp).
  for (const double fraction : {0.62, 0.5}) {
    dem::PackingSpec spec = small_spec();
    spec.packing_fraction = fraction;
    const dem::Packing p = dem::generate_packing(spec);
    REQUIRE(p.x.size() == spec.particles);
    REQUIRE(p.radius.size() == spec.particles);
    const Eigen::Matrix3d& h = p.cell.h();
    CHECK(h(0, 0) == h(1, 1));
    CHECK(h(0, 0) == h(2, 2));
    CHECK((h - h.diagonal().asDiagonal().toDenseMatrix()).isZero(0.0));
    CHECK_THAT(dem::packing_stats(p).packing_fraction, WithinRel(fraction, 1e-13));
    CHECK(p.spec.packing_fraction == fraction);
    CHECK(p.spec.particles == spec.particles);
  }
}

TEST_CASE("Generated radii lie in [r_min, r_max] and average exactly the mean radius",
          "[core][packing]") {
  // r_min = 2 rbar / (1 + ratio), r_max = ratio r_min; the radii are the N midpoint quantiles
  // r_min + (k + 1/2)/N (r_max - r_min), so their mean is rbar up to rounding and the extremes
  // are half a quantile step inside the bounds.
  dem::PackingSpec spec = small_spec(800);
  spec.radius_ratio = 2.5;
  spec.mean_radius = 3.0e-3;
  const dem::Packing p = dem::generate_packing(spec);
  const double r_min = 2.0 * spec.mean_radius / (1.0 + spec.radius_ratio);
  const double r_max = spec.radius_ratio * r_min;
  const double step = (r_max - r_min) / static_cast<double>(spec.particles);
  const dem::PackingStats stats = dem::packing_stats(p);
  CHECK_THAT(stats.r_min, WithinRel(r_min + 0.5 * step, 1e-12));
  CHECK_THAT(stats.r_max, WithinRel(r_max - 0.5 * step, 1e-12));
  const double mean = std::accumulate(p.radius.begin(), p.radius.end(), 0.0) / p.radius.size();
  CHECK_THAT(mean, WithinRel(spec.mean_radius, 1e-12));
  // Uniform: each quarter of [r_min, r_max] holds a quarter of the spheres.
  std::array<int, 4> quarter{};
  for (double r : p.radius)
    ++quarter[std::min(3, static_cast<int>((r - r_min) / (r_max - r_min) * 4))];
  for (int q : quarter) CHECK(q == 200);
}

TEST_CASE("Generated spheres overlap by less than the stated tolerance", "[core][packing]") {
  // The generator promises max overlap <= kPackingOverlapTolerance * mean radius; it relaxes
  // inflated radii, so in fact no pair overlaps at all. Checked over all images with
  // find_neighbour_pairs, independently of the generator's own lists.
  for (const double ratio : {1.0, 1.66, 4.0}) {
    dem::PackingSpec spec = small_spec(1500, 3);
    spec.radius_ratio = ratio;
    const dem::Packing p = dem::generate_packing(spec);
    const dem::PackingStats stats = dem::packing_stats(p);
    CHECK(stats.max_overlap <= dem::kPackingOverlapTolerance * spec.mean_radius);
    CHECK(stats.mean_overlap <= stats.max_overlap);
    const auto pairs = dem::find_neighbour_pairs(p.cell, p.x, p.radius, 0.0);
    for (const auto& pair : pairs) {
      CHECK(pair.surface_gap >= -dem::kPackingOverlapTolerance * spec.mean_radius);
    }
    // Dense: most spheres nearly touch a neighbour (gap below 5 % of the mean radius).
    const auto close = dem::find_neighbour_pairs(p.cell, p.x, p.radius, 0.05 * spec.mean_radius);
    CHECK(2.0 * close.size() / p.x.size() > 3.0);
  }
}

TEST_CASE("Generated positions are wrapped into the cell and sorted along a space-filling curve",
          "[core][packing]") {
  const dem::Packing p = shared_packing();
  const double edge = p.cell.h()(0, 0);
  for (const auto& x : p.x) {
    CHECK((x.array() >= 0.0).all());
    CHECK((x.array() < edge).all());
  }
  // Morton order: consecutive spheres are near each other. For a random order the mean step
  // would be about 0.66 edge; Z-order over 1000 spheres (9^3 bins) gives about 0.16 edge.
  double step = 0.0;
  for (std::size_t k = 1; k < p.x.size(); ++k) step += (p.x[k] - p.x[k - 1]).norm();
  CHECK(step / (p.x.size() - 1) < 0.25 * edge);
}

TEST_CASE("Packing generation is deterministic: same seed same packing, other seed another",
          "[core][packing]") {
  const dem::Packing a = dem::generate_packing(small_spec(700, 11));
  const dem::Packing b = dem::generate_packing(small_spec(700, 11));
  const dem::Packing c = dem::generate_packing(small_spec(700, 12));
  CHECK(same_bits(a, b));
  CHECK_FALSE(same_bits(a, c));
  CHECK(a.cell.h() == c.cell.h());  // the cell depends on the radii only, not on the seed
}

TEST_CASE("Packing generation gives identical bits on one and on two OpenMP threads",
          "[core][packing]") {
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const dem::Packing one = dem::generate_packing(small_spec(2000, 5));
  omp_set_num_threads(2);
  const dem::Packing two = dem::generate_packing(small_spec(2000, 5));
  omp_set_num_threads(threads);
  CHECK(same_bits(one, two));
#else
  SUCCEED("built without OpenMP");
#endif
}

TEST_CASE("The neighbour search finds exactly the pairs of a brute-force search, in its order",
          "[core][packing]") {
  // Brute force: every j >= i and every image n in [-3, 3]^3 (the cells below are at least a
  // third of the search range wide), kept when |l| - r_i - r_j <= g with l computed as
  // cell.branch() does from the wrapped centres; image positive when j == i. Sorted by
  // (i, j, image), it must equal the search's list, gaps bitwise, for one and two threads.
  // Trials 6 and 7 put some centres hundreds of cell widths out (image shifts beyond a byte).
  std::mt19937_64 rng(3);
  auto u = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  for (int trial = 0; trial < 8; ++trial) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
    if (trial % 2 == 1) h(0, 1) = 0.3, h(1, 2) = -0.2, h(0, 2) = 0.25;  // sheared
    const std::size_t n = trial < 4 || trial >= 6 ? 300 : 7;            // 7: narrow cell
    std::vector<Eigen::Vector3d> x(n);
    std::vector<double> r(n);
    for (std::size_t p = 0; p < n; ++p) {
      x[p] = h * Eigen::Vector3d(u(), u(), u()) + Eigen::Vector3d(u() - 0.5, 0.0, 2.0 * u());
      if (trial >= 6 && p % 3 == 0) x[p] += h * Eigen::Vector3d(300.0, -200.0, 0.0);
      r[p] = (trial < 4 || trial >= 6 ? 0.03 : 0.2) * (0.6 + 0.8 * u());
    }
    const dem::Cell cell(h);
    const double gap = trial < 4 || trial >= 6 ? 0.02 : 0.1;
    std::vector<dem::NeighbourPair> expected;
    for (std::uint32_t i = 0; i < n; ++i) {
      for (std::uint32_t j = i; j < n; ++j) {
        const Eigen::Vector3i si = cell.image_of(x[i]), sj = cell.image_of(x[j]);
        const Eigen::Vector3d wi = x[i] - cell.h() * si.cast<double>();
        const Eigen::Vector3d wj = x[j] - cell.h() * sj.cast<double>();
        for (int a = -3; a <= 3; ++a)
          for (int b = -3; b <= 3; ++b)
            for (int c = -3; c <= 3; ++c) {
              const Eigen::Vector3i m(a, b, c);  // image of wrapped j
              if (j == i && !(a > 0 || (a == 0 && (b > 0 || (b == 0 && c > 0))))) continue;
              const double g = cell.branch(wi, wj, m).norm() - r[i] - r[j];
              if (g <= gap) expected.push_back({i, j, m - sj + si, g});
            }
      }
    }
    std::sort(expected.begin(), expected.end(), [](const auto& p, const auto& q) {
      return std::tie(p.i, p.j, p.image[0], p.image[1], p.image[2]) <
             std::tie(q.i, q.j, q.image[0], q.image[1], q.image[2]);
    });
#ifdef _OPENMP
    const int threads = omp_get_max_threads();
    for (const int t : {1, 2}) {
      omp_set_num_threads(t);
#endif
      const auto found = dem::find_neighbour_pairs(cell, x, r, gap);
      REQUIRE(found.size() == expected.size());
      for (std::size_t k = 0; k < found.size(); ++k) {
        CHECK(found[k].i == expected[k].i);
        CHECK(found[k].j == expected[k].j);
        CHECK(found[k].image == expected[k].image);
        CHECK(std::memcmp(&found[k].surface_gap, &expected[k].surface_gap, sizeof(double)) == 0);
      }
#ifdef _OPENMP
    }
    omp_set_num_threads(threads);
#endif
  }
}

TEST_CASE("Tiny packings, whose cell is narrower than the search range, are still overlap-free",
          "[core][packing]") {
  // With N this small the cube edge is a few radii: a sphere meets several images of another
  // (and of itself), so the generator takes its find_neighbour_pairs path. One sphere fits its
  // cube without touching its own images only up to the simple-cubic fraction pi/6 = 0.524.
  for (const auto& [n, fraction] :
       std::vector<std::pair<std::size_t, double>>{{1, 0.5}, {2, 0.62}, {5, 0.5}, {30, 0.62}}) {
    dem::PackingSpec spec = small_spec(n, 2);
    spec.packing_fraction = fraction;
    const dem::Packing p = dem::generate_packing(spec);
    const dem::PackingStats stats = dem::packing_stats(p);
    CHECK(p.x.size() == n);
    CHECK(stats.max_overlap <= dem::kPackingOverlapTolerance * p.spec.mean_radius);
    CHECK_THAT(stats.packing_fraction, WithinRel(fraction, 1e-13));
  }
  dem::PackingSpec one = small_spec(1);
  one.packing_fraction = 0.6;  // above pi/6: the sphere must overlap its own images
  CHECK_THROWS_AS(dem::generate_packing(one), dem::NumericalError);
}

TEST_CASE("Packing generation rejects out-of-range specs, naming the field",
          "[core][packing][errors]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto rejects = [](const dem::PackingSpec& spec, const char* field) {
    CHECK_THROWS_AS(dem::generate_packing(spec), dem::InputError);
    CHECK_THROWS_WITH(dem::generate_packing(spec), Contains(field));
  };
  dem::PackingSpec s = small_spec(100);
  s.particles = 0;
  rejects(s, "particles");
  for (const double r : {0.0, -1e-4, nan, inf}) {
    s = small_spec(100);
    s.mean_radius = r;
    rejects(s, "mean_radius");
  }
  for (const double ratio : {0.99, 10.5, nan, -1.0}) {
    s = small_spec(100);
    s.radius_ratio = ratio;
    rejects(s, "radius_ratio");
  }
  for (const double fraction : {0.0, -0.1, 0.661, 1.0, nan}) {
    s = small_spec(100);
    s.packing_fraction = fraction;
    rejects(s, "packing_fraction");
  }
  // The ends of the allowed ranges are accepted.
  s = small_spec(100);
  s.radius_ratio = 10.0;
  CHECK_NOTHROW(dem::generate_packing(s));
  s = small_spec(100);
  s.radius_ratio = 1.0;
  CHECK_NOTHROW(dem::generate_packing(s));
  s = small_spec(1);
  s.packing_fraction = 1e-9;
  CHECK_NOTHROW(dem::generate_packing(s));
}

TEST_CASE("A packing fraction above the jamming point ends in a NumericalError",
          "[core][packing][errors]") {
  // 0.66 at radius ratio 1.66 is beyond the random-quench jamming point (about 0.645): the
  // relaxation stalls with overlaps of a few percent and the jamming test stops it. Small systems
  // (N < 1000) try ten random starts before giving up.
  dem::PackingSpec spec = small_spec(1000);
  spec.packing_fraction = 0.66;
  std::string message;
  try {
    dem::generate_packing(spec);
  } catch (const dem::NumericalError& e) {
    message = e.what();
  }
  CHECK_THAT(message, Contains("jammed") && Contains("packing_fraction 0.66"));
}

TEST_CASE("A tiny system that jams is restarted from new random centres", "[core][packing]") {
  // 20 spheres at 0.62: some random starts jam (the jamming point of so few spheres scatters by
  // several percent); seed 1 needs a second start. The result must still be overlap-free.
  std::vector<std::string> lines;
  const dem::Packing p =
      dem::generate_packing(small_spec(20), [&](const std::string& l) { lines.push_back(l); });
  CHECK(dem::packing_stats(p).max_overlap <= dem::kPackingOverlapTolerance * p.spec.mean_radius);
  bool has_retry = false;
  for (const auto& l : lines) has_retry = has_retry || l.find("retrying") != std::string::npos;
  CHECK(has_retry);
}

TEST_CASE("Progress lines reach the callback", "[core][packing]") {
  std::vector<std::string> lines;
  dem::generate_packing(small_spec(200), [&](const std::string& line) { lines.push_back(line); });
  REQUIRE_FALSE(lines.empty());
  CHECK_THAT(lines.back(), Contains("200 spheres"));
}

// One sphere of radius r at `x` in the cell h, with the spec its data imply.
dem::Packing one_sphere(const Eigen::Matrix3d& h, const Eigen::Vector3d& x, double r) {
  dem::Packing p;
  p.cell = dem::Cell(h);
  p.x = {x};
  p.radius = {r};
  p.spec.particles = 1;
  p.spec.mean_radius = r;
  p.spec.radius_ratio = 1.0;
  p.spec.packing_fraction = 4.0 / 3.0 * dem::kPi * r * r * r / p.cell.volume();
  return p;
}

TEST_CASE("A saved packing loads back bit for bit", "[core][packing]") {
  // Sign of zero, subnormals, a radius without a short decimal form, a seed of all 64 bits.
  dem::Packing p =
      one_sphere(1e-3 * Eigen::Matrix3d::Identity(), {-0.0, 1e-300, 5e-324}, (0.1 + 0.2) * 1e-3);
  p.spec.seed = std::numeric_limits<std::uint64_t>::max();
  for (const dem::PackingFormat format : {dem::PackingFormat::json, dem::PackingFormat::binary}) {
    TempFile file("roundtrip");
    dem::save_packing(p, file.path, format);
    const dem::Packing q = dem::load_packing(file.path);
    CHECK(same_bits(p, q));
    CHECK(std::signbit(q.x[0][0]));
    CHECK(q.spec.particles == p.spec.particles);
    CHECK(q.spec.seed == p.spec.seed);
    CHECK(std::memcmp(&q.spec.mean_radius, &p.spec.mean_radius, sizeof(double)) == 0);
    CHECK(std::memcmp(&q.spec.radius_ratio, &p.spec.radius_ratio, sizeof(double)) == 0);
    CHECK(std::memcmp(&q.spec.packing_fraction, &p.spec.packing_fraction, sizeof(double)) == 0);
  }
  // A generated packing, saved again over the same path: replaced, no temporary left behind.
  TempFile file("roundtrip.json");
  dem::save_packing(shared_packing(), file.path);
  const dem::Packing q = dem::load_packing(file.path);
  CHECK(same_bits(shared_packing(), q));
  dem::save_packing(q, file.path);
  CHECK(same_bits(dem::load_packing(file.path), shared_packing()));
  const std::filesystem::path dir = std::filesystem::path(file.path).parent_path();
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    CHECK_THAT(entry.path().filename().string(),
               !Contains(std::filesystem::path(file.path).filename().string() + ".tmp."));
  }
}

TEST_CASE("JSON and binary packing files convert into each other bit for bit", "[core][packing]") {
  // JSON -> binary -> JSON gives the same text; binary -> JSON -> binary the same bytes.
  TempFile json("convert.json"), binary("convert.dpk"), json_again("convert2.json"),
      binary_again("convert2.dpk");
  dem::save_packing(shared_packing(), json.path);
  dem::save_packing(dem::load_packing(json.path), binary.path, dem::PackingFormat::binary);
  dem::save_packing(dem::load_packing(binary.path), json_again.path);
  dem::save_packing(dem::load_packing(json_again.path), binary_again.path,
                    dem::PackingFormat::binary);
  auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  CHECK(bytes(json.path) == bytes(json_again.path));
  CHECK(bytes(binary.path) == bytes(binary_again.path));
  CHECK(same_bits(dem::load_packing(binary.path), shared_packing()));
  // The binary form is 144 + 32 N bytes and starts with its magic, whatever the file is named.
  const std::string b = bytes(binary.path);
  CHECK(b.size() == 144 + 32 * shared_packing().x.size());
  CHECK(b.compare(0, 4,
                  "\x89"
                  "DPK") == 0);
  CHECK(bytes(json.path).front() == '{');
}

TEST_CASE("A corrupt binary packing file is an InputError naming the file and the defect",
          "[core][packing][errors]") {
  const std::string good = dem::packing_to_binary(shared_packing());
  // Read from the file (straight into the arrays) and from bytes in memory: the same refusal.
  auto rejected = [](const std::string& bytes, const char* part) {
    TempFile file("bad.dpk");
    file.write(bytes);
    CHECK_THROWS_AS(dem::load_packing(file.path), dem::InputError);
    CHECK_THROWS_WITH(dem::load_packing(file.path), Contains(file.path) && Contains(part));
    CHECK_THROWS_WITH(dem::parse_packing(bytes, "memory.dpk"),
                      Contains("memory.dpk") && Contains(part));
  };
  std::string flipped = good;
  flipped[1000] ^= 0x10;  // one bit of a centre
  rejected(flipped, "checksum");
  rejected(good.substr(0, good.size() - 32), "truncated or corrupt");
  rejected(good.substr(0, 100), "truncated");
  rejected(good + std::string(32, '\0'), "truncated or corrupt");
  std::string version = good;
  version[8] = 2;
  rejected(version, "version must be 1");
  // A huge sphere count in the header is refused from the file size, before any allocation.
  std::string count = good;
  for (int k = 16; k < 24; ++k) count[k] = '\x7f';
  rejected(count, "does not match");
  // A negative radius sealed with a valid checksum: the value checks, not only the checksum.
  dem::Packing p = shared_packing();
  p.radius[7] = -1e-4;
  rejected(dem::packing_to_binary(p), "spheres.radius[7]");
}

TEST_CASE("A packing without spheres is refused on loading, not later by the bonding",
          "[core][packing][errors]") {
  dem::Packing p;
  Eigen::Matrix3d h;
  h << 1.0e-3, 2.0e-4, 0.0, 0.0, 9.0e-4, 1.0e-4, 0.0, 0.0, 1.1e-3;
  p.cell = dem::Cell(h);
  p.spec.particles = 0;
  TempFile file("empty.json");
  dem::save_packing(p, file.path);
  CHECK_THROWS_WITH(dem::load_packing(file.path), Contains(file.path) &&
                                                      Contains("spheres.x is empty") &&
                                                      !Contains("gap_ratio"));
  // edges[d] is column d of h, and a non-cubic cell with one sphere round-trips.
  const nlohmann::json doc = saved_json(p);
  CHECK(doc["cell"]["edges"][0][1].get<double>() == 0.0);
  CHECK(doc["cell"]["edges"][1][0].get<double>() == 2.0e-4);
  const dem::Packing one = one_sphere(h, {5e-4, 4e-4, 6e-4}, 1e-4);
  dem::save_packing(one, file.path);
  CHECK(same_bits(dem::load_packing(file.path), one));
}

TEST_CASE("An implausible packing is refused naming the file, the field and the allowed range",
          "[core][packing][errors]") {
  const dem::Packing& good = shared_packing();
  auto rejected = [](const dem::Packing& p, std::initializer_list<const char*> parts) {
    for (const dem::PackingFormat format : {dem::PackingFormat::json, dem::PackingFormat::binary}) {
      TempFile file("implausible");
      dem::save_packing(p, file.path, format);
      try {
        dem::load_packing(file.path);
        FAIL("accepted: " << *parts.begin());
      } catch (const dem::InputError& e) {
        CHECK_THAT(e.what(), Contains(file.path));
        for (const char* part : parts) CHECK_THAT(e.what(), Contains(part));
      }
    }
  };
  const double a = good.cell.h()(0, 0);  // cube edge [m]
  SECTION("spec against the data") {
    dem::Packing p = good;
    p.spec.particles = 1000000000;
    rejected(p, {"spec.particles is 1000000000", "holds 1000 spheres"});
    p = good;
    p.spec.mean_radius *= 1.001;
    rejected(p, {"spec.mean_radius", "1e-6"});
    p = good;
    p.spec.packing_fraction = 0.5;
    rejected(p, {"spec.packing_fraction = 0.5", "1e-6"});
    p = good;
    p.spec.radius_ratio = 1.2;  // the data span about 1.66
    rejected(p, {"spec.radius_ratio = 1.2", ">= that"});
  }
  SECTION("centres within one cell width of the cell") {
    dem::Packing p = good;
    p.x[17] = {1e300, 0.0, 0.0};
    rejected(p, {"spheres.x[17]", "edge 0", "[-1, 2]"});
    p.x[17] = {0.5 * a, -1.5 * a, 0.5 * a};
    rejected(p, {"spheres.x[17]", "edge 1", "[-1, 2]"});
    // Just inside the band is accepted: one cell width beyond the cell, as an image of itself.
    p = good;
    p.x[17][2] += a;
    TempFile file("band.json");
    dem::save_packing(p, file.path);
    CHECK_NOTHROW(dem::load_packing(file.path));
  }
  SECTION("radii against the cell and each other") {
    // r = 2a: larger than the cell; the spec is made to agree so the radius check speaks.
    dem::Packing p =
        one_sphere(a * Eigen::Matrix3d::Identity(), {0.5 * a, 0.5 * a, 0.5 * a}, 2 * a);
    rejected(p, {"spheres.radius[0]", "smallest cell width", "<= that"});
    // Two far apart spheres of radius ratio 200 (spec consistent, no overlap).
    p = one_sphere(a * Eigen::Matrix3d::Identity(), {0.2 * a, 0.2 * a, 0.2 * a}, 0.1 * a);
    p.x.push_back({0.7 * a, 0.7 * a, 0.7 * a});
    p.radius.push_back(0.0005 * a);
    p.spec.particles = 2;
    p.spec.mean_radius = (p.radius[0] + p.radius[1]) / 2;
    p.spec.radius_ratio = 200.0;
    p.spec.packing_fraction =
        4.0 / 3.0 * dem::kPi * (std::pow(p.radius[0], 3) + std::pow(p.radius[1], 3)) / (a * a * a);
    rejected(p, {"spheres.radius[0] / spheres.radius[1]", "<= 100"});
  }
  SECTION("overlaps and coincident centres") {
    // Sphere 5 moved onto sphere 9: coincident centres, both indices named.
    dem::Packing p = good;
    p.x[5] = p.x[9];
    rejected(p, {"spheres 5 and 9", "coincident centres"});
    // Two overlapping pairs, 0.2 and 0.3 of the smaller radius (radii 1e-4 and 0.8e-4 m, the
    // larger pair along x, the other along y, far apart): the larger one is named.
    const double r = 1e-4, s = 0.8e-4, edge = 2e-3;
    p = one_sphere(edge * Eigen::Matrix3d::Identity(), {2e-4, 2e-4, 2e-4}, r);
    p.x.push_back(p.x[0] + Eigen::Vector3d(r + s - 0.3 * s, 0.0, 0.0));
    p.x.push_back({1.2e-3, 1.2e-3, 1.2e-3});
    p.x.push_back(p.x[2] + Eigen::Vector3d(0.0, r + s - 0.2 * s, 0.0));
    p.radius = {r, s, r, s};
    p.spec.particles = 4;
    p.spec.mean_radius = (r + s) / 2;
    p.spec.radius_ratio = r / s;
    p.spec.packing_fraction =
        2 * 4.0 / 3.0 * dem::kPi * (r * r * r + s * s * s) / (edge * edge * edge);
    rejected(p, {"spheres 0 and 1 overlap by 0.3", "largest", "<= 0.1"});
    // An overlap of 0.05 of the smaller radius is within the tolerance.
    p.x[1] = p.x[0] + Eigen::Vector3d(r + s - 0.05 * s, 0.0, 0.0);
    p.x[3] = p.x[2] + Eigen::Vector3d(0.0, r + s - 0.05 * s, 0.0);
    TempFile file("small_overlap.json");
    dem::save_packing(p, file.path);
    CHECK_NOTHROW(dem::load_packing(file.path));
  }
}

TEST_CASE("Saving a packing to an unwritable path is an InputError naming the path",
          "[core][packing][errors]") {
  const std::string path = "/nonexistent-dempc-folder/p.json";
  CHECK_THROWS_AS(dem::save_packing(shared_packing(), path), dem::InputError);
  CHECK_THROWS_WITH(dem::save_packing(shared_packing(), path), Contains(path));
  dem::Packing bad = shared_packing();
  bad.radius.pop_back();
  TempFile file("never.json");
  CHECK_THROWS_AS(dem::save_packing(bad, file.path), std::invalid_argument);
  CHECK_FALSE(std::filesystem::exists(file.path));
}

TEST_CASE("Loading a broken packing file is an InputError naming the key and value",
          "[core][packing][errors]") {
  const nlohmann::json good = saved_json(dem::generate_packing(small_spec(20)));
  auto edited = [&](auto edit) {
    nlohmann::json doc = good;
    edit(doc);
    return doc.dump();
  };
  using J = nlohmann::json;

  SECTION("missing file and malformed JSON") {
    CHECK_THROWS_AS(dem::load_packing("/nonexistent-dempc-folder/p.json"), dem::InputError);
    check_rejected("{\"format\": \"dempc-packing\", ", {"not valid JSON"});
    check_rejected("", {"not valid JSON"});
    check_rejected("[1, 2, 3]", {"must be a JSON object"});
  }
  SECTION("format, version and units") {
    check_rejected(edited([](J& d) { d["format"] = "dem-scene"; }), {"format", "dem-scene"});
    check_rejected(edited([](J& d) { d["version"] = 2; }), {"version", "2"});
    check_rejected(edited([](J& d) { d["version"] = "1"; }), {"version"});
    check_rejected(edited([](J& d) { d["units"] = "mm"; }), {"units", "mm"});
  }
  SECTION("unknown and missing keys") {
    check_rejected(edited([](J& d) { d["comment"] = "hi"; }), {"unknown key", "comment"});
    check_rejected(edited([](J& d) { d["spheres"]["id"] = J::array(); }), {"unknown key", "id"});
    check_rejected(edited([](J& d) { d["spec"]["density"] = 1.0; }), {"unknown key", "density"});
    check_rejected(edited([](J& d) { d["cell"]["h"] = 1.0; }), {"unknown key", "h"});
    check_rejected(edited([](J& d) { d.erase("cell"); }), {"missing key", "cell"});
    check_rejected(edited([](J& d) { d["spec"].erase("seed"); }), {"missing key", "seed"});
  }
  SECTION("spec fields of the wrong type") {
    check_rejected(edited([](J& d) { d["spec"]["particles"] = -3; }), {"spec.particles", "-3"});
    check_rejected(edited([](J& d) { d["spec"]["seed"] = 1.5; }), {"spec.seed", "1.5"});
    check_rejected(edited([](J& d) { d["spec"]["mean_radius"] = "big"; }),
                   {"spec.mean_radius", "big"});
  }
  SECTION("cell edges") {
    check_rejected(edited([](J& d) { d["cell"]["edges"] = J::array({1, 2}); }), {"cell.edges"});
    check_rejected(edited([](J& d) {
                     d["cell"]["edges"][1] = J::array({0.0, 0.0});
                   }),
                   {"cell.edges[1]"});
    check_rejected(edited([](J& d) {
                     d["cell"]["edges"][2] = J::array({0.0, 0.0, 0.0});
                   }),
                   {"cell.edges", "det"});
    check_rejected(edited([](J& d) { d["cell"]["edges"][0][0] = nullptr; }),
                   {"cell.edges[0][0]", "null"});
  }
  SECTION("spheres") {
    check_rejected(edited([](J& d) { d["spheres"]["radius"][12] = -1; }),
                   {"spheres.radius[12]", "> 0 m", "-1"});
    check_rejected(edited([](J& d) { d["spheres"]["radius"][3] = 0; }), {"spheres.radius[3]"});
    check_rejected(edited([](J& d) { d["spheres"]["radius"][4] = nullptr; }),
                   {"spheres.radius[4]", "null"});
    check_rejected(edited([](J& d) { d["spheres"]["radius"].erase(0); }),
                   {"spheres.x has 20", "spheres.radius has 19"});
    check_rejected(edited([](J& d) {
                     d["spheres"]["x"][7] = J::array({1.0, 2.0});
                   }),
                   {"spheres.x[7]", "[1.0,2.0]"});
    check_rejected(edited([](J& d) { d["spheres"]["x"][5][2] = "0"; }), {"spheres.x[5][2]"});
    check_rejected(edited([](J& d) { d["spheres"]["x"] = 3; }), {"spheres.x", "array"});
    // JSON cannot spell infinity; an overflowing literal is refused by the parser.
    std::string text = good.dump();
    const std::string key = "\"radius\":[";
    text.insert(text.find(key) + key.size(), "1e999,");
    check_rejected(text, {"not valid JSON"});
  }
}

TEST_CASE("Benchmark: a 20k packing is generated in about a second and loads in milliseconds",
          "[.bench]") {
  dem::PackingSpec spec;  // defaults: 20000 spheres, phi 0.62, ratio 1.66
  const auto t0 = std::chrono::steady_clock::now();
  const dem::Packing p = dem::generate_packing(spec);
  const auto t1 = std::chrono::steady_clock::now();
  TempFile file("bench.json");
  dem::save_packing(p, file.path);
  const auto t2 = std::chrono::steady_clock::now();
  const dem::Packing q = dem::load_packing(file.path);
  const auto t3 = std::chrono::steady_clock::now();
  const auto pairs = dem::find_neighbour_pairs(p.cell, p.x, p.radius, 0.4 * spec.mean_radius);
  const dem::PackingStats stats = dem::packing_stats(p);
  auto s = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  std::cout << "generate " << s(t0, t1) << " s, save " << s(t1, t2) << " s, load " << s(t2, t3)
            << " s; max overlap " << stats.max_overlap / spec.mean_radius
            << " mean radii; neighbours with gap <= 0.4 rbar: " << 2.0 * pairs.size() / p.x.size()
            << "\n";
  CHECK(same_bits(p, q));
}

namespace {

// FNV-1a 64 of the bytes of the cell matrix, the centres and the radii of a packing.
std::uint64_t packing_hash(const dem::Packing& p) {
  std::uint64_t h = 14695981039346656037ULL;
  auto add = [&](const void* data, std::size_t bytes) {
    const auto* c = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k) h = (h ^ c[k]) * 1099511628211ULL;
  };
  add(p.cell.h().data(), 9 * sizeof(double));
  if (!p.x.empty()) add(p.x.data(), p.x.size() * sizeof(Eigen::Vector3d));
  if (!p.radius.empty()) add(p.radius.data(), p.radius.size() * sizeof(double));
  return h;
}

}  // namespace

TEST_CASE("Generated packings keep the exact bits of the reference generator",
          "[core][packing][regression]") {
  // Bundled outputs, cached results and the cache fingerprint depend on these bits, so any speed-up
  // of the generator must leave them alone. The hashes (FNV-1a 64 of cell, centres, radii) were
  // printed by this test run on the generator of commit cf88538 (branch load, before the Verlet
  // list and force pass were reworked for speed), on 1 and on 2 OpenMP threads alike.
  struct Case {
    std::size_t particles;
    double radius_ratio, packing_fraction;
    std::uint64_t seed, hash;
  };
  const std::array<Case, 7> cases{{
      {5, 1.66, 0.40, 1, 0xbd47557d9ced6206ULL},     // cell narrower than the search range
      {20, 1.66, 0.62, 1, 0xe9d345a116c87389ULL},    // jams and restarts from new centres
      {300, 1.0, 0.58, 3, 0x6d7a014fc0ce22d2ULL},    // monodisperse
      {800, 1.66, 0.55, 7, 0x15107f18fb3f15ddULL},   // loose
      {1500, 3.0, 0.63, 4, 0x72b19234be1e6390ULL},   // wide radius distribution, dense
      {4000, 1.66, 0.62, 2, 0x764b9e5fd7c24594ULL},  // the defaults
      {6000, 1.2, 0.60, 9, 0x5f5199bde3b34054ULL},   // narrow distribution
  }};
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  const std::array<int, 2> thread_counts{1, 2};
#else
  const std::array<int, 1> thread_counts{1};
#endif
  for (const Case& c : cases) {
    dem::PackingSpec spec = small_spec(c.particles, c.seed);
    spec.radius_ratio = c.radius_ratio;
    spec.packing_fraction = c.packing_fraction;
    for (int t : thread_counts) {
#ifdef _OPENMP
      omp_set_num_threads(t);
#endif
      const std::uint64_t h = packing_hash(dem::generate_packing(spec));
      INFO(c.particles << " spheres, ratio " << c.radius_ratio << ", fraction "
                       << c.packing_fraction << ", seed " << c.seed << ", " << t
                       << " threads: hash 0x" << std::hex << h);
      CHECK(h == c.hash);
    }
  }
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
}
