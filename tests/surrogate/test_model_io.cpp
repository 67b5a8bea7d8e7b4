// Tests of the versioned JSON model files: exact round trips and refusal of corrupted files.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "sample_data.hpp"
#include "surrogate/cross_validation.hpp"
#include "surrogate/least_squares_fit.hpp"
#include "surrogate/model_io.hpp"

using Catch::Matchers::Contains;
using dem::surrogate::InputSpace;
using dem::surrogate::load_model;
using dem::surrogate::model_from_json;
using dem::surrogate::model_to_json;
using dem::surrogate::ModelFileError;
using dem::surrogate::PolynomialModel;
using dem::surrogate::save_model;
using dem::surrogate::Transform;
using dem::surrogate::test::Random;
using dem::surrogate::test::uniform_samples;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// Cross-validated two-output model with awkward (non-representable) coefficients.
PolynomialModel cv_model() {
  const InputSpace space(
      {{"K_star", Transform::kLog, 0.3, 30.0}, {"gap", Transform::kIdentity, -0.1, 0.2}});
  const Eigen::MatrixXd x = uniform_samples(space, 60, 31);
  Random noise(32);
  Eigen::MatrixXd y(x.rows(), 2);
  for (Eigen::Index s = 0; s < x.rows(); ++s) {
    y(s, 0) = std::exp(0.3 * std::log(x(s, 0))) + x(s, 1) / 3.0 + 1e-3 * noise.normal();
    y(s, 1) = 0.2 - 0.01 * std::log(x(s, 0)) * x(s, 1) + 1e-4 * noise.normal();
  }
  PolynomialModel model = dem::surrogate::fit_with_cross_validation(space, {"E_star", "nu"}, x, y);
  model.set_metadata({{"scene", "data/scenes/sc_bonded_uniaxial.json"}, {"samples", "60"}});
  return model;
}

fs::path scratch_directory() {
  const fs::path dir = fs::temp_directory_path() / "dempc_test_surrogate_io";
  fs::create_directories(dir);
  return dir;
}

// model_from_json of the saved text after `edit`; returns the key the error names.
template <class Edit>
std::string refused_key(Edit edit) {
  json doc = json::parse(model_to_json(cv_model()));
  edit(doc);
  try {
    model_from_json(doc.dump(), "edited.json");
  } catch (const ModelFileError& e) {
    CHECK(e.source() == "edited.json");
    CHECK_THAT(std::string(e.what()), Contains("edited.json"));
    return e.key();
  }
  FAIL("the edited model was accepted");
  return "";
}

}  // namespace

TEST_CASE("Saved and loaded models evaluate bit-for-bit like the original", "[surrogate][io]") {
  const PolynomialModel model = cv_model();
  const fs::path path = scratch_directory() / "roundtrip.json";
  save_model(model, path.string());
  const PolynomialModel loaded = load_model(path.string());

  CHECK(loaded.inputs().names() == model.inputs().names());
  CHECK(loaded.inputs()[0].transform == Transform::kLog);
  CHECK(loaded.inputs()[0].lower == model.inputs()[0].lower);
  CHECK(loaded.output_names() == model.output_names());
  CHECK(loaded.degrees() == model.degrees());
  CHECK(loaded.coefficients() == model.coefficients());
  CHECK(loaded.metadata() == model.metadata());
  const auto& a = model.report();
  const auto& b = loaded.report();
  CHECK(b.method == a.method);
  CHECK(b.folds == a.folds);
  CHECK(b.seed == a.seed);
  CHECK(b.sample_count == a.sample_count);
  CHECK(b.degrees_tried == a.degrees_tried);
  CHECK(b.cv_rms_by_degree == a.cv_rms_by_degree);
  for (std::size_t k = 0; k < 2; ++k) {
    CHECK(b.outputs[k].cv_rms == a.outputs[k].cv_rms);
    CHECK(b.outputs[k].cv_max_abs_error == a.outputs[k].cv_max_abs_error);
    CHECK(b.outputs[k].training_rms == a.outputs[k].training_rms);
    CHECK(b.outputs[k].training_max == a.outputs[k].training_max);
  }
  const Eigen::MatrixXd points = uniform_samples(model.inputs(), 25, 1234);
  for (Eigen::Index s = 0; s < points.rows(); ++s) {
    const Eigen::VectorXd x = points.row(s).transpose();
    CHECK(loaded.value(x) == model.value(x));
    CHECK(loaded.jacobian(x) == model.jacobian(x));
  }
  // Saving again gives the same bytes; no temporary file is left behind.
  CHECK(model_to_json(loaded) == model_to_json(model));
  for (const auto& entry : fs::directory_iterator(path.parent_path())) {
    CHECK(entry.path().filename().string().find(".tmp-") == std::string::npos);
  }
  fs::remove(path);
}

