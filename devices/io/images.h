#pragma once
// Sensor images on disk: range images as 16-bit PNG in tenths of a
// millimetre (0 = no return) with a colour preview for people, and camera
// frames as 8-bit grey PNG.

#include <string>

#include "devices/camera/camera.h"
#include "devices/range_sensor/range_sensor.h"

namespace hv::devices {

/// @throws std::runtime_error when the file cannot be written.
void WriteRangePng(const RangeImage& image, const std::string& path);
/// Near is warm, far is cool; pixels with no return are black.
void WriteRangePreview(const RangeImage& image, const std::string& path);
/// Reads the depth of a 16-bit range PNG into `image->depth_m` (intrinsics
/// and pose are not in the file). @throws std::runtime_error.
void ReadRangePng(const std::string& path, RangeImage* image);

/// @throws std::runtime_error.
void WriteCameraPng(const CameraFrame& frame, const std::string& path);
/// Reads an 8-bit grey PNG into `frame->grey` (and its size). @throws std::runtime_error.
void ReadCameraPng(const std::string& path, CameraFrame* frame);

}  // namespace hv::devices
