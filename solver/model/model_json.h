#pragma once
// Reading, validating and writing hv-model/1 documents.

#include <string>
#include <vector>

#include "solver/model/model.h"

namespace hv::model {

/// Parses and validates. Fields the reader does not know are ignored, as the
/// spec asks of consumers, and reported in `warnings` when given.
/// @throws FormatError naming the source, the JSON path and the broken rule.
Model ParseModel(const std::string& text, const std::string& source,
                 std::vector<std::string>* warnings = nullptr);
Model LoadModelFile(const std::string& path, std::vector<std::string>* warnings = nullptr);

/// Checks every rule of the spec on a model built in code or read from JSON.
/// @throws FormatError with paths /nodes/i and /arcs/j.
void ValidateModel(const Model& model, const std::string& source);

/// Keys in spec order; `indent` < 0 gives one line (for `model watch`).
std::string ModelToJsonText(const Model& model, int indent = 2);

}  // namespace hv::model
