#pragma once
// The result of a device call: a value, or the reason there is none. A device
// failure (a timeout, an unreachable pose) is expected, never a crash.

#include <optional>
#include <string>
#include <utility>

namespace hv::devices {

template <typename T>
struct DeviceResult {
  std::optional<T> value;
  std::string error;  ///< why there is no value
  bool ok() const { return value.has_value(); }
  static DeviceResult Fail(std::string why) { return {std::nullopt, std::move(why)}; }
};

}  // namespace hv::devices
