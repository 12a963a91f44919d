#pragma once
// The one error type for invalid input files and documents (scene, model,
// config, requests): it names the source, the JSON pointer of the offending
// value and the rule it breaks, as `scene.json: /objects/2/on: "shelf" names no object`.

#include <stdexcept>
#include <string>

namespace hv {

class FormatError : public std::runtime_error {
 public:
  /// @param source file name (as the user gave it) or a label such as "request".
  /// @param json_path JSON pointer (RFC 6901) of the offending value; "" for the document.
  /// @param rule what is wrong, in words a person can act on.
  FormatError(std::string source, std::string json_path, std::string rule);

  const std::string& source() const { return source_; }
  const std::string& json_path() const { return json_path_; }
  const std::string& rule() const { return rule_; }

 private:
  std::string source_;
  std::string json_path_;
  std::string rule_;
};

}  // namespace hv
