// Surrogate over one discrete input: a polynomial model of the other inputs at each node value.
// SPDX-License-Identifier: MIT
#include "surrogate/node_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace dem::surrogate {
namespace {

std::string shortest(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  for (int digits = 1; digits <= 17; ++digits) {
    char trial[32];
    std::snprintf(trial, sizeof trial, "%.*g", digits, value);
    if (std::strtod(trial, nullptr) == value) return trial;
  }
  return text;
}

std::string off_node_message(const std::string& name, double value,
                             const std::vector<double>& nodes) {
  std::string list;
  for (double node : nodes) list += (list.empty() ? "" : ", ") + shortest(node);
  return name + " = " + shortest(value) + " is not a node of the surrogate (nodes: " + list +
         "); it answers only at its nodes and does not interpolate between them";
}

}  // namespace

OffNode::OffNode(std::string input_name, double value, const std::vector<double>& nodes)
    : OutOfDomain(0, input_name, value, nodes.empty() ? value : nodes.front(),
                  nodes.empty() ? value : nodes.back()),
      message_(off_node_message(input_name, value, nodes)) {}

NodeModel::NodeModel(std::string node_input, std::vector<double> nodes,
                     std::vector<PolynomialModel> models)
    : node_input_(std::move(node_input)), nodes_(std::move(nodes)), models_(std::move(models)) {
  if (nodes_.empty()) throw std::invalid_argument("NodeModel: at least one node is needed");
  if (nodes_.size() != models_.size()) {
    throw std::invalid_argument("NodeModel: " + std::to_string(nodes_.size()) + " nodes but " +
                                std::to_string(models_.size()) + " models");
  }
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (!std::isfinite(nodes_[i]) || (i > 0 && !(nodes_[i] > nodes_[i - 1]))) {
      throw std::invalid_argument("NodeModel: nodes must be finite and strictly increasing (node " +
                                  std::to_string(i) + ")");
    }
  }
  const InputSpace& first = models_.front().inputs();
  for (std::size_t i = 0; i < models_.size(); ++i) {
    const InputSpace& in = models_[i].inputs();
    bool is_same = in.size() == first.size();
    for (std::size_t d = 0; is_same && d < in.size(); ++d) {
      is_same = in[d].name == first[d].name && in[d].transform == first[d].transform &&
                in[d].lower == first[d].lower && in[d].upper == first[d].upper;
    }
    if (!is_same) {
      throw std::invalid_argument("NodeModel: the model of node " + std::to_string(i) +
                                  " has other inputs than node 0's");
    }
    if (models_[i].output_names() != models_.front().output_names()) {
      throw std::invalid_argument("NodeModel: the model of node " + std::to_string(i) +
                                  " has other outputs than node 0's");
    }
    for (std::size_t d = 0; d < in.size(); ++d) {
      if (in[d].name == node_input_) {
        throw std::invalid_argument("NodeModel: the node input " + node_input_ +
                                    " is also an input of the node models");
      }
    }
  }
}

std::optional<std::size_t> NodeModel::find_node(double value) const {
  const auto it = std::lower_bound(nodes_.begin(), nodes_.end(), value);
  if (it == nodes_.end() || *it != value) return std::nullopt;
  return static_cast<std::size_t>(it - nodes_.begin());
}

const PolynomialModel& NodeModel::model_at(double value) const {
  const std::optional<std::size_t> i = find_node(value);
  if (!i) throw OffNode(node_input_, value, nodes_);
  return models_[*i];
}

double NodeModel::max_cv_error(std::size_t output) const {
  double worst = 0.0;
  for (const PolynomialModel& m : models_) {
    const double e = m.report().outputs.at(output).cv_max_abs_error;
    if (!std::isfinite(e)) return std::numeric_limits<double>::quiet_NaN();
    worst = std::max(worst, e);
  }
  return worst;
}

}  // namespace dem::surrogate
