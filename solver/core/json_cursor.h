#pragma once
// Reading JSON documents with the JSON pointer of every value at hand, so that
// each rule a document breaks is reported as a FormatError naming the source,
// the path and the rule. Shared by every format the project reads.

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "solver/core/format_error.h"

namespace hv {

/// Parses `text` as JSON. @throws FormatError (path "") with line and column
/// when it is not JSON.
nlohmann::json ParseJsonText(const std::string& text, const std::string& source);

/// Reads a whole file. @throws FormatError when it cannot be read.
std::string ReadTextFile(const std::string& path);

/// A read-only view of one value in a document plus its JSON pointer.
/// Every accessor either returns a value that satisfies its rule or throws
/// FormatError; nothing is defaulted silently.
class JsonCursor {
 public:
  JsonCursor(const nlohmann::json& value, std::string source, std::string path = "");

  const nlohmann::json& value() const { return *value_; }
  const std::string& path() const { return path_; }
  const std::string& source() const { return source_; }

  [[noreturn]] void Fail(const std::string& rule) const;

  // Objects.
  void ExpectObject() const;
  bool Has(const char* key) const;                                  ///< present and not null
  JsonCursor Member(const char* key) const;                         ///< required member
  std::optional<JsonCursor> OptionalMember(const char* key) const;  ///< absent or null: nullopt
  /// Members not in `known` are reported as warnings (a typo should not pass unseen).
  void CollectUnknownKeys(std::initializer_list<const char*> known,
                          std::vector<std::string>* warnings) const;

  // Arrays.
  std::size_t ArraySize(std::size_t min_size, std::size_t max_size) const;
  JsonCursor Element(std::size_t index) const;

  // Scalars.
  double Number() const;  ///< a finite number
  double NumberAtLeast(double lower, bool inclusive) const;
  double NumberInRange(double lower, double upper) const;  ///< inclusive
  std::int64_t Integer() const;
  std::int64_t IntegerInRange(std::int64_t lower, std::int64_t upper) const;
  bool Boolean() const;
  std::string String() const;

  // Small fixed-size vectors written as arrays of finite numbers.
  Eigen::Vector2d Vector2() const;
  Eigen::Vector3d Vector3() const;

  /// A short rendering of the value for messages (`"shelf"`, `-1`, `an object`).
  std::string Describe() const;

 private:
  const nlohmann::json* value_;
  std::string source_;
  std::string path_;
};

/// The JSON pointer token for `key` (RFC 6901 escaping of '~' and '/').
std::string JsonPointerToken(const std::string& key);

}  // namespace hv
