// Versioned JSON files of polynomial surrogates ("format": "dempc-surrogate", "version": 1).
// SPDX-License-Identifier: MIT
#include "surrogate/model_io.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "surrogate/node_model.hpp"
#include "surrogate/polynomial_basis.hpp"

#ifndef DEM_VERSION
#define DEM_VERSION "unknown"
#endif

namespace dem::surrogate {

using nlohmann::json;
using nlohmann::ordered_json;

namespace {

constexpr const char* kBasisType = "legendre-total-degree";

std::string compose_message(const std::string& source, const std::string& key,
                            const std::string& reason) {
  if (key.empty()) return source + ": " + reason;
  return source + ": key '" + key + "': " + reason;
}

nlohmann::ordered_json number_or_null(double value) {
  return std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json(nullptr);
}

/// Checked access to a parsed document; every error names the source and the JSON path.
class Reader {
 public:
  /// `prefix`: the JSON path of the document read, for a model nested in another file.
  explicit Reader(std::string source, std::string prefix = "")
      : source_(std::move(source)), prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& reason) const {
    throw ModelFileError(
        source_, prefix_.empty() || key.empty() ? prefix_ + key : prefix_ + "." + key, reason);
  }

  const std::string& source() const { return source_; }

  const json& object(const json& value, const std::string& key,
                     const std::set<std::string>& allowed) const {
    if (!value.is_object()) fail(key, "expected an object, got " + std::string(value.type_name()));
    for (const auto& item : value.items()) {
      if (!allowed.count(item.key())) fail(join(key, item.key()), "unknown key");
    }
    for (const std::string& name : allowed) {
      if (!value.contains(name)) fail(join(key, name), "missing");
    }
    return value;
  }

  const json& array(const json& value, const std::string& key) const {
    if (!value.is_array()) fail(key, "expected an array, got " + std::string(value.type_name()));
    return value;
  }

  const json& array(const json& value, const std::string& key, std::size_t size) const {
    array(value, key);
    if (value.size() != size) {
      fail(key,
           "expected " + std::to_string(size) + " entries, got " + std::to_string(value.size()));
    }
    return value;
  }

  std::string string(const json& value, const std::string& key) const {
    if (!value.is_string()) fail(key, "expected a string, got " + std::string(value.type_name()));
    return value.get<std::string>();
  }

  double number(const json& value, const std::string& key) const {
    if (!value.is_number()) fail(key, "expected a number, got " + std::string(value.type_name()));
    const double result = value.get<double>();
    if (!std::isfinite(result)) fail(key, "not a finite number");
    return result;
  }

  double number_or_nan(const json& value, const std::string& key, bool is_null_expected) const {
    if (is_null_expected) {
      if (!value.is_null()) fail(key, "must be null when cross_validation.method is \"none\"");
      return std::numeric_limits<double>::quiet_NaN();
    }
    return number(value, key);
  }

  long long integer(const json& value, const std::string& key, long long lo, long long hi) const {
    if (!value.is_number_integer()) {
      fail(key, "expected an integer, got " + std::string(value.type_name()));
    }
    if (value.is_number_unsigned() &&
        value.get<std::uint64_t>() >
            static_cast<std::uint64_t>(std::numeric_limits<long long>::max())) {
      fail(key, "integer out of range");
    }
    const long long result = value.get<long long>();
    if (result < lo || result > hi) {
      fail(key, std::to_string(result) + " outside [" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "]");
    }
    return result;
  }

  std::uint64_t unsigned_integer(const json& value, const std::string& key) const {
    if (!value.is_number_unsigned()) {
      fail(key, "expected a non-negative integer, got " + std::string(value.type_name()));
    }
    return value.get<std::uint64_t>();
  }

  static std::string join(const std::string& key, const std::string& child) {
    return key.empty() ? child : key + "." + child;
  }
  static std::string index(const std::string& key, std::size_t i) {
    return key + "[" + std::to_string(i) + "]";
  }

