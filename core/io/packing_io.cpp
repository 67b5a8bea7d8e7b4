// Packing files: versioned JSON writer (shortest round-trip numbers, atomic save), strict reader.
// SPDX-License-Identifier: MIT
#include "core/io/packing_io.hpp"

#include <Eigen/LU>  // Cell::Cell computes det(h)
#include <algorithm>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "core/io/foreign_packing.hpp"
#include "core/io/json_fields.hpp"
#include "core/io/packing_binary.hpp"
#include "core/io/packing_json.hpp"
#include "core/io/text_file.hpp"
#include "core/packing/packing_checks.hpp"

namespace dem {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "dempc-packing";
constexpr int kVersion = 1;

// ---- writing ----

// Shortest decimal form that reads back to the same double (std::to_chars without a format),
// with ".0" added to integral forms: JSON readers take "-0" for the integer 0 and lose the sign.
void append_number(std::string& out, double value) {
  char buffer[40];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer - 2, value);
  char* end = result.ptr;
  if (std::find_if(buffer, end, [](char c) { return c == '.' || c == 'e'; }) == end) {
    *end++ = '.';
    *end++ = '0';
  }
  out.append(buffer, end);
}

void append_vector(std::string& out, const Eigen::Vector3d& v) {
  out += '[';
  for (int d = 0; d < 3; ++d) {
    if (d > 0) out += ", ";
    append_number(out, v[d]);
  }
  out += ']';
}

std::string packing_text(const Packing& packing) {
  const PackingSpec& spec = packing.spec;
  std::string out;
  out.reserve(96 * packing.x.size() + 1024);
  out += "{\n  \"format\": \"";
  out += kFormat;
  out += "\",\n  \"version\": " + std::to_string(kVersion) + ",\n  \"units\": \"SI\",\n";
  out += "  \"spec\": {\"particles\": " + std::to_string(spec.particles) + ", \"mean_radius\": ";
  append_number(out, spec.mean_radius);
  out += ", \"radius_ratio\": ";
  append_number(out, spec.radius_ratio);
  out += ", \"packing_fraction\": ";
  append_number(out, spec.packing_fraction);
  out += ", \"seed\": " + std::to_string(spec.seed) + "},\n";
  out += "  \"cell\": {\"edges\": [";
  for (int d = 0; d < 3; ++d) {
    if (d > 0) out += ", ";
    append_vector(out, packing.cell.h().col(d));
  }
  out += "]},\n  \"spheres\": {\n    \"x\": [";
  for (std::size_t p = 0; p < packing.x.size(); ++p) {
    out += p > 0 ? ",\n      " : "\n      ";
    append_vector(out, packing.x[p]);
  }
  out += packing.x.empty() ? "],\n    \"radius\": [" : "\n    ],\n    \"radius\": [";
  for (std::size_t p = 0; p < packing.radius.size(); ++p) {
    out += p == 0 ? "\n      " : (p % 8 == 0 ? ",\n      " : ", ");
    append_number(out, packing.radius[p]);
  }
  out += packing.radius.empty() ? "]\n  }\n}\n" : "\n    ]\n  }\n}\n";
  return out;
}

// ---- reading ----

