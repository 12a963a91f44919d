#include "solver/core/json_cursor.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace hv {
namespace {

const char* TypeName(const nlohmann::json& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::null:
      return "null";
    case nlohmann::json::value_t::object:
      return "an object";
    case nlohmann::json::value_t::array:
      return "an array";
    case nlohmann::json::value_t::string:
      return "a string";
    case nlohmann::json::value_t::boolean:
      return "a boolean";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
      return "an integer";
    case nlohmann::json::value_t::number_float:
      return "a number";
    default:
      return "an unsupported value";
  }
}

std::string FormatNumber(double x) {
  std::ostringstream os;
  os.precision(12);
  os << x;
  return os.str();
}

}  // namespace

std::string JsonPointerToken(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

namespace {

// Builds the document while keeping the JSON pointer of the value being read,
// so that syntax errors, numbers out of the double range and duplicate keys
// are reported at their path rather than only at a byte offset.
class PathTrackingBuilder final : public nlohmann::json_sax<nlohmann::json> {
 public:
  using json = nlohmann::json;

  explicit PathTrackingBuilder(const std::string& text) : text_(text) {}

  json& root() { return root_; }
  const std::string& error_path() const { return error_path_; }
  const std::string& error_rule() const { return error_rule_; }

  bool null() override { return Add(json(nullptr)); }
  bool boolean(bool v) override { return Add(json(v)); }
  bool number_integer(number_integer_t v) override { return Add(json(v)); }
  bool number_unsigned(number_unsigned_t v) override { return Add(json(v)); }
  bool number_float(number_float_t v, const string_t&) override { return Add(json(v)); }
  bool string(string_t& v) override { return Add(json(v)); }
  bool binary(binary_t&) override { return Fail(CurrentPath(), "binary values are not JSON"); }
  bool start_object(std::size_t) override { return Open(json::object()); }
  bool end_object() override { return Close(); }
  bool start_array(std::size_t) override { return Open(json::array()); }
  bool end_array() override { return Close(); }
  bool key(string_t& k) override {
    if (stack_.back()->contains(k)) {
      return Fail(ContainerPath() + "/" + JsonPointerToken(k), "duplicate key \"" + k + "\"");
    }
    key_ = k;
    return true;
  }
  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& ex) override {
    if (ex.id == 406) {  // a number that does not fit a double (1e999)
      return Fail(CurrentPath(), "must be a finite number, got " + last_token);
    }
    std::size_t line = 1, column = 1;
    const std::size_t end = std::min(position == 0 ? 0 : position - 1, text_.size());
    for (std::size_t i = 0; i < end; ++i) {
      if (text_[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = ex.what();
    // Drop nlohmann's "[json.exception.parse_error.101] parse error at line 2, column 7: ".
    const auto colon = what.find(": ");
    const std::string reason = colon == std::string::npos ? what : what.substr(colon + 2);
    return Fail("", "not valid JSON (line " + std::to_string(line) + ", column " +
                        std::to_string(column) + "): " + reason);
  }

 private:
  json* Insert(json&& v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    json& parent = *stack_.back();
    if (parent.is_array()) {
      parent.push_back(std::move(v));
      return &parent.back();
    }
    json& slot = parent[key_];
    slot = std::move(v);
    return &slot;
  }
  bool Add(json&& v) {
    Insert(std::move(v));
    return true;
  }
  bool Open(json&& container) {
    const std::string token = stack_.empty() ? "" : "/" + ChildToken();
    stack_.push_back(Insert(std::move(container)));
    tokens_.push_back(token);
    return true;
  }
  bool Close() {
    stack_.pop_back();
    tokens_.pop_back();
    return true;
  }
  std::string ChildToken() const {
    const json& parent = *stack_.back();
    return parent.is_array() ? std::to_string(parent.size()) : JsonPointerToken(key_);
  }
  std::string ContainerPath() const {
    std::string p;
    for (const auto& t : tokens_) p += t;
    return p;
  }
  std::string CurrentPath() const {
    return stack_.empty() ? "" : ContainerPath() + "/" + ChildToken();
  }
  bool Fail(std::string path, std::string rule) {
    error_path_ = std::move(path);
    error_rule_ = std::move(rule);
    return false;
  }

  const std::string& text_;
  json root_;
  std::vector<json*> stack_;
  std::vector<std::string> tokens_;
  std::string key_;
  std::string error_path_, error_rule_;
};

}  // namespace

nlohmann::json ParseJsonText(const std::string& text, const std::string& source) {
  PathTrackingBuilder builder(text);
  const bool ok = nlohmann::json::sax_parse(text, &builder, nlohmann::json::input_format_t::json,
                                            /*strict=*/true, /*ignore_comments=*/false);
  if (!ok) {
    if (builder.error_rule().empty()) throw FormatError(source, "", "not valid JSON");
    throw FormatError(source, builder.error_path(), builder.error_rule());
  }
  return std::move(builder.root());
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw FormatError(path, "",
                      std::string("cannot open file for reading: ") + std::strerror(errno));
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw FormatError(path, "", "read error");
  return os.str();
}

JsonCursor::JsonCursor(const nlohmann::json& value, std::string source, std::string path)
    : value_(&value), source_(std::move(source)), path_(std::move(path)) {}

void JsonCursor::Fail(const std::string& rule) const { throw FormatError(source_, path_, rule); }

std::string JsonCursor::Describe() const {
  const auto& v = *value_;
  if (v.is_string()) return v.dump();
  if (v.is_number_float()) return FormatNumber(v.get<double>());
  if (v.is_number() || v.is_boolean() || v.is_null()) return v.dump();
  return TypeName(v);
}

void JsonCursor::ExpectObject() const {
  if (!value_->is_object()) Fail(std::string("must be an object, got ") + TypeName(*value_));
}

bool JsonCursor::Has(const char* key) const {
  ExpectObject();
  auto it = value_->find(key);
  return it != value_->end() && !it->is_null();
}

JsonCursor JsonCursor::Member(const char* key) const {
  ExpectObject();
  auto it = value_->find(key);
  const std::string child_path = path_ + "/" + JsonPointerToken(key);
  if (it == value_->end()) throw FormatError(source_, child_path, "is required");
  if (it->is_null()) throw FormatError(source_, child_path, "is required (got null)");
  return JsonCursor(*it, source_, child_path);
}

std::optional<JsonCursor> JsonCursor::OptionalMember(const char* key) const {
  ExpectObject();
  auto it = value_->find(key);
  if (it == value_->end() || it->is_null()) return std::nullopt;
  return JsonCursor(*it, source_, path_ + "/" + JsonPointerToken(key));
}

void JsonCursor::CollectUnknownKeys(std::initializer_list<const char*> known,
                                    std::vector<std::string>* warnings) const {
  ExpectObject();
  if (warnings == nullptr) return;
  for (auto it = value_->begin(); it != value_->end(); ++it) {
    bool is_known = false;
    for (const char* k : known) is_known = is_known || it.key() == k;
    if (!is_known) {
      warnings->push_back(source_ + ": " + path_ + "/" + JsonPointerToken(it.key()) +
                          ": unknown field, ignored");
    }
  }
}

std::size_t JsonCursor::ArraySize(std::size_t min_size, std::size_t max_size) const {
  if (!value_->is_array()) Fail(std::string("must be an array, got ") + TypeName(*value_));
  const std::size_t n = value_->size();
  if (n < min_size || n > max_size) {
    if (min_size == max_size) {
      Fail("must have exactly " + std::to_string(min_size) + " elements, got " + std::to_string(n));
    }
    Fail("must have " + std::to_string(min_size) + " to " + std::to_string(max_size) +
         " elements, got " + std::to_string(n));
  }
  return n;
}

JsonCursor JsonCursor::Element(std::size_t index) const {
  if (!value_->is_array() || index >= value_->size()) {
    Fail("has no element " + std::to_string(index));
  }
  return JsonCursor((*value_)[index], source_, path_ + "/" + std::to_string(index));
}

double JsonCursor::Number() const {
  if (!value_->is_number()) Fail(std::string("must be a number, got ") + TypeName(*value_));
  const double x = value_->get<double>();
  if (!std::isfinite(x)) Fail("must be a finite number, got " + FormatNumber(x));
  return x;
}

double JsonCursor::NumberAtLeast(double lower, bool inclusive) const {
  const double x = Number();
  if (inclusive ? !(x >= lower) : !(x > lower)) {
    Fail(std::string("must be ") + (inclusive ? ">= " : "> ") + FormatNumber(lower) + ", got " +
         FormatNumber(x));
  }
  return x;
}

double JsonCursor::NumberInRange(double lower, double upper) const {
  const double x = Number();
  if (!(x >= lower && x <= upper)) {
    Fail("must be in [" + FormatNumber(lower) + ", " + FormatNumber(upper) + "], got " +
         FormatNumber(x));
  }
  return x;
}

std::int64_t JsonCursor::Integer() const {
  if (value_->is_number_integer() || value_->is_number_unsigned()) {
    if (value_->is_number_unsigned() &&
        value_->get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX)) {
      Fail("must be an integer that fits in 64 bits, got " + value_->dump());
    }
    return value_->get<std::int64_t>();
  }
  Fail(std::string("must be an integer, got ") + TypeName(*value_) +
       (value_->is_number_float() ? " " + FormatNumber(value_->get<double>()) : ""));
}

std::int64_t JsonCursor::IntegerInRange(std::int64_t lower, std::int64_t upper) const {
  const std::int64_t x = Integer();
  if (x < lower || x > upper) {
    Fail("must be an integer in [" + std::to_string(lower) + ", " + std::to_string(upper) +
         "], got " + std::to_string(x));
  }
  return x;
}

bool JsonCursor::Boolean() const {
  if (!value_->is_boolean()) Fail(std::string("must be true or false, got ") + TypeName(*value_));
  return value_->get<bool>();
}

std::string JsonCursor::String() const {
  if (!value_->is_string()) Fail(std::string("must be a string, got ") + TypeName(*value_));
  return value_->get<std::string>();
}

Eigen::Vector2d JsonCursor::Vector2() const {
  ArraySize(2, 2);
  return {Element(0).Number(), Element(1).Number()};
}

Eigen::Vector3d JsonCursor::Vector3() const {
  ArraySize(3, 3);
  return {Element(0).Number(), Element(1).Number(), Element(2).Number()};
}

}  // namespace hv