 private:
  std::string source_;
  std::string prefix_;
};

// Format and version first: for a foreign file they are the only meaningful complaint.
void check_format_and_version(const json& doc, const Reader& in) {
  if (!doc.is_object()) in.fail("", "expected a JSON object, got " + std::string(doc.type_name()));
  if (!doc.contains("format")) in.fail("format", "missing (not a dempc-surrogate file)");
  if (in.string(doc["format"], "format") != kModelFormat) {
    in.fail("format", "expected \"" + std::string(kModelFormat) + "\", got \"" +
                          doc["format"].get<std::string>() + "\"");
  }
  if (!doc.contains("version")) in.fail("version", "missing");
  if (!doc["version"].is_number_integer() ||
      doc["version"].get<long long>() != kModelFormatVersion) {
    const json& version = doc["version"];  // a container is named, not dumped (deep nesting)
    in.fail("version", "unsupported version " +
                           (version.is_primitive() ? version.dump() : version.type_name()) +
                           " (this build reads " +
                           std::to_string(kModelFormatVersion) + ")");
  }
}

std::map<std::string, std::string> parse_metadata(const json& meta, const Reader& in) {
  if (!meta.is_object()) in.fail("metadata", "expected an object of strings");
  std::map<std::string, std::string> metadata;
  for (const auto& item : meta.items()) {
    metadata[item.key()] = in.string(item.value(), Reader::join("metadata", item.key()));
  }
  return metadata;
}

ModelForm form_of(const json& doc, const Reader& in) {
  check_format_and_version(doc, in);
  if (!doc.contains("form")) return ModelForm::kPolynomial;  // files from before forms
  const std::string form = in.string(doc["form"], "form");
  if (form != kNodeForm) {
    in.fail("form", "unknown form \"" + form + "\" (this build reads \"" + kNodeForm +
                        "\", or no form for one polynomial)");
  }
  return ModelForm::kNodes;
}

PolynomialModel parse_model(const json& doc, const Reader& in) {
  if (form_of(doc, in) != ModelForm::kPolynomial) {
    in.fail("form", "a \"" + std::string(kNodeForm) +
                        "\" model (one polynomial per node): read it with load_node_model()");
  }
  in.object(doc, "",
            {"format", "version", "writer", "inputs", "outputs", "basis", "cross_validation",
             "metadata"});
  in.string(doc["writer"], "writer");

  // Inputs.
  const json& inputs_json = in.array(doc["inputs"], "inputs");
  if (inputs_json.empty()) in.fail("inputs", "at least one input is needed");
  std::vector<InputDimension> dims;
  for (std::size_t i = 0; i < inputs_json.size(); ++i) {
    const std::string key = Reader::index("inputs", i);
    const json& item = in.object(inputs_json[i], key, {"name", "transform", "lower", "upper"});
    InputDimension dim;
    dim.name = in.string(item["name"], key + ".name");
    try {
      dim.transform = transform_from_name(in.string(item["transform"], key + ".transform"));
    } catch (const std::invalid_argument& e) {
      in.fail(key + ".transform", e.what());
    }
    dim.lower = in.number(item["lower"], key + ".lower");
    dim.upper = in.number(item["upper"], key + ".upper");
    dims.push_back(dim);
  }
  const std::size_t d = dims.size();
  std::optional<InputSpace> space;
  try {
    space.emplace(dims);
  } catch (const std::invalid_argument& e) {
    in.fail("inputs", e.what());
  }

  // Basis.
  const json& basis_json = in.object(doc["basis"], "basis", {"type", "degree", "exponents"});
  if (in.string(basis_json["type"], "basis.type") != kBasisType) {
    in.fail("basis.type", "expected \"" + std::string(kBasisType) + "\"");
  }
  const int max_degree = static_cast<int>(
      in.integer(basis_json["degree"], "basis.degree", 0, PolynomialBasis::kMaxDegree));
  const PolynomialBasis basis(d, max_degree);
  const json& exponents = in.array(basis_json["exponents"], "basis.exponents", basis.size());
  for (std::size_t j = 0; j < basis.size(); ++j) {
    const std::string key = Reader::index("basis.exponents", j);
    const json& row = in.array(exponents[j], key, d);
    for (std::size_t i = 0; i < d; ++i) {
      if (in.integer(row[i], Reader::index(key, i), 0, max_degree) != basis.exponents()[j][i]) {
        in.fail(key, "term order differs from this build's Legendre basis");
      }
    }
  }

  // Cross-validation summary.
  const json& cv =
      in.object(doc["cross_validation"], "cross_validation",
                {"method", "folds", "seed", "sample_count", "degrees_tried", "cv_rms_by_degree"});
  FitReport report;
  try {
    report.method =
        cross_validation_method_from_name(in.string(cv["method"], "cross_validation.method"));
  } catch (const std::invalid_argument& e) {
    in.fail("cross_validation.method", e.what());
  }
  const bool is_cv = report.method != CrossValidationMethod::kNone;
  report.sample_count =
      static_cast<std::size_t>(in.integer(cv["sample_count"], "cross_validation.sample_count", 1,
                                          std::numeric_limits<long long>::max()));
  report.folds = static_cast<int>(
      in.integer(cv["folds"], "cross_validation.folds", 0, std::numeric_limits<int>::max()));
  report.seed = in.unsigned_integer(cv["seed"], "cross_validation.seed");
  if ((report.method == CrossValidationMethod::kNone && report.folds != 0) ||
      (report.method == CrossValidationMethod::kKFold &&
       (report.folds < 2 || static_cast<std::size_t>(report.folds) > report.sample_count)) ||
      (report.method == CrossValidationMethod::kLeaveOneOut &&
       static_cast<std::size_t>(report.folds) != report.sample_count)) {
    in.fail("cross_validation.folds", std::to_string(report.folds) + " does not fit method \"" +
                                          cross_validation_method_name(report.method) + "\"");
  }
  const json& tried = in.array(cv["degrees_tried"], "cross_validation.degrees_tried");
  if (is_cv == tried.empty()) {
    in.fail("cross_validation.degrees_tried", is_cv ? "empty although cross-validation was run"
                                                    : "must be empty for method \"none\"");
  }
  for (std::size_t r = 0; r < tried.size(); ++r) {
    const int p =
        static_cast<int>(in.integer(tried[r], Reader::index("cross_validation.degrees_tried", r), 0,
                                    PolynomialBasis::kMaxDegree));
    if (!report.degrees_tried.empty() && p <= report.degrees_tried.back()) {
      in.fail(Reader::index("cross_validation.degrees_tried", r), "degrees must increase");
    }
    report.degrees_tried.push_back(p);
  }

  // Outputs.
  const json& outputs_json = in.array(doc["outputs"], "outputs");
  if (outputs_json.empty()) in.fail("outputs", "at least one output is needed");
  const std::size_t q = outputs_json.size();
  const json& table =
      in.array(cv["cv_rms_by_degree"], "cross_validation.cv_rms_by_degree", tried.size());
  report.cv_rms_by_degree.resize(static_cast<Eigen::Index>(tried.size()),
                                 static_cast<Eigen::Index>(q));
  for (std::size_t r = 0; r < tried.size(); ++r) {
    const std::string key = Reader::index("cross_validation.cv_rms_by_degree", r);
    const json& row = in.array(table[r], key, q);
    for (std::size_t k = 0; k < q; ++k) {
      report.cv_rms_by_degree(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) =
          in.number(row[k], Reader::index(key, k));
    }
  }

  std::vector<std::string> names;
  std::vector<int> degrees;
  Eigen::MatrixXd coefficients =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(basis.size()), static_cast<Eigen::Index>(q));
  for (std::size_t k = 0; k < q; ++k) {
    const std::string key = Reader::index("outputs", k);
    const json& item =
        in.object(outputs_json[k], key, {"name", "degree", "coefficients", "report"});
    names.push_back(in.string(item["name"], key + ".name"));
    const int degree = static_cast<int>(in.integer(item["degree"], key + ".degree", 0, max_degree));
    degrees.push_back(degree);
    const std::size_t terms = PolynomialBasis::term_count(d, degree);
    const json& c = in.array(item["coefficients"], key + ".coefficients", terms);
    for (std::size_t j = 0; j < terms; ++j) {
      coefficients(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k)) =
          in.number(c[j], Reader::index(key + ".coefficients", j));
    }
    const std::string rkey = key + ".report";
    const json& rj = in.object(item["report"], rkey,
                               {"term_count", "training_rms", "cv_rms", "cv_max_abs_error",
                                "training_min", "training_max"});
    OutputReport out;
    out.degree = degree;
    out.term_count = static_cast<std::size_t>(in.integer(rj["term_count"], rkey + ".term_count", 1,
                                                         std::numeric_limits<long long>::max()));
    if (out.term_count != terms) {
      in.fail(rkey + ".term_count", "expected " + std::to_string(terms) + " for degree " +
                                        std::to_string(degree) + " in " + std::to_string(d) +
                                        " inputs");
    }
    out.training_rms = in.number(rj["training_rms"], rkey + ".training_rms");
    out.cv_rms = in.number_or_nan(rj["cv_rms"], rkey + ".cv_rms", !is_cv);
    out.cv_max_abs_error =
        in.number_or_nan(rj["cv_max_abs_error"], rkey + ".cv_max_abs_error", !is_cv);
    out.training_min = in.number(rj["training_min"], rkey + ".training_min");
    out.training_max = in.number(rj["training_max"], rkey + ".training_max");
    if (out.training_min > out.training_max)
      in.fail(rkey + ".training_min", "exceeds training_max");
    report.outputs.push_back(out);
  }
  if (*std::max_element(degrees.begin(), degrees.end()) != max_degree) {
    in.fail("basis.degree", "must equal the highest output degree");
  }

  // Metadata.
  std::map<std::string, std::string> metadata = parse_metadata(doc["metadata"], in);

  try {
    PolynomialModel model(std::move(*space), names, degrees, coefficients, report);
    model.set_metadata(std::move(metadata));
    return model;
  } catch (const std::invalid_argument& e) {
    in.fail("outputs", e.what());
  }
}

}  // namespace

