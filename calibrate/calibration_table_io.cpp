// Reading, writing and merging calibration table files.
// SPDX-License-Identifier: MIT
#include "calibrate/calibration_table_io.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "calibrate/fnv_hash.hpp"
#include "core/error.hpp"
#include "core/io/contact_law_io.hpp"
#include "core/io/json_fields.hpp"
#include "core/io/text_file.hpp"

namespace dem::calibrate {
namespace {

using ordered = nlohmann::ordered_json;
constexpr double kHuge = std::numeric_limits<double>::max();

ordered matrix_json(const Matrix6d& C) {
  ordered rows = ordered::array();
  for (int i = 0; i < 6; ++i) {
    ordered row = ordered::array();
    for (int j = 0; j < 6; ++j) row.push_back(C(i, j));
    rows.push_back(row);
  }
  return rows;
}

ordered to_json(const PhaseCalibration& p) {
  ordered gap = {{"mode", p.gap_mode}, {"requested", p.gap_requested}};
  if (p.gap_mode == "coordination") gap["coordination_target"] = p.coordination_target;
  if (p.gap_mode == "free") gap["modulus_ratio"] = p.modulus_ratio;
  gap["gap_range"] = {p.gap_min, p.gap_max};
  ordered packing = {{"origin", p.packing.origin},
                     {"particles", p.packing.spec.particles},
                     {"mean_radius", p.packing.spec.mean_radius},
                     {"radius_ratio", p.packing.spec.radius_ratio},
                     {"packing_fraction", p.packing.spec.packing_fraction},
                     {"seed", p.packing.spec.seed}};
  if (!p.packing.file.empty()) packing["file"] = p.packing.file;
  if (!p.packing.content_hash.empty()) packing["content_hash"] = p.packing.content_hash;
  ordered row{
      {"name", p.name},
      {"targets", {{"E", p.E_target}, {"nu", p.nu_target}}},
      {"local",
       {{"E_star", p.material.E_star},
        {"K_star", p.material.K_star},
        {"gap_ratio", p.gap_ratio},
        {"radius_factor", p.material.radius_factor},
        {"interface_rule", dem::to_string(p.interface_rule)}}}};
  // Flat-joint rows stay as they were; other laws add theirs in the target code's names.
  if (p.law.name != ContactLawName::flat_joint) {
    row["law"] = ordered::parse(law_json(p.law, p.material).dump());
  }
  const ordered rest{
      {"achieved",
       {{"E", p.E},
        {"nu", p.nu},
        {"G", p.G},
        {"E_error", p.E_error},
        {"nu_error", p.nu_error},
        {"coordination", p.coordination},
        {"converged", p.is_converged},
        {"stiffness", matrix_json(p.C)}}},
      {"tolerances", {{"E", p.E_tolerance}, {"nu", p.nu_tolerance}}},
      {"definitions",
       {{"E", definitions::kE},
        {"nu", definitions::kNu},
        {"G", definitions::kG},
        {"gap_ratio", definitions::kGapRatio},
        {"E_error", definitions::kEError},
        {"nu_error", definitions::kNuError},
        {"coordination", definitions::kCoordination},
        {"stiffness", definitions::kStiffness}}},
      {"gap", gap},
      {"reachable",
       {{"K_star", {p.K_min, p.K_max}}, {"nu", {p.reachable_nu_min, p.reachable_nu_max}}}},
      {"packing", packing},
      {"solver",
       {{"type", "static"},
        {"tolerance", p.solver_tolerance},
        {"search_cases", "normal"},
        {"verification_cases", "all"}}},
      {"run",
       {{"evaluations", p.evaluations},
        {"computed", p.computed},
        {"cache_hits", p.cache_hits},
        {"wall_seconds", p.wall_seconds},
        {"code_version", p.code_version},
        {"date", p.date}}}};
  for (const auto& item : rest.items()) row[item.key()] = item.value();
  return row;
}

// A pair [a, b] of finite numbers with min <= a <= b <= max.
std::pair<double, double> read_range(JsonFields& f, const std::string& key, double min,
                                     double max) {
  const nlohmann::json& v = f.member(key);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
    throw InputError(f.path(key) + " must be a pair of numbers [low, high], got " + shown(v));
  }
  const double a = v[0].get<double>(), b = v[1].get<double>();
  if (!std::isfinite(a) || !std::isfinite(b) || a > b || a < min || b > max) {
    throw InputError(f.path(key) + " must be [low, high] with " + std::to_string(min) +
                     " <= low <= high <= " + std::to_string(max) + ", got " + shown(v));
  }
  return {a, b};
}

Matrix6d read_matrix(JsonFields& f, const std::string& key) {
  const nlohmann::json& v = f.member(key);
  Matrix6d C;
  const std::string where = f.path(key);
  if (!v.is_array() || v.size() != 6) throw InputError(where + " must be a 6x6 array of numbers");
  for (int i = 0; i < 6; ++i) {
    if (!v[i].is_array() || v[i].size() != 6) throw InputError(where + " must be a 6x6 array");
    for (int j = 0; j < 6; ++j) {
      if (!v[i][j].is_number() || !std::isfinite(v[i][j].get<double>())) {
        throw InputError(where + "[" + std::to_string(i) + "][" + std::to_string(j) +
                         "] must be a finite number, got " + shown(v[i][j]));
      }
      C(i, j) = v[i][j].get<double>();
    }
  }
  return C;
}

PhaseCalibration parse_phase(const nlohmann::json& doc, const std::string& where) {
  JsonFields f(doc, where);
  PhaseCalibration p;
  p.name = f.text("name");
  if (p.name.empty()) throw InputError(f.path("name") + " must not be empty");
  {
    JsonFields t(f.member("targets"), f.path("targets"));
    p.E_target = t.number("E", ranges::kYoungModulus);
    p.nu_target = t.number("nu", ranges::kPoissonRatio);
    t.finish();
  }
  {
    JsonFields l(f.member("local"), f.path("local"));
    p.material.E_star = l.number("E_star", ranges::kBondModulus);
    p.material.K_star = l.number("K_star", ranges::kStiffnessRatio);
    p.gap_ratio = l.number("gap_ratio", 0.0, kHuge);
    p.material.radius_factor = l.number("radius_factor", std::numeric_limits<double>::min(), 1.0);
    p.interface_rule =
        interface_rule_from_string(l.text("interface_rule"), l.path("interface_rule"));
    l.finish();
  }
  if (f.has("law")) p.law = read_table_law(f.member("law"), f.path("law"), p.material);
  {
    JsonFields a(f.member("achieved"), f.path("achieved"));
    p.E = a.number("E", 0.0, kHuge);
    p.nu = a.number("nu", -1.0, 0.5);
    p.G = a.number("G", 0.0, kHuge);
    p.E_error = a.number("E_error", -kHuge, kHuge);
    p.nu_error = a.number("nu_error", -2.0, 2.0);
    p.coordination = a.number("coordination", 0.0, kHuge);
    if (!a.member("converged").is_boolean()) {
      throw InputError(a.path("converged") + " must be true or false");
    }
    p.is_converged = a.member("converged").get<bool>();
    p.C = read_matrix(a, "stiffness");
    a.finish();
  }
  {
    JsonFields t(f.member("tolerances"), f.path("tolerances"));
    p.E_tolerance = t.number("E", 0.0, 1.0);
    p.nu_tolerance = t.number("nu", 0.0, 1.0);
    t.finish();
  }
  {
    JsonFields d(f.member("definitions"), f.path("definitions"));
    d.expect("E", definitions::kE);
    d.expect("nu", definitions::kNu);
    d.expect("G", definitions::kG);
    d.expect("gap_ratio", definitions::kGapRatio);
    d.expect("E_error", definitions::kEError);
    d.expect("nu_error", definitions::kNuError);
    d.expect("coordination", definitions::kCoordination);
    d.expect("stiffness", definitions::kStiffness);
    d.finish();
  }
  {
    JsonFields g(f.member("gap"), f.path("gap"));
    p.gap_mode = g.text("mode");
    if (p.gap_mode != "fixed" && p.gap_mode != "moved" && p.gap_mode != "free" &&
        p.gap_mode != "coordination") {
      throw InputError(g.path("mode") +
                       " must be \"fixed\", \"moved\", \"free\" or \"coordination\", got \"" +
                       p.gap_mode + "\"");
    }
    p.gap_requested = g.number("requested", 0.0, kHuge);
    if (p.gap_mode == "coordination")
      p.coordination_target = g.number("coordination_target", 0.0, kHuge);
    if (p.gap_mode == "free") p.modulus_ratio = g.number("modulus_ratio", 0.0, kHuge);
    std::tie(p.gap_min, p.gap_max) = read_range(g, "gap_range", 0.0, kHuge);
    g.finish();
  }
  {
    JsonFields r(f.member("reachable"), f.path("reachable"));
    std::tie(p.K_min, p.K_max) = read_range(r, "K_star", 0.0, kHuge);
    std::tie(p.reachable_nu_min, p.reachable_nu_max) = read_range(r, "nu", -1.0, 0.5);
    r.finish();
  }
  {
    JsonFields k(f.member("packing"), f.path("packing"));
    p.packing.origin = k.text("origin");
    if (p.packing.origin != "generated" && p.packing.origin != "file" &&
        p.packing.origin != "memory") {
      throw InputError(k.path("origin") + " must be \"generated\", \"file\" or \"memory\", got \"" +
                       p.packing.origin + "\"");
    }
    p.packing.spec.particles = static_cast<std::size_t>(k.integer("particles", 1, UINT32_MAX));
    p.packing.spec.mean_radius = k.number("mean_radius", std::numeric_limits<double>::min(), kHuge);
    p.packing.spec.radius_ratio = k.number("radius_ratio", 1.0, kHuge);
    p.packing.spec.packing_fraction = k.number("packing_fraction", 0.0, 1.0);
    p.packing.spec.seed = static_cast<std::uint64_t>(k.integer("seed", 0, INT64_MAX));
    p.packing.file = k.text_or("file", "");
    p.packing.content_hash = k.text_or("content_hash", "");
    k.finish();
  }
  {
    JsonFields s(f.member("solver"), f.path("solver"));
    s.expect("type", "static");
    p.solver_tolerance = s.number("tolerance", ranges::kSolverTolerance);
    s.expect("search_cases", "normal");
    s.expect("verification_cases", "all");
    s.finish();
  }
  {
    JsonFields r(f.member("run"), f.path("run"));
    p.evaluations = static_cast<int>(r.integer("evaluations", 0, INT32_MAX));
    p.computed = static_cast<int>(r.integer("computed", 0, INT32_MAX));
    p.cache_hits = static_cast<int>(r.integer("cache_hits", 0, INT32_MAX));
    p.wall_seconds = r.number("wall_seconds", 0.0, kHuge);
    p.code_version = r.text("code_version");
    p.date = r.text("date");
    r.finish();
  }
  f.finish();
  return p;
}

// An advisory lock on a folder (flock works on directories), held for the object's lifetime;
// locking the folder rather than a side file leaves nothing behind next to the tables.
class FolderLock {
 public:
  explicit FolderLock(const std::string& path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0) throw InputError(path + ": cannot open the folder to lock it");
    if (::flock(fd_, LOCK_EX) != 0) {
      ::close(fd_);
      throw InputError(path + ": cannot lock");
    }
  }
  ~FolderLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

std::string phase_calibration_json(const PhaseCalibration& phase) { return to_json(phase).dump(2); }

namespace {

// The checksum a table carries: FNV-1a 64 of its "phases" array written as compact JSON with
// sorted keys. Of the parsed values, not of the text: re-indenting a table keeps it valid;
// changing a value (even to another valid one) does not.
std::string phases_checksum(const nlohmann::json& phases) { return fnv1a64_hex(phases.dump()); }

}  // namespace

std::string calibration_table_json(const CalibrationTable& table) {
  ordered phases = ordered::array();
  for (const PhaseCalibration& p : table.phases) phases.push_back(to_json(p));
  ordered doc = {{"format", "dempc-calibration"},
                 {"version", kCalibrationTableVersion},
                 {"units", "SI"},
                 {"checksum", phases_checksum(nlohmann::json::parse(phases.dump()))},
                 {"phases", phases}};
  return doc.dump(2) + "\n";
}

namespace {

CalibrationTable parse_table(const nlohmann::json& doc, const std::string& source) {
  JsonFields f(doc, source);
  f.expect("format", "dempc-calibration");
  f.integer("version", kCalibrationTableVersion, kCalibrationTableVersion);
  f.expect("units", "SI");
  const std::string checksum = f.text_or("checksum", "");
  const nlohmann::json& phases = f.member("phases");
  if (!phases.is_array()) throw InputError(f.path("phases") + " must be an array");
  f.finish();
  CalibrationTable table;
  std::set<std::string> names;
  for (std::size_t k = 0; k < phases.size(); ++k) {
    const std::string where = f.path("phases") + "[" + std::to_string(k) + "]";
    PhaseCalibration p = parse_phase(phases[k], where);
    if (!names.insert(p.name).second) {
      throw InputError(where + ".name \"" + p.name + "\" appears twice");
    }
    table.phases.push_back(std::move(p));
  }
  // After the phases, so a wrong key is named as such; what is left is a valid edited value.
  table.has_checksum = !checksum.empty();
  if (table.has_checksum && checksum != phases_checksum(phases)) {
    throw InputError(f.path("checksum") + " is " + checksum + " but the phases give " +
                     phases_checksum(phases) +
                     ": the table was edited or damaged after dempc wrote it. Restore it, or "
                     "delete its \"checksum\" line to accept the values as they are (dempc "
                     "writes a new checksum on its next merge)");
  }
  return table;
}

}  // namespace

CalibrationTable parse_calibration_table(const std::string& text, const std::string& source) {
  return parse_table(parse_json_text(text, source), source);
}

CalibrationTable load_calibration_table(const std::string& path) {
  CalibrationTable table = parse_table(read_json_file(path), path);
  if (!table.has_checksum) {
    std::cerr << "warning: " << path
              << ": table without a checksum (written before dempc checksummed tables): "
                 "accepted as it is; the checksum is added when dempc next writes it\n";
  }
  return table;
}

void save_calibration_table(const CalibrationTable& table, const std::string& path) {
  write_file_atomically(path, calibration_table_json(table));
}

CalibrationTable merge_into_table_file(const std::string& path,
                                       const std::vector<PhaseCalibration>& phases) {
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!folder.empty()) std::filesystem::create_directories(folder, ec);
  if (ec) throw InputError(path + ": cannot create folder (" + ec.message() + ")");
  const std::string folder_name = folder.empty() ? std::string(".") : folder.string();
  FolderLock lock(folder_name);
  CalibrationTable table;
  if (std::filesystem::exists(path)) table = load_calibration_table(path);
  for (const PhaseCalibration& p : phases) merge_phase(table, p);
  save_calibration_table(table, path);
  return table;
}

}  // namespace dem::calibrate