class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError("packing file " + path_ + ": " + what);
  }

  // A value as it appears in the file, shortened for messages (never recursive: a deeply nested
  // value must not exhaust the stack while it is reported).
  static std::string shown(const json& value) { return dem::shown(value); }

  // Requires an object holding exactly `keys`.
  void expect_keys(const json& object, const std::string& where,
                   std::initializer_list<const char*> keys) const {
    if (!object.is_object()) fail(where + " must be a JSON object, got " + shown(object));
    for (const auto& item : object.items()) {
      bool is_known = false;
      for (const char* key : keys) is_known = is_known || item.key() == key;
      if (!is_known) {
        std::string list;
        for (const char* key : keys) list += std::string(list.empty() ? "" : ", ") + key;
        fail("unknown key \"" + item.key() + "\" in " + where + " (allowed: " + list + ")");
      }
    }
    for (const char* key : keys) {
      if (!object.contains(key)) fail("missing key \"" + std::string(key) + "\" in " + where);
    }
  }

  double finite(const json& value, const std::string& where, const char* unit) const {
    if (!value.is_number()) fail(where + " must be a number [" + unit + "], got " + shown(value));
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail(where + " must be finite, got " + shown(value));
    return x;
  }

  std::uint64_t unsigned_integer(const json& value, const std::string& where) const {
    if (!value.is_number_unsigned()) {
      fail(where + " must be an integer >= 0, got " + shown(value));
    }
    return value.get<std::uint64_t>();
  }

  const json& array(const json& value, const std::string& where) const {
    if (!value.is_array()) fail(where + " must be an array, got " + shown(value));
    return value;
  }

  Eigen::Vector3d triple(const json& value, const std::string& where, const char* unit) const {
    if (!value.is_array() || value.size() != 3) {
      fail(where + " must be an array of 3 numbers [" + unit + "], got " + shown(value));
    }
    return {finite(value[0], where + "[0]", unit), finite(value[1], where + "[1]", unit),
            finite(value[2], where + "[2]", unit)};
  }

  Packing read(const json& root) const {
    expect_keys(root, "the top level", {"format", "version", "units", "spec", "cell", "spheres"});
    if (root.at("format") != kFormat) {
      fail("format must be \"" + std::string(kFormat) + "\", got " + shown(root.at("format")));
    }
    if (!root.at("version").is_number_integer() ||
        root.at("version").get<std::int64_t>() != kVersion) {
      fail("version must be " + std::to_string(kVersion) + ", got " + shown(root.at("version")) +
           " (a newer dempc may have written it)");
    }
    if (root.at("units") != "SI") fail("units must be \"SI\", got " + shown(root.at("units")));

    Packing packing;
    const json& spec = root.at("spec");
    expect_keys(spec, "spec",
                {"particles", "mean_radius", "radius_ratio", "packing_fraction", "seed"});
    packing.spec.particles = unsigned_integer(spec.at("particles"), "spec.particles");
    packing.spec.mean_radius = finite(spec.at("mean_radius"), "spec.mean_radius", "m");
    packing.spec.radius_ratio = finite(spec.at("radius_ratio"), "spec.radius_ratio", "-");
    packing.spec.packing_fraction =
        finite(spec.at("packing_fraction"), "spec.packing_fraction", "-");
    packing.spec.seed = unsigned_integer(spec.at("seed"), "spec.seed");

    const json& cell = root.at("cell");
    expect_keys(cell, "cell", {"edges"});
    const json& edges = cell.at("edges");
    if (!edges.is_array() || edges.size() != 3) {
      fail("cell.edges must be an array of 3 edge vectors [m], got " + shown(edges));
    }
    Eigen::Matrix3d h;
    for (int d = 0; d < 3; ++d) {
      h.col(d) = triple(edges[d], "cell.edges[" + std::to_string(d) + "]", "m");
    }
    try {
      packing.cell = Cell(h);
    } catch (const InputError& e) {
      fail(std::string("cell.edges: ") + e.what());
    }

    const json& spheres = root.at("spheres");
    expect_keys(spheres, "spheres", {"x", "radius"});
    const json& x = array(spheres.at("x"), "spheres.x");
    const json& radius = array(spheres.at("radius"), "spheres.radius");
    if (x.size() != radius.size()) {
      fail("spheres.x has " + std::to_string(x.size()) + " entries but spheres.radius has " +
           std::to_string(radius.size()));
    }
    packing.x.resize(x.size());
    packing.radius.resize(radius.size());
    for (std::size_t p = 0; p < x.size(); ++p) {
      const json& xp = x[p];
      // Fast path for the common case; triple() builds the message otherwise.
      if (xp.is_array() && xp.size() == 3 && xp[0].is_number() && xp[1].is_number() &&
          xp[2].is_number()) {
        packing.x[p] = {xp[0].get<double>(), xp[1].get<double>(), xp[2].get<double>()};
        if (packing.x[p].allFinite()) continue;
      }
      packing.x[p] = triple(xp, "spheres.x[" + std::to_string(p) + "]", "m");
    }
    for (std::size_t p = 0; p < radius.size(); ++p) {
      const json& rp = radius[p];
      const double r = rp.is_number() ? rp.get<double>() : 0.0;
      if (!rp.is_number() || !(r > 0.0) || !std::isfinite(r)) {
        fail("spheres.radius[" + std::to_string(p) + "] must be a finite length > 0 m, got " +
             shown(rp));
      }
      packing.radius[p] = r;
    }
    return packing;
  }

 private:
  std::string path_;
};

}  // namespace