ModelFileError::ModelFileError(std::string source, std::string key, const std::string& reason)
    : std::runtime_error(compose_message(source, key, reason)),
      source_(std::move(source)),
      key_(std::move(key)) {}

namespace {

ordered_json model_document(const PolynomialModel& model) {
  // Insertion order, so a reader sees format and version first.
  const FitReport& report = model.report();
  ordered_json doc;
  doc["format"] = kModelFormat;
  doc["version"] = kModelFormatVersion;
  doc["writer"] = std::string("dempc ") + DEM_VERSION;

  ordered_json inputs = ordered_json::array();
  for (const InputDimension& dim : model.inputs().dimensions()) {
    inputs.push_back({{"name", dim.name},
                      {"transform", transform_name(dim.transform)},
                      {"lower", dim.lower},
                      {"upper", dim.upper}});
  }
  doc["inputs"] = inputs;

  ordered_json outputs = ordered_json::array();
  for (std::size_t k = 0; k < model.output_count(); ++k) {
    const OutputReport& out = report.outputs[k];
    const auto terms = static_cast<Eigen::Index>(
        PolynomialBasis::term_count(model.input_count(), model.degrees()[k]));
    ordered_json coefficients = ordered_json::array();
    for (Eigen::Index j = 0; j < terms; ++j) {
      coefficients.push_back(model.coefficients()(j, static_cast<Eigen::Index>(k)));
    }
    outputs.push_back({{"name", model.output_names()[k]},
                       {"degree", model.degrees()[k]},
                       {"coefficients", coefficients},
                       {"report",
                        {{"term_count", out.term_count},
                         {"training_rms", out.training_rms},
                         {"cv_rms", number_or_null(out.cv_rms)},
                         {"cv_max_abs_error", number_or_null(out.cv_max_abs_error)},
                         {"training_min", out.training_min},
                         {"training_max", out.training_max}}}});
  }
  doc["outputs"] = outputs;

  doc["basis"] = {{"type", kBasisType},
                  {"degree", model.basis().degree()},
                  {"exponents", model.basis().exponents()}};

  ordered_json table = ordered_json::array();
  for (Eigen::Index r = 0; r < report.cv_rms_by_degree.rows(); ++r) {
    ordered_json row = ordered_json::array();
    for (Eigen::Index k = 0; k < report.cv_rms_by_degree.cols(); ++k) {
      row.push_back(number_or_null(report.cv_rms_by_degree(r, k)));
    }
    table.push_back(row);
  }
  doc["cross_validation"] = {{"method", cross_validation_method_name(report.method)},
                             {"folds", report.folds},
                             {"seed", report.seed},
                             {"sample_count", report.sample_count},
                             {"degrees_tried", report.degrees_tried},
                             {"cv_rms_by_degree", table}};

  ordered_json metadata = ordered_json::object();
  for (const auto& [key, value] : model.metadata()) metadata[key] = value;
  doc["metadata"] = metadata;
  return doc;
}

json parse_text(const std::string& text, const Reader& in) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e400
    in.fail("", std::string("not valid JSON: ") + e.what());
  }
}

