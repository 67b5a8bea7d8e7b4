// Reading reference files with every key checked.
// SPDX-License-Identifier: MIT
#include "apps/reference_io.hpp"

#include "core/error.hpp"
#include "core/io/json_fields.hpp"

namespace dem::app {
namespace {

Eigen::Vector3d triple(const nlohmann::json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 3) {
    throw InputError(where + " must be [min, max, mean] deviations, got " + shown(value));
  }
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    if (!value[k].is_number() || !(value[k].get<double>() >= 0.0) ||
        !(value[k].get<double>() <= 10.0)) {
      throw InputError(where + "[" + std::to_string(k) + "] must be a deviation in [0, 10], got " +
                       shown(value[k]));
    }
    v[k] = value[k].get<double>();
  }
  return v;
}

}  // namespace

ReferenceFile load_reference_file(const std::string& path) {
  const nlohmann::json doc = read_json_file(path);
  JsonFields top(doc, path);
  top.expect("format", "dempc-reference");
  top.integer("version", 1, 1);
  top.text("units");
  top.text_or("source", "");
  const nlohmann::json& cases = top.member("cases");
  JsonFields(cases, top.path("cases"));  // an object
  ReferenceFile file;
  for (const auto& entry : cases.items()) {
    const std::string where = top.path("cases") + "." + entry.key();
    JsonFields item(entry.value(), where);
    if (item.has("tensors")) {
      ReferenceCase c;
      c.fraction = item.number("fraction", 0.0, 1.0);
      const nlohmann::json& tensors = item.member("tensors");
      JsonFields(tensors, item.path("tensors"));
      for (const auto& t : tensors.items()) {
        JsonFields C(t.value(), item.path("tensors") + "." + t.key());
        c.tensors.push_back(
            {t.key(), Eigen::Vector3d(C.number("C11", 1e-9, 1e4), C.number("C12", -1e4, 1e4),
                                      C.number("C44", 1e-9, 1e4))});
        C.finish();
      }
      file.cases.emplace(entry.key(), std::move(c));
    } else {
      DeviationTable table;
      table.reference_bound = item.text("reference_bound");
      if (table.reference_bound != "HS-" && table.reference_bound != "HS+") {
        throw InputError(item.path("reference_bound") + " must be \"HS-\" or \"HS+\", got \"" +
                         table.reference_bound + "\"");
      }
      const nlohmann::json& rows = item.member("rows");
      JsonFields(rows, item.path("rows"));
      for (const auto& r : rows.items()) {
        JsonFields row(r.value(), item.path("rows") + "." + r.key());
        table.rows.push_back({r.key(), triple(row.member("E"), row.path("E")),
                              triple(row.member("nu"), row.path("nu"))});
        row.finish();
      }
      file.tables.emplace(entry.key(), std::move(table));
    }
    item.finish();
  }
  top.finish();
  return file;
}

}  // namespace dem::app
