// Surrogate over one discrete input: a polynomial model of the other inputs at each node value.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "surrogate/input_space.hpp"
#include "surrogate/polynomial_model.hpp"

namespace dem::surrogate {

/// A value of the node input that is not one of the nodes. Derives from OutOfDomain so that
/// callers that refuse points outside a model's domain refuse it too, with its own message.
class OffNode : public OutOfDomain {
 public:
  OffNode(std::string input_name, double value, const std::vector<double>& nodes);
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  std::string message_;
};

/// Models of the same outputs over the same box of the other inputs, one per value ("node") of a
/// discrete input. It answers only at a node, exactly: data that are rough in the node input
/// (e.g. bonds entering one by one as the gap grows) are not interpolated between nodes.
class NodeModel {
 public:
  /// @param node_input name of the discrete input (not one of the models' inputs)
  /// @param nodes its values, strictly increasing and finite, one per model [input units]
  /// @throws std::invalid_argument on an empty or unsorted node list, a count mismatch, or
  /// models whose inputs (names, transforms, bounds) or output names differ.
  NodeModel(std::string node_input, std::vector<double> nodes, std::vector<PolynomialModel> models);

  const std::string& node_input() const { return node_input_; }
  const std::vector<double>& nodes() const { return nodes_; }
  std::size_t node_count() const { return nodes_.size(); }
  const PolynomialModel& model(std::size_t node) const { return models_.at(node); }
  const InputSpace& inputs() const { return models_.front().inputs(); }  ///< the other inputs
  const std::vector<std::string>& output_names() const { return models_.front().output_names(); }

  /// Index of the node equal to `value` (exact comparison), if any.
  std::optional<std::size_t> find_node(double value) const;
  /// The model at node `value`. @throws OffNode if `value` is not a node.
  const PolynomialModel& model_at(double value) const;

  /// Largest cross-validated max |error| of output k over the nodes (NaN if a node has no CV).
  double max_cv_error(std::size_t output) const;

  /// Free-form provenance; saved and loaded verbatim.
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  void set_metadata(std::map<std::string, std::string> metadata) {
    metadata_ = std::move(metadata);
  }

 private:
  std::string node_input_;
  std::vector<double> nodes_;
  std::vector<PolynomialModel> models_;
  std::map<std::string, std::string> metadata_;
};

}  // namespace dem::surrogate
