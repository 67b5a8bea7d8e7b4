// Versioned JSON files of surrogates ("format": "dempc-surrogate", "version": 1): one polynomial,
// or one polynomial per node of a discrete input ("form": "nodes").
// SPDX-License-Identifier: MIT
#pragma once
#include <stdexcept>
#include <string>

#include "surrogate/node_model.hpp"
#include "surrogate/polynomial_model.hpp"

namespace dem::surrogate {

/// A model file that cannot be read or written, or whose content is invalid. what() names the
/// source (path or "<string>"), the offending key (e.g. "outputs[1].coefficients[3]") and why.
class ModelFileError : public std::runtime_error {
 public:
  ModelFileError(std::string source, std::string key, const std::string& reason);

  const std::string& source() const { return source_; }  ///< file path or "<string>"
  const std::string& key() const { return key_; }        ///< JSON path; empty for I/O failures

 private:
  std::string source_;
  std::string key_;
};

/// Format tag and version written and accepted.
inline constexpr const char* kModelFormat = "dempc-surrogate";
inline constexpr int kModelFormatVersion = 1;
/// The "form" of a node-model file; a file without "form" holds one polynomial.
inline constexpr const char* kNodeForm = "nodes";

/// What a model file holds.
enum class ModelForm {
  kPolynomial,  ///< no "form" key: one PolynomialModel (every file written before forms)
  kNodes,       ///< "form": "nodes": a NodeModel
};

/// The model as JSON text (2-space indent). Doubles are written in shortest round-trip form, so
/// model_from_json(model_to_json(m)) evaluates bit-for-bit like m. Layout:
///   { "format": "dempc-surrogate", "version": 1, "writer": "dempc <version>",
///     "inputs":  [ {"name", "transform": "identity"|"log", "lower", "upper"} ... ],
///     "outputs": [ {"name", "degree", "coefficients": [term_count(d, degree) numbers],
///                   "report": {"term_count", "training_rms", "cv_rms", "cv_max_abs_error",
///                              "training_min", "training_max"}} ... ],
///     "basis": {"type": "legendre-total-degree", "degree", "exponents": [[a_1..a_d] ...]},
///     "cross_validation": {"method": "none"|"k-fold"|"leave-one-out", "folds", "seed",
///                          "sample_count", "degrees_tried", "cv_rms_by_degree": [[per output]]},
///     "metadata": {string: string} }
/// cv_rms and cv_max_abs_error are null exactly when the method is "none".
std::string model_to_json(const PolynomialModel& model);

/// Parses and validates model_to_json() text: format and version must match, every key listed
/// above must be present and no other key may appear, sizes must agree, numbers must be finite,
/// the stored basis exponents must equal PolynomialBasis' order; a file with a "form" is refused
/// naming that key.
/// @throws ModelFileError naming `source` and the key otherwise.
PolynomialModel model_from_json(const std::string& text, const std::string& source = "<string>");

/// Writes model_to_json(model) atomically: to a temporary file in the same directory, then
/// std::rename over `path`, so readers never see a half-written model.
/// @throws ModelFileError naming the path if any step fails (the temporary file is removed).
void save_model(const PolynomialModel& model, const std::string& path);

/// Reads a file written by save_model(). @throws ModelFileError (unreadable file or bad content).
PolynomialModel load_model(const std::string& path);

/// The form of a model file's text, after its format and version are checked.
/// @throws ModelFileError naming `source` and the key ("form" for an unknown form).
ModelForm model_form(const std::string& text, const std::string& source = "<string>");
/// model_form() of a file. @throws ModelFileError (unreadable file, bad format or form).
ModelForm load_model_form(const std::string& path);

/// A NodeModel as JSON text, in the same number form as model_to_json(). Layout:
///   { "format": "dempc-surrogate", "version": 1, "form": "nodes", "writer": "dempc <version>",
///     "node_input": name,
///     "nodes": [ {"value": number, "model": <model_to_json() document>} ... ],
///     "metadata": {string: string} }
std::string node_model_to_json(const NodeModel& model);

/// Parses and validates node_model_to_json() text as model_from_json() does, every node's model
/// included (its keys named "nodes[i].model.<key>"); node values must strictly increase.
/// @throws ModelFileError naming `source` and the key.
NodeModel node_model_from_json(const std::string& text, const std::string& source = "<string>");

/// save_model() and load_model() for a NodeModel.
void save_node_model(const NodeModel& model, const std::string& path);
NodeModel load_node_model(const std::string& path);

}  // namespace dem::surrogate
