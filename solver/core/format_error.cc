#include "solver/core/format_error.h"

#include <utility>

namespace hv {
namespace {

std::string Compose(const std::string& source, const std::string& json_path,
                    const std::string& rule) {
  // The document itself has the empty pointer, which would vanish in a message.
  return source + ": " + (json_path.empty() ? std::string("(document)") : json_path) + ": " + rule;
}

}  // namespace

FormatError::FormatError(std::string source, std::string json_path, std::string rule)
    : std::runtime_error(Compose(source, json_path, rule)),
      source_(std::move(source)),
      json_path_(std::move(json_path)),
      rule_(std::move(rule)) {}

}  // namespace hv
