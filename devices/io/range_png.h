#pragma once
// Range images on disk: 16-bit PNG in tenths of a millimetre (0 = no return),
// as hvemu writes them, and a colour preview for people.

#include <string>

#include "devices/range_sensor/range_sensor.h"

namespace hv::devices {

/// @throws std::runtime_error when the file cannot be written.
void WriteRangePng(const RangeImage& image, const std::string& path);
/// Near is warm, far is cool; pixels with no return are black.
void WriteRangePreview(const RangeImage& image, const std::string& path);
/// Reads the depth of a 16-bit range PNG into `image->depth_m` (intrinsics
/// and pose are not in the file). @throws std::runtime_error.
void ReadRangePng(const std::string& path, RangeImage* image);

}  // namespace hv::devices
