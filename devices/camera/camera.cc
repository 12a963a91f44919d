#include "devices/camera/camera.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <opencv2/imgproc.hpp>

#include "devices/physics/tabletop_physics.h"
#include "devices/scene/markers.h"

namespace hv::devices {
namespace {

// Anti-aliasing by supersampling: polygons are filled on a grid 4 times finer
// (vertices at 1/16 of a fine pixel), then averaged down, so every pixel's
// grey is its true area coverage. (OpenCV's LINE_AA fill dilates shapes by
// about half a pixel, which would make a 5 mm mark look 6 mm across.)
constexpr int kSupersample = 4;
constexpr int kShift = 4;
constexpr double kSubPixel = 1 << kShift;
constexpr int kBackgroundDn = 30, kTableDn = 120, kMarkDn = 20, kFingerDn = 60;

// Objects have their own paint: a light grey from the object's place in the
// scene, so that neighbours of equal height still differ; sides are darker.
int TopDn(std::size_t i) { return 170 + static_cast<int>((i * 37) % 60); }
int SideDn(std::size_t i) { return TopDn(i) - 45; }

// Continuous image coordinates (pixel centres at u + 0.5) to OpenCV's fixed
// point on the fine grid, whose pixel centres are at integers.
cv::Point ToFixed(const Eigen::Vector2d& px) {
  return {static_cast<int>(std::lround((px.x() * kSupersample - 0.5) * kSubPixel)),
          static_cast<int>(std::lround((px.y() * kSupersample - 0.5) * kSubPixel))};
}

// Whether mark k of solid i is covered by the occlusion fault: a fixed
// choice per seed, so the same marks stay hidden through a push.
bool Occluded(std::int64_t seed, std::size_t solid, std::size_t mark, double fraction) {
  if (fraction <= 0) return false;
  std::seed_seq seq{static_cast<std::uint64_t>(seed), static_cast<std::uint64_t>(solid),
                    static_cast<std::uint64_t>(mark)};
  std::mt19937_64 rng(seq);
  return std::uniform_real_distribution<double>(0, 1)(rng) < fraction;
}

// How far a Gaussian blur of `sigma` pixels reaches: half of the kernel
// OpenCV sizes for a float image when given only sigma.
int BlurReachPx(double sigma) { return (cvRound(sigma * 4 * 2 + 1) | 1) / 2; }

}  // namespace

Eigen::Isometry3d EmulatedCamera::DefaultPose() { return LookAt({0, 0, 1.0}, {0, 0, 0}); }

EmulatedCamera::EmulatedCamera(WorldProvider world, const scene::CameraSettings& settings,
                               std::int64_t seed, Eigen::Isometry3d world_T_camera)
    : world_(std::move(world)), settings_(settings), world_T_camera_(world_T_camera), seed_(seed) {
  const double vfov =
      2 * std::atan(std::tan(kHorizontalFovRad / 2) * settings.height / settings.width);
  intrinsics_ =
      PinholeIntrinsics::FromFieldOfView(settings.width, settings.height, kHorizontalFovRad, vfov);
}

DeviceResult<CameraFrame> EmulatedCamera::Capture(double t_s) {
  if (faults_.time_out) {
    ++frames_;
    return DeviceResult<CameraFrame>::Fail("camera: no frame within the timeout");
  }
  return {Render(world_(), finger_ ? finger_() : std::nullopt, t_s), ""};
}

struct EmulatedCamera::StaticLayer {
  Eigen::Vector2d floor_size;
  cv::Mat fine;     // background and table, supersampled
  cv::Mat coarse;   // the same averaged down
  cv::Mat blurred;  // the same blurred, CV_32F (made on the first frame)
};

CameraFrame EmulatedCamera::Render(const world::Snapshot& world,
                                   const std::optional<Eigen::Vector3d>& finger, double t_s) {
  const std::uint64_t frame = frames_++;
  CameraFrame out;
  out.intrinsics = intrinsics_;
  out.world_T_camera = world_T_camera_;
  out.t_s = t_s;
  const int w = intrinsics_.width, h = intrinsics_.height;
  auto project = [&](const Eigen::Vector3d& p) { return out.Project(p); };
  auto fixed = [&](const std::vector<Eigen::Vector3d>& poly) {
    std::vector<cv::Point> pts;
    for (const auto& p : poly) pts.push_back(ToFixed(project(p)));
    return pts;
  };

  // The table, once.
  if (!static_ || static_->floor_size != world.floor_size) {
    static_ = std::make_shared<StaticLayer>();
    static_->floor_size = world.floor_size;
    static_->fine = cv::Mat(h * kSupersample, w * kSupersample, CV_8UC1, cv::Scalar(kBackgroundDn));
    const double fx = world.floor_size.x() / 2, fy = world.floor_size.y() / 2;
    cv::fillConvexPoly(static_->fine,
                       fixed({{fx, fy, 0}, {-fx, fy, 0}, {-fx, -fy, 0}, {fx, -fy, 0}}),
                       cv::Scalar(kTableDn), cv::LINE_8, kShift);
    cv::resize(static_->fine, static_->coarse, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  }

  // What moves, as fixed-point polygons in painter's order (objects from the
  // lowest top up, so that what is higher covers what is lower; the finger last).
  struct Paint {
    std::vector<cv::Point> pts;
    int dn;
  };
  std::vector<Paint> paints;
  std::vector<cv::Rect> boxes;  // coarse pixels each object (or the finger) may touch
  auto box_of = [&](const std::vector<cv::Point>& pts) {
    cv::Rect r = cv::boundingRect(pts);  // fixed point, fine grid
    const int unit = kSupersample * static_cast<int>(kSubPixel);
    const int x0 = static_cast<int>(std::floor(static_cast<double>(r.x) / unit)) - 1;
    const int y0 = static_cast<int>(std::floor(static_cast<double>(r.y) / unit)) - 1;
    const int x1 = static_cast<int>(std::ceil(static_cast<double>(r.x + r.width) / unit)) + 2;
    const int y1 = static_cast<int>(std::ceil(static_cast<double>(r.y + r.height) / unit)) + 2;
    return cv::Rect(cv::Point(x0, y0), cv::Point(x1, y1)) & cv::Rect(0, 0, w, h);
  };
  std::vector<std::size_t> order(world.solids.size());
  std::iota(order.begin(), order.end(), 0);
  auto top_of = [&](std::size_t i) {
    return world.solids[i].world_T_body.translation().z() + world.solids[i].shape.Height();
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return top_of(a) < top_of(b); });
  for (std::size_t i : order) {
    const world::Solid& s = world.solids[i];
    const Polygon2 outline = s.shape.FootprintAt({0, 0}, 0).Outline(72);
    const double height = s.shape.Height();
    // Sides: the hull of the base and top outlines as the camera sees them.
    std::vector<cv::Point> hull_in, hull;
    for (double z : {0.0, height}) {
      for (const auto& q : outline)
        hull_in.push_back(ToFixed(project(s.world_T_body * Eigen::Vector3d(q.x(), q.y(), z))));
    }
    cv::convexHull(hull_in, hull);
    paints.push_back({hull, SideDn(i)});
    boxes.push_back(box_of(hull));
    std::vector<Eigen::Vector3d> top;
    for (const auto& q : outline)
      top.push_back(s.world_T_body * Eigen::Vector3d(q.x(), q.y(), height));
    paints.push_back({fixed(top), TopDn(i)});
    for (std::size_t k = 0; k < s.top_marks.size(); ++k) {
      if (Occluded(seed_, i, k, faults_.occluded_mark_fraction)) continue;
      // A 5 mm disk on the top, drawn as its perspective image.
      std::vector<Eigen::Vector3d> disk;
      for (int a = 0; a < 24; ++a) {
        const double ang = 2 * M_PI * a / 24;
        const Eigen::Vector2d q =
            s.top_marks[k] +
            0.5 * scene::kMarkDiameterM * Eigen::Vector2d(std::cos(ang), std::sin(ang));
        disk.push_back(s.world_T_body * Eigen::Vector3d(q.x(), q.y(), height));
      }
      paints.push_back({fixed(disk), kMarkDn});
    }
  }
  if (finger) {
    // Seen from above, the finger covers its own disk.
    std::vector<Eigen::Vector3d> disk;
    for (int a = 0; a < 24; ++a) {
      const double ang = 2 * M_PI * a / 24;
      disk.push_back(*finger + physics::TabletopPhysics::kFingerRadiusM *
                                   Eigen::Vector3d(std::cos(ang), std::sin(ang), 0));
    }
    paints.push_back({fixed(disk), kFingerDn});
    boxes.push_back(box_of(paints.back().pts));
  }
  // Overlapping boxes become one, so that each region is drawn whole.
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t i = 0; i < boxes.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < boxes.size() && !merged; ++j) {
        if ((boxes[i] & boxes[j]).area() > 0) {
          boxes[i] = boxes[i] | boxes[j];
          boxes.erase(boxes.begin() + j);
          merged = true;
        }
      }
    }
  }
  // Each region: the table's fine pixels, everything drawn over them, and
  // averaged down into place (whole 4 x 4 blocks: the same as the full image).
  cv::Mat coarse = static_->coarse.clone();
  const int unit = kSupersample * static_cast<int>(kSubPixel);
  for (const cv::Rect& r : boxes) {
    if (r.area() <= 0) continue;
    const cv::Rect fr(r.x * kSupersample, r.y * kSupersample, r.width * kSupersample,
                      r.height * kSupersample);
    cv::Mat fine = static_->fine(fr).clone();
    const cv::Point offset(r.x * unit, r.y * unit);
    for (const Paint& p : paints) {
      std::vector<cv::Point> pts = p.pts;
      for (auto& q : pts) q -= offset;
      cv::fillConvexPoly(fine, pts, cv::Scalar(p.dn), cv::LINE_8, kShift);
    }
    cv::Mat down;
    cv::resize(fine, down, r.size(), 0, 0, cv::INTER_AREA);
    down.copyTo(coarse(r));
  }

  // Blur and noise. The blurred table is kept; only the regions drawn this
  // frame, grown by the blur kernel's reach, are blurred again (from a patch
  // grown by twice the reach, so that every pixel kept saw the neighbours it
  // has in the whole frame: the same values as blurring the whole frame).
  const int w_h = w * h;
  if (static_->blurred.empty()) {
    static_->coarse.convertTo(static_->blurred, CV_32F);
    if (settings_.blur_px > 0)
      cv::GaussianBlur(static_->blurred, static_->blurred, cv::Size(0, 0), settings_.blur_px);
  }
  const int reach = settings_.blur_px > 0 ? BlurReachPx(settings_.blur_px) : 0;
  const float* noise = nullptr;
  if (settings_.noise_dn > 0) {
    // Drawing a normal deviate for every pixel of every frame was 70% of the
    // camera's time (12 ms of a 1280 x 960 frame). The deviates are drawn
    // once, for two frames; each frame takes the run of w x h of them that
    // starts at its own random offset, so a pixel's noise differs from frame
    // to frame and from its neighbours', as a sensor's does.
    const std::size_t n = static_cast<std::size_t>(w_h);
    if (noise_table_.size() != 2 * n) {
      cv::Mat table(1, static_cast<int>(2 * n), CV_32F);
      cv::theRNG().state = static_cast<std::uint64_t>(seed_) * 0x9e3779b97f4a7c15ULL + 1;
      cv::randn(table, 0.0, settings_.noise_dn);
      noise_table_.assign(table.ptr<float>(), table.ptr<float>() + 2 * n);
    }
    cv::RNG pick(static_cast<std::uint64_t>(seed_) * 0xbf58476d1ce4e5b9ULL + frame + 1);
    noise = noise_table_.data() + static_cast<std::size_t>(pick.uniform(0, w_h));
  }
  out.grey.resize(static_cast<std::size_t>(w_h));
  const cv::Mat grey(h, w, CV_8UC1, out.grey.data());
  const cv::Mat noise_img = noise ? cv::Mat(h, w, CV_32F, const_cast<float*>(noise)) : cv::Mat();
  // Grey plus noise, rounded and saturated to 8 bits, for the pixels of `r`.
  auto put = [&](const cv::Mat& blurred, const cv::Rect& r) {
    cv::Mat dst = grey(r);
    if (noise) {
      cv::Mat sum;
      cv::add(blurred, noise_img(r), sum);
      sum.convertTo(dst, CV_8U);
    } else {
      blurred.convertTo(dst, CV_8U);
    }
  };
  put(static_->blurred, cv::Rect(0, 0, w, h));
  const cv::Rect frame_rect(0, 0, w, h);
  for (const cv::Rect& r : boxes) {
    if (r.area() <= 0) continue;
    const cv::Rect kept =
        cv::Rect(r.x - reach, r.y - reach, r.width + 2 * reach, r.height + 2 * reach) & frame_rect;
    const cv::Rect patch =
        cv::Rect(kept.x - reach, kept.y - reach, kept.width + 2 * reach, kept.height + 2 * reach) &
        frame_rect;
    cv::Mat f;
    coarse(patch).convertTo(f, CV_32F);
    // Isolated: at the frame's edge the patch reflects as the whole frame does;
    // elsewhere its border lies beyond `kept` and is dropped.
    if (reach > 0)
      cv::GaussianBlur(f, f, cv::Size(0, 0), settings_.blur_px, 0,
                       cv::BORDER_REFLECT_101 | cv::BORDER_ISOLATED);
    put(f(cv::Rect(kept.x - patch.x, kept.y - patch.y, kept.width, kept.height)), kept);
  }
  return out;
}

}  // namespace hv::devices
