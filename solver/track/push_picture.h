#pragma once
// A picture of one push for people: the last camera frame, each tracked
// mark's path through the frames (green), where it was before (blue circle)
// and after (red cross), the fitted motion of each body drawn as its
// centroid's displacement (yellow arrow), and the finger's push (white arrow).

#include <string>
#include <vector>

#include "solver/core/sensor_data.h"
#include "solver/track/mark_tracker.h"

namespace hv::track {

struct PushPictureBody {
  const Body* body = nullptr;
  const BodyTrack* track = nullptr;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< world, before the push
  std::optional<model::Motion2> fitted;                ///< world motion over the push
};

/// @throws std::runtime_error when the file cannot be written.
void WritePushPicture(const std::vector<CameraFrame>& frames,
                      const std::vector<PushPictureBody>& bodies,
                      const Eigen::Vector3d& finger_start, const Eigen::Vector2d& direction,
                      const std::string& caption, const std::string& png_path);

}  // namespace hv::track
