#pragma once
// The result of work that can fail for expected reasons (a device timeout,
// an empty view, no convergence): a value, or the reason there is none.
// Never an exception, never a silent default.

#include <optional>
#include <string>
#include <utility>

namespace hv {

template <typename T>
struct Result {
  std::optional<T> value;
  std::string error;  ///< why there is no value
  bool ok() const { return value.has_value(); }
  static Result Fail(std::string why) { return {std::nullopt, std::move(why)}; }
  static Result Ok(T v) { return {std::move(v), ""}; }
};

}  // namespace hv
