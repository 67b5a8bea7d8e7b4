// Tests of node models: exact answers at the nodes only, and their versioned files.
// SPDX-License-Identifier: MIT
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "surrogate/cross_validation.hpp"
#include "surrogate/model_io.hpp"
#include "surrogate/node_model.hpp"

using Catch::Matchers::Contains;
using dem::surrogate::InputSpace;
using dem::surrogate::ModelFileError;
using dem::surrogate::ModelForm;
using dem::surrogate::node_model_from_json;
using dem::surrogate::node_model_to_json;
using dem::surrogate::NodeModel;
using dem::surrogate::OffNode;
using dem::surrogate::OutOfDomain;
using dem::surrogate::PolynomialModel;
using dem::surrogate::Transform;
using nlohmann::json;

namespace {

// f(K; g) = g + ln K / (1 + g): at node g a polynomial of degree 1 in ln K, with a slope
// that differs between nodes, so a model at the wrong node gives a wrong answer.
double law(double K, double g) { return g + std::log(K) / (1.0 + g); }

PolynomialModel fit_at(double g) {
  const InputSpace space({{"K_star", Transform::kLog, 0.2, 1e4}});
  Eigen::MatrixXd x(9, 1), y(9, 1);
  for (Eigen::Index i = 0; i < 9; ++i) {
    x(i, 0) = 0.2 * std::pow(5e4, static_cast<double>(i) / 8.0);
    y(i, 0) = law(x(i, 0), g);
  }
  dem::surrogate::CrossValidationOptions cv;
  cv.method = dem::surrogate::CrossValidationMethod::kLeaveOneOut;
  cv.max_degree = 3;
  return dem::surrogate::fit_with_cross_validation(space, {"f"}, x, y, cv);
}

NodeModel three_nodes() {
  NodeModel m("gap_ratio", {0.05, 0.4, 1.0}, {fit_at(0.05), fit_at(0.4), fit_at(1.0)});
  m.set_metadata({{"kind", "test"}});
  return m;
}

// node_model_from_json of the saved text after `edit`; returns the key the error names.
template <class Edit>
std::string refused_key(Edit edit) {
  json doc = json::parse(node_model_to_json(three_nodes()));
  edit(doc);
  try {
    node_model_from_json(doc.dump(), "edited.json");
  } catch (const ModelFileError& e) {
    return e.key();
  }
  return "(accepted)";
}

}  // namespace

TEST_CASE("A node model answers exactly at its nodes and refuses values between them",
          "[surrogate][nodes]") {
  const NodeModel m = three_nodes();
  for (const double g : {0.05, 0.4, 1.0}) {
    const double value = m.model_at(g).value(Eigen::VectorXd::Constant(1, 37.0))[0];
    CHECK(value == Approx(law(37.0, g)).epsilon(1e-12));
  }
  REQUIRE(m.find_node(0.4).has_value());
  CHECK(*m.find_node(0.4) == 1);
  CHECK_FALSE(m.find_node(0.3).has_value());
  CHECK_THROWS_AS(m.model_at(0.3), OffNode);
  CHECK_THROWS_AS(m.model_at(0.3), OutOfDomain);  // so every domain check refuses it too
  CHECK_THROWS_WITH(m.model_at(0.3),
                    Contains("gap_ratio = 0.3 is not a node") && Contains("nodes: 0.05, 0.4, 1"));
  // Exact data: the leave-one-out errors are round-off.
  CHECK(m.max_cv_error(0) < 1e-9);
}

TEST_CASE("A node model is refused with unsorted nodes or mismatched models",
          "[surrogate][nodes][errors]") {
  CHECK_THROWS_AS(NodeModel("gap_ratio", {0.4, 0.05}, {fit_at(0.4), fit_at(0.05)}),
                  std::invalid_argument);
  CHECK_THROWS_AS(NodeModel("gap_ratio", {0.05, 0.4}, {fit_at(0.05)}), std::invalid_argument);
  CHECK_THROWS_AS(NodeModel("K_star", {0.05}, {fit_at(0.05)}), std::invalid_argument);
}

TEST_CASE("A saved node model loads bit-for-bit and says its form", "[surrogate][nodes][io]") {
  const NodeModel m = three_nodes();
  const std::string path =
      (std::filesystem::temp_directory_path() / "dempc_test_node_model.json").string();
  dem::surrogate::save_node_model(m, path);
  CHECK(dem::surrogate::load_model_form(path) == ModelForm::kNodes);
  const NodeModel back = dem::surrogate::load_node_model(path);
  REQUIRE(back.nodes() == m.nodes());
  CHECK(back.metadata() == m.metadata());
  for (std::size_t i = 0; i < m.node_count(); ++i) {
    const Eigen::VectorXd K = Eigen::VectorXd::Constant(1, 3.7);
    CHECK(back.model(i).value(K)[0] == m.model(i).value(K)[0]);
  }
  std::filesystem::remove(path);
  CHECK(dem::surrogate::model_form(dem::surrogate::model_to_json(fit_at(0.4))) ==
        ModelForm::kPolynomial);
}

TEST_CASE("Node-model files with an unknown form or bad nodes are refused naming the key",
          "[surrogate][nodes][io][errors]") {
  CHECK(refused_key([](json& d) { d["form"] = "spline"; }) == "form");
  CHECK(refused_key([](json& d) { d.erase("form"); }) == "form");
  CHECK(refused_key([](json& d) { d["nodes"][1]["value"] = 0.01; }) == "nodes[1].value");
  CHECK(refused_key([](json& d) { d["nodes"][2]["model"]["outputs"][0]["degree"] = "x"; }) ==
        "nodes[2].model.outputs[0].degree");
  CHECK(refused_key([](json& d) { d["extra"] = 1; }) == "extra");
  // The one-polynomial reader refuses a node file by its form, and so does an old-style check.
  try {
    dem::surrogate::model_from_json(node_model_to_json(three_nodes()), "n.json");
    FAIL("a node file was read as one polynomial");
  } catch (const ModelFileError& e) {
    CHECK(e.key() == "form");
  }
  CHECK_THROWS_WITH(dem::surrogate::model_form("{\"format\": \"dempc-surrogate\", \"version\": 1, "
                                               "\"form\": \"spline\"}"),
                    Contains("key 'form'") && Contains("unknown form \"spline\""));
}
