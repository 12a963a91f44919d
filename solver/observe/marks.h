#pragma once
// Marks in camera frames: dark round blobs found with OpenCV at sub-pixel
// accuracy (darkness-weighted centroids), and their world positions on a
// known horizontal plane.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/core/sensor_data.h"

namespace hv::observe {

struct MarkOptions {
  double mark_diameter_m = 0.005;  ///< the paper's 5 mm marks
  double min_contrast_dn = 40.0;   ///< darker than the surrounding surface by at least this
  /// The blob's darkest pixel at least this much darker: black paint, not a
  /// shaded side (over the 40 random scenes, sides that passed the area and
  /// shape tests peaked at 49 to 73 DN; marks at 148 or more).
  double min_peak_contrast_dn = 80.0;
  /// Blob area over the expected at the camera's distance: from this (a mark
  /// partly hidden by a higher edge has its centroid moved; whole marks gave
  /// 0.86 to 1.53, cut ones 0.46 and 0.60)...
  double min_area_ratio = 0.75;
  double max_area_ratio = 1.6;  ///< ... to this
  bool IsValid(std::string* why) const;
};

struct DetectedMark {
  Eigen::Vector2d pixel =
      Eigen::Vector2d::Zero();  ///< continuous coordinates (pixel centres at +0.5)
  double area_px = 0.0;
};

/// Every mark in the frame. `expected_depth_m` is the typical distance from
/// the camera to the tops (sets the expected mark size in pixels).
std::vector<DetectedMark> DetectMarks(const CameraFrame& frame, double expected_depth_m,
                                      const MarkOptions& options = {});

/// A pixel rectangle [x0, x1) x [y0, y1).
struct PixelRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

/// The marks inside the given rectangles only (each is searched with the
/// surroundings it needs; overlapping ones are merged): the cheap path for
/// tracking, where the marks' whereabouts are predicted.
std::vector<DetectedMark> DetectMarksIn(const CameraFrame& frame, double expected_depth_m,
                                        std::vector<PixelRect> regions,
                                        const MarkOptions& options = {});

/// Where the ray through `pixel` meets the horizontal plane z = `height_m`.
Eigen::Vector3d PixelOnPlane(const CameraFrame& frame, const Eigen::Vector2d& pixel,
                             double height_m);

}  // namespace hv::observe