NodeModel parse_node_model(const json& doc, const Reader& in) {
  if (form_of(doc, in) != ModelForm::kNodes) {
    in.fail("form", "missing: a model of one polynomial (read it with load_model())");
  }
  in.object(doc, "", {"format", "version", "form", "writer", "node_input", "nodes", "metadata"});
  in.string(doc["writer"], "writer");
  const std::string node_input = in.string(doc["node_input"], "node_input");
  const json& items = in.array(doc["nodes"], "nodes");
  if (items.empty()) in.fail("nodes", "at least one node is needed");
  std::vector<double> values;
  std::vector<PolynomialModel> models;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string key = Reader::index("nodes", i);
    const json& item = in.object(items[i], key, {"value", "model"});
    values.push_back(in.number(item["value"], key + ".value"));
    if (i > 0 && !(values[i] > values[i - 1])) {
      in.fail(key + ".value", "nodes must be strictly increasing");
    }
    models.push_back(parse_model(item["model"], Reader(in.source(), key + ".model")));
  }
  for (const InputDimension& dim : models.front().inputs().dimensions()) {
    if (dim.name == node_input) in.fail("node_input", "is also an input of the node models");
  }
  std::map<std::string, std::string> metadata = parse_metadata(doc["metadata"], in);
  try {
    NodeModel model(node_input, std::move(values), std::move(models));
    model.set_metadata(std::move(metadata));
    return model;
  } catch (const std::invalid_argument& e) {
    in.fail("nodes", e.what());
  }
}

