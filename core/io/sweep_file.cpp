// Reading sweep files.
// SPDX-License-Identifier: MIT
#include "core/io/sweep_file.hpp"

#include <filesystem>

#include "core/error.hpp"
#include "core/io/json_fields.hpp"

namespace dem {

SweepFile parse_sweep_file(const std::string& text, const std::string& source,
                           const std::string& base_dir) {
  const nlohmann::json doc = parse_json_text(text, source);
  const std::filesystem::path dir = base_dir;
  JsonFields top(doc, source);
  top.expect("format", "dempc-sweep");
  top.integer("version", 1, 1);
  SweepFile sweep;
  sweep.is_free_boundary = top.flag_or("free_boundary", false);
  if (top.has("reference")) sweep.reference = (dir / top.text("reference")).string();
  if (top.has("continuum")) sweep.continuum = (dir / top.text("continuum")).string();
  const nlohmann::json& list = top.member("series");
  if (!list.is_array() || list.empty()) {
    throw InputError(top.path("series") + " must be a non-empty list");
  }
  for (std::size_t k = 0; k < list.size(); ++k) {
    JsonFields s(list[k], top.path("series[" + std::to_string(k) + "]"));
    SweepSeries item;
    item.name = s.text("name");
    if (item.name.empty()) throw InputError(s.path("name") + " must not be empty");
    item.title = s.text_or("title", item.name);
    item.scene = (dir / s.text("scene")).string();
    item.paper_table = s.text_or("paper_table", "");
    const nlohmann::json& f = s.member("fractions");
    if (!f.is_array() || f.empty()) {
      throw InputError(s.path("fractions") + " must be a non-empty list");
    }
    for (std::size_t j = 0; j < f.size(); ++j) {
      const nlohmann::json& v = f[j];
      if (!v.is_number() || !(v.get<double>() >= 0.0) || !(v.get<double>() <= 0.75)) {
        throw InputError(s.path("fractions") + "[" + std::to_string(j) +
                         "] must be a number in [0, 0.75], got " + shown(v));
      }
      item.fractions.push_back(v.get<double>());
    }
    s.finish();
    sweep.series.push_back(std::move(item));
  }
  top.finish();
  return sweep;
}

SweepFile load_sweep_file(const std::string& path) {
  return parse_sweep_file(read_text_file(path), path,
                          std::filesystem::path(path).parent_path().string());
}

}  // namespace dem
