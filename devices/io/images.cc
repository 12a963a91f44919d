#include "devices/io/images.h"

#include <cmath>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace hv::devices {
namespace {

cv::Mat ToTenthsOfMm(const RangeImage& image) {
  const auto& k = image.intrinsics;
  cv::Mat m(k.height, k.width, CV_16UC1);
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      const double tenths = std::round(image.At(u, v) / EmulatedRangeSensor::kDepthQuantumM);
      m.at<uint16_t>(v, u) = static_cast<uint16_t>(std::clamp(tenths, 0.0, 65535.0));
    }
  }
  return m;
}

void Write(const std::string& path, const cv::Mat& m) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, m);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(path + ": cannot write image: " + e.what());
  }
  if (!ok) throw std::runtime_error(path + ": cannot write image");
}

}  // namespace

void WriteRangePng(const RangeImage& image, const std::string& path) {
  Write(path, ToTenthsOfMm(image));
}

void WriteRangePreview(const RangeImage& image, const std::string& path) {
  const cv::Mat tenths = ToTenthsOfMm(image);
  double lo = 0, hi = 0;
  cv::minMaxLoc(tenths, &lo, &hi, nullptr, nullptr, tenths > 0);
  cv::Mat scaled;
  // Near (small depth) maps to 255, so it is warm in the TURBO map.
  const double span = std::max(1.0, hi - lo);
  tenths.convertTo(scaled, CV_8UC1, -255.0 / span, 255.0 * hi / span);
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), tenths == 0);
  Write(path, colour);
}

void ReadRangePng(const std::string& path, RangeImage* image) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw std::runtime_error(path + ": cannot read image");
  if (m.type() != CV_16UC1)
    throw std::runtime_error(path + ": not a 16-bit single-channel range image");
  image->intrinsics.width = m.cols;
  image->intrinsics.height = m.rows;
  image->depth_m.resize(static_cast<std::size_t>(m.rows) * m.cols);
  for (int v = 0; v < m.rows; ++v) {
    for (int u = 0; u < m.cols; ++u) {
      image->depth_m[static_cast<std::size_t>(v) * m.cols + u] =
          static_cast<float>(m.at<uint16_t>(v, u) * EmulatedRangeSensor::kDepthQuantumM);
    }
  }
}

void WriteCameraPng(const CameraFrame& frame, const std::string& path) {
  const cv::Mat m(frame.intrinsics.height, frame.intrinsics.width, CV_8UC1,
                  const_cast<std::uint8_t*>(frame.grey.data()));
  Write(path, m);
}

void ReadCameraPng(const std::string& path, CameraFrame* frame) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (m.empty()) throw std::runtime_error(path + ": cannot read image");
  frame->intrinsics.width = m.cols;
  frame->intrinsics.height = m.rows;
  frame->grey.assign(m.data, m.data + static_cast<std::size_t>(m.rows) * m.cols);
}

}  // namespace hv::devices