TEST_CASE("A fixed-degree model without cross-validation round-trips with null CV fields",
          "[surrogate][io]") {
  const InputSpace space({{"x", Transform::kIdentity, 0.0, 1.0}});
  const Eigen::MatrixXd x = uniform_samples(space, 5, 2);
  const PolynomialModel model =
      dem::surrogate::fit_polynomial(space, {"f"}, x, (1.0 + x.array().square()).matrix(), 2);
  const std::string text = model_to_json(model);
  CHECK(json::parse(text)["outputs"][0]["report"]["cv_rms"].is_null());
  CHECK(json::parse(text)["format"] == "dempc-surrogate");
  CHECK(json::parse(text)["version"] == 1);
  const PolynomialModel loaded = model_from_json(text);
  CHECK(std::isnan(loaded.report().outputs[0].cv_rms));
  CHECK(loaded.value(Eigen::VectorXd::Constant(1, 0.3)) ==
        model.value(Eigen::VectorXd::Constant(1, 0.3)));
}

TEST_CASE("Corrupted, unknown-key, wrong-format and wrong-version files are refused naming the key",
          "[surrogate][io][errors]") {
  CHECK(refused_key([](json& j) { j["extra"] = 1; }) == "extra");
  CHECK(refused_key([](json& j) { j["outputs"][0]["report"]["bogus"] = 1; }) ==
        "outputs[0].report.bogus");
  CHECK(refused_key([](json& j) { j["version"] = 2; }) == "version");
  CHECK(refused_key([](json& j) { j["format"] = "dem-scene"; }) == "format");
  CHECK(refused_key([](json& j) { j.erase("metadata"); }) == "metadata");
  CHECK(refused_key([](json& j) { j["outputs"][1]["coefficients"].erase(0); }) ==
        "outputs[1].coefficients");
  CHECK(refused_key([](json& j) { j["outputs"][0]["coefficients"][2] = nullptr; }) ==
        "outputs[0].coefficients[2]");  // how a NaN is written by JSON serialisers
  CHECK(refused_key([](json& j) { j["outputs"][0]["coefficients"][1] = "0.5"; }) ==
        "outputs[0].coefficients[1]");
  CHECK(refused_key([](json& j) { j["inputs"][0]["transform"] = "sqrt"; }) ==
        "inputs[0].transform");
  CHECK(refused_key([](json& j) { j["inputs"][1]["upper"] = -0.1; }) == "inputs");
  CHECK(refused_key([](json& j) { j["inputs"].erase(1); }) == "basis.exponents");
  CHECK(refused_key([](json& j) {
          std::swap(j["basis"]["exponents"][1], j["basis"]["exponents"][2]);
        }) == "basis.exponents[1]");
  CHECK(refused_key([](json& j) { j["outputs"][0]["report"]["cv_rms"] = nullptr; }) ==
        "outputs[0].report.cv_rms");
  CHECK(refused_key([](json& j) { j["cross_validation"]["cv_rms_by_degree"].erase(0); }) ==
        "cross_validation.cv_rms_by_degree");
  CHECK(refused_key([](json& j) { j["metadata"]["n"] = 3; }) == "metadata.n");

  const std::string text = model_to_json(cv_model());
  CHECK_THROWS_AS(model_from_json(text.substr(0, text.size() / 2)), ModelFileError);
  CHECK_THROWS_AS(model_from_json("[1, 2, 3]"), ModelFileError);
  CHECK_THROWS_WITH(model_from_json("{\"format\": 1}"), Contains("key 'format'"));
  CHECK_THROWS_WITH(model_from_json("{\"format\": \"dempc-surrogate\"}"),
                    Contains("key 'version'"));
  // Truncated file on disk.
  const fs::path path = scratch_directory() / "truncated.json";
  std::ofstream(path) << text.substr(0, 100);
  CHECK_THROWS_AS(load_model(path.string()), ModelFileError);
  fs::remove(path);
  CHECK_THROWS_WITH(load_model((scratch_directory() / "missing.json").string()),
                    Contains("missing.json"));
}

TEST_CASE("Saving into a directory that does not exist throws naming the path",
          "[surrogate][io][errors]") {
  const std::string path = (scratch_directory() / "no_such_dir" / "model.json").string();
  CHECK_THROWS_WITH(save_model(cv_model(), path), Contains(path));
  CHECK_THROWS_AS(save_model(cv_model(), path), std::runtime_error);
}
