#pragma once
// The result of a device call: a value, or the reason there is none. A device
// failure (a timeout, an unreachable pose) is expected, never a crash.

#include "solver/core/result.h"

namespace hv::devices {

template <typename T>
using DeviceResult = hv::Result<T>;

}  // namespace hv::devices
