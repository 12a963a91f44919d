#include "solver/observe/marks.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace hv::observe {

bool MarkOptions::IsValid(std::string* why) const {
  auto bad = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(mark_diameter_m > 0)) return bad("mark_diameter_m must be > 0");
  if (!(min_contrast_dn > 0 && min_contrast_dn < 255))
    return bad("min_contrast_dn must be in (0, 255)");
  if (!(min_peak_contrast_dn >= min_contrast_dn && min_peak_contrast_dn < 255))
    return bad("min_peak_contrast_dn must be in [min_contrast_dn, 255)");
  if (!(min_area_ratio > 0 && min_area_ratio < 1 && max_area_ratio > 1))
    return bad("min_area_ratio must be in (0, 1) and max_area_ratio > 1");
  return true;
}

namespace {

// Marks in `img` (a view into the frame whose top-left pixel is `origin`).
void DetectInto(const cv::Mat& img, const cv::Point& origin, const CameraFrame& f, double depth_m,
                const MarkOptions& o, std::vector<DetectedMark>* found) {
  std::vector<DetectedMark>& out = *found;
  const int w = img.cols, h = img.rows;
  const double radius_px = 0.5 * o.mark_diameter_m * f.intrinsics.fx / depth_m;
  const double expected_area = M_PI * radius_px * radius_px;
  // Surroundings: a median over a window a few marks wide removes the marks
  // themselves, so "darker than the surface around it" is a local test.
  const int window = 2 * static_cast<int>(std::ceil(3 * radius_px)) + 1;
  cv::Mat background;
  cv::medianBlur(img, background, std::max(3, std::min(window, 255) | 1));
  cv::Mat contrast;
  cv::subtract(background, img, contrast, cv::noArray(), CV_16S);
  cv::Mat mask = contrast > o.min_contrast_dn;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  for (int c = 1; c < n; ++c) {
    const double area = stats.at<int>(c, cv::CC_STAT_AREA);
    if (area < o.min_area_ratio * expected_area || area > o.max_area_ratio * expected_area)
      continue;
    const int bw = stats.at<int>(c, cv::CC_STAT_WIDTH), bh = stats.at<int>(c, cv::CC_STAT_HEIGHT);
    if (bw > 2 * bh || bh > 2 * bw) continue;  // round, not a stripe
    // Darkness-weighted centroid over the blob and a one-pixel rim, for the
    // anti-aliased edge.
    const int x0 = std::max(0, stats.at<int>(c, cv::CC_STAT_LEFT) - 2),
              y0 = std::max(0, stats.at<int>(c, cv::CC_STAT_TOP) - 2);
    const int x1 = std::min(w - 1, x0 + bw + 4), y1 = std::min(h - 1, y0 + bh + 4);
    double sw = 0, su = 0, sv = 0, peak = 0;
    for (int v = y0; v <= y1; ++v) {
      for (int u = x0; u <= x1; ++u) {
        const double d = contrast.at<short>(v, u);
        if (labels.at<int>(v, u) == c) peak = std::max(peak, d);
        if (d <= 0.25 * o.min_contrast_dn) continue;
        sw += d;
        su += d * (u + 0.5);
        sv += d * (v + 0.5);
      }
    }
    if (sw <= 0 || peak < o.min_peak_contrast_dn) continue;
    out.push_back({{su / sw + origin.x, sv / sw + origin.y}, area});
  }
}

bool Usable(const CameraFrame& f, double depth_m, const MarkOptions& o) {
  const int w = f.intrinsics.width, h = f.intrinsics.height;
  return w > 0 && h > 0 && f.grey.size() == static_cast<std::size_t>(w) * h && depth_m > 0 &&
         o.IsValid(nullptr);
}

}  // namespace

std::vector<DetectedMark> DetectMarks(const CameraFrame& f, double depth_m, const MarkOptions& o) {
  std::vector<DetectedMark> out;
  if (!Usable(f, depth_m, o)) return out;
  const cv::Mat img(f.intrinsics.height, f.intrinsics.width, CV_8UC1,
                    const_cast<std::uint8_t*>(f.grey.data()));
  DetectInto(img, {0, 0}, f, depth_m, o, &out);
  return out;
}

std::vector<DetectedMark> DetectMarksIn(const CameraFrame& f, double depth_m,
                                        std::vector<PixelRect> rs, const MarkOptions& o) {
  std::vector<DetectedMark> out;
  if (!Usable(f, depth_m, o)) return out;
  const int w = f.intrinsics.width, h = f.intrinsics.height;
  // Each region grows so that a mark centred in it is judged against the same
  // surroundings as in the whole frame: its blob and centroid rim reach r + 2
  // pixels from its centre, and each of those pixels' median window 3r more
  // (medianBlur replicates a view's border rather than read past it). The
  // median is three quarters of the tracker's time, so no wider.
  const double radius_px = 0.5 * o.mark_diameter_m * f.intrinsics.fx / depth_m;
  const int pad = static_cast<int>(std::ceil(4 * radius_px)) + 4;
  for (auto& r : rs) {
    r = {std::max(0, r.x0 - pad), std::max(0, r.y0 - pad), std::min(w, r.x1 + pad),
         std::min(h, r.y1 + pad)};
  }
  for (bool merged = true; merged;) {  // merge overlapping regions
    merged = false;
    for (std::size_t i = 0; i < rs.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < rs.size() && !merged; ++j) {
        const PixelRect &a = rs[i], &b = rs[j];
        if (a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1) {
          rs[i] = {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
                   std::max(a.y1, b.y1)};
          rs.erase(rs.begin() + j);
          merged = true;
        }
      }
    }
  }
  const cv::Mat img(h, w, CV_8UC1, const_cast<std::uint8_t*>(f.grey.data()));
  for (const auto& r : rs) {
    if (r.x1 - r.x0 < 3 || r.y1 - r.y0 < 3) continue;
    std::vector<DetectedMark> part;
    DetectInto(img(cv::Rect(r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0)), {r.x0, r.y0}, f, depth_m, o,
               &part);
    // A blob the region's edge cuts is judged in the region that holds it
    // whole (the padding makes sure one does), so drop it here.
    const double keep = radius_px + 2;
    for (const auto& m : part) {
      const bool inside =
          (r.x0 == 0 || m.pixel.x() - r.x0 >= keep) && (r.x1 == w || r.x1 - m.pixel.x() >= keep) &&
          (r.y0 == 0 || m.pixel.y() - r.y0 >= keep) && (r.y1 == h || r.y1 - m.pixel.y() >= keep);
      if (inside) out.push_back(m);
    }
  }
  return out;
}

Eigen::Vector3d PixelOnPlane(const CameraFrame& f, const Eigen::Vector2d& px, double height_m) {
  const Eigen::Vector3d ray_c((px.x() - f.intrinsics.cx) / f.intrinsics.fx,
                              (px.y() - f.intrinsics.cy) / f.intrinsics.fy, 1.0);
  const Eigen::Vector3d o = f.world_T_camera.translation();
  const Eigen::Vector3d d = f.world_T_camera.linear() * ray_c;
  const double t = (height_m - o.z()) / d.z();
  return o + t * d;
}

}  // namespace hv::observe