void save_text(const std::string& text, const std::string& path) {
  namespace fs = std::filesystem;
  // Unique per process and call; the same directory keeps std::rename atomic (one filesystem).
  // The PID comes first so that a later run can tell a temporary left by a killed writer.
  static std::atomic<unsigned long long> counter{0};
  const auto stamp =
      static_cast<unsigned long long>(std::chrono::steady_clock::now().time_since_epoch().count());
  const std::string temporary = path + ".tmp-" + std::to_string(::getpid()) + "-" +
                                std::to_string(stamp) + "-" + std::to_string(counter.fetch_add(1));
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw ModelFileError(
          path, "", "cannot create temporary file '" + temporary + "': " + std::strerror(errno));
    }
    out << text;
    out.flush();
    if (!out) {
      out.close();
      std::error_code ignored;
      fs::remove(temporary, ignored);
      throw ModelFileError(path, "", "cannot write temporary file '" + temporary + "'");
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw ModelFileError(path, "", "cannot rename '" + temporary + "' to it: " + reason);
  }
}

std::string load_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelFileError(path, "", std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw ModelFileError(path, "", "read error");
  return buffer.str();
}

}  // namespace

std::string model_to_json(const PolynomialModel& model) {
  return model_document(model).dump(2) + "\n";
}

std::string node_model_to_json(const NodeModel& model) {
  ordered_json doc;
  doc["format"] = kModelFormat;
  doc["version"] = kModelFormatVersion;
  doc["form"] = kNodeForm;
  doc["writer"] = std::string("dempc ") + DEM_VERSION;
  doc["node_input"] = model.node_input();
  ordered_json nodes = ordered_json::array();
  for (std::size_t i = 0; i < model.node_count(); ++i) {
    nodes.push_back({{"value", model.nodes()[i]}, {"model", model_document(model.model(i))}});
  }
  doc["nodes"] = nodes;
  ordered_json metadata = ordered_json::object();
  for (const auto& [key, value] : model.metadata()) metadata[key] = value;
  doc["metadata"] = metadata;
  return doc.dump(2) + "\n";
}

ModelForm model_form(const std::string& text, const std::string& source) {
  const Reader in(source);
  return form_of(parse_text(text, in), in);
}

ModelForm load_model_form(const std::string& path) { return model_form(load_text(path), path); }

NodeModel node_model_from_json(const std::string& text, const std::string& source) {
  const Reader in(source);
  return parse_node_model(parse_text(text, in), in);
}

void save_node_model(const NodeModel& model, const std::string& path) {
  save_text(node_model_to_json(model), path);
}

NodeModel load_node_model(const std::string& path) {
  return node_model_from_json(load_text(path), path);
}

PolynomialModel model_from_json(const std::string& text, const std::string& source) {
  const Reader in(source);
  return parse_model(parse_text(text, in), in);
}

void save_model(const PolynomialModel& model, const std::string& path) {
  save_text(model_to_json(model), path);
}

PolynomialModel load_model(const std::string& path) {
  return model_from_json(load_text(path), path);
}

}  // namespace dem::surrogate