Packing read_packing_json_tree(std::string_view text, const std::string& source) {
  const Reader reader(source);
  json root;
  try {
    root = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    reader.fail(std::string("not valid JSON: ") + e.what());
  }
  return reader.read(root);
}

void save_packing(const Packing& packing, const std::string& path, PackingFormat format) {
  if (packing.x.size() != packing.radius.size()) {
    throw std::invalid_argument("save_packing: " + std::to_string(packing.x.size()) +
                                " positions but " + std::to_string(packing.radius.size()) +
                                " radii");
  }
  for (std::size_t p = 0; p < packing.x.size(); ++p) {
    if (!packing.x[p].allFinite() || !std::isfinite(packing.radius[p])) {
      throw std::invalid_argument("save_packing: sphere " + std::to_string(p) +
                                  " has a non-finite position or radius");
    }
  }
  const std::string text =
      format == PackingFormat::binary ? packing_to_binary(packing) : packing_text(packing);
  try {
    write_file_atomically(path, text);
  } catch (const InputError& e) {
    throw InputError(std::string("packing file ") + e.what());
  }
}

namespace {

// A packing as read, and whether check_loaded_packing is still to be done: the dempc forms are
// read with every other check, a foreign form comes fully checked.
struct ReadPacking {
  Packing packing;
  bool needs_checks = true;
};

ReadPacking read_packing_bytes(std::string_view bytes, const std::string& source) {
  // A foreign file that states its own cell (Yade, LAMMPS, PFC, CSV) is read as such, so every
  // command taking a packing file takes those too; one without a cell is refused saying so.
  if (const std::optional<PackingFileFormat> foreign = foreign_packing_format(bytes)) {
    PackingReadOptions options;
    options.format = *foreign;
    return {parse_packing_file(bytes, source, options).packing, false};
  }
  if (is_binary_packing(bytes)) return {parse_binary_packing(bytes, source), true};
  if (std::optional<Packing> direct = read_packing_json_direct(bytes)) {
    return {std::move(*direct), true};  // a valid document, read without a parse tree
  }
  return {read_packing_json_tree(bytes, source), true};
}

}  // namespace

Packing parse_packing(std::string_view bytes, const std::string& source) {
  ReadPacking read = read_packing_bytes(bytes, source);
  if (read.needs_checks) check_loaded_packing(read.packing, source);
  return std::move(read.packing);
}

Packing load_packing(const std::string& path) {
  // InputFile refuses "", directories, devices and FIFOs and bounds the size (a directory here
  // used to give a huge tellg() and basic_string::_M_create).
  InputFile file(path, kMaxPackingFileBytes);
  char magic[sizeof kPackingMagic];
  const std::size_t got = file.read(magic, sizeof magic);
  ReadPacking read;
  if (is_binary_packing(std::string_view(magic, got))) {
    read.packing = read_binary_packing(file, path);  // straight into the arrays
  } else {
    std::string bytes;
    bytes.reserve(file.size());
    bytes.append(magic, got);
    file.read_rest(bytes);
    read = read_packing_bytes(bytes, path);
  }
  // The text is freed before the checks: their neighbour search reuses its pages, as first
  // touches of fresh memory are costly.
  if (read.needs_checks) check_loaded_packing(read.packing, path);
  return std::move(read.packing);
}

}  // namespace dem
