#include "solver/track/push_picture.h"

#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace hv::track {
namespace {

cv::Point2d Px(const CameraFrame& f, const Eigen::Vector2d& xy, double z) {
  const Eigen::Vector2d p = f.Project(Eigen::Vector3d(xy.x(), xy.y(), z));
  return {p.x(), p.y()};
}

}  // namespace

void WritePushPicture(const std::vector<CameraFrame>& frames,
                      const std::vector<PushPictureBody>& bodies,
                      const Eigen::Vector3d& finger_start, const Eigen::Vector2d& direction,
                      const std::string& caption, const std::string& path) {
  if (frames.empty()) throw std::runtime_error(path + ": no frame to draw on");
  const CameraFrame& last = frames.back();
  const cv::Mat grey(last.intrinsics.height, last.intrinsics.width, CV_8UC1,
                     const_cast<std::uint8_t*>(last.grey.data()));
  cv::Mat img;
  cv::cvtColor(grey, img, cv::COLOR_GRAY2BGR);
  const cv::Scalar green(60, 200, 60), blue(230, 120, 40), red(40, 40, 230), yellow(0, 220, 240),
      white(255, 255, 255);
  for (const auto& b : bodies) {
    if (!b.body || !b.track) continue;
    const double z = b.body->top_height_m;
    for (std::size_t i = 0; i < b.track->first.size(); ++i) {
      if (!b.track->first[i]) continue;
      const Eigen::Vector2d p0 = *b.track->first[i];
      for (std::size_t f = 1; f < b.track->path.size() && f < frames.size(); ++f) {
        cv::line(img, Px(last, motion::Apply(b.track->path[f - 1], p0), z),
                 Px(last, motion::Apply(b.track->path[f], p0), z), green, 1, cv::LINE_AA);
      }
      cv::circle(img, Px(last, p0, z), 7, blue, 1, cv::LINE_AA);
      if (i < b.track->last.size() && b.track->last[i]) {
        const cv::Point2d q = Px(last, *b.track->last[i], z);
        cv::line(img, q + cv::Point2d(-5, -5), q + cv::Point2d(5, 5), red, 1, cv::LINE_AA);
        cv::line(img, q + cv::Point2d(-5, 5), q + cv::Point2d(5, -5), red, 1, cv::LINE_AA);
      }
    }
    if (b.fitted) {
      cv::arrowedLine(img, Px(last, b.centroid, z),
                      Px(last, motion::Apply(*b.fitted, b.centroid), z), yellow, 2, cv::LINE_AA, 0,
                      0.2);
      cv::putText(img, b.body->id, Px(last, b.centroid, z) + cv::Point2d(8, -8),
                  cv::FONT_HERSHEY_SIMPLEX, 0.6, yellow, 1, cv::LINE_AA);
    }
  }
  const Eigen::Vector2d a = finger_start.head<2>(), e = a + 0.03 * direction.normalized();
  cv::arrowedLine(img, Px(last, a, finger_start.z()), Px(last, e, finger_start.z()), white, 2,
                  cv::LINE_AA, 0, 0.25);
  cv::putText(img, caption, {12, 28}, cv::FONT_HERSHEY_SIMPLEX, 0.7, white, 2, cv::LINE_AA);
  if (!cv::imwrite(path, img)) throw std::runtime_error(path + ": cannot write image");
}

}  // namespace hv::track
