#include "devices/range_sensor/range_sensor.h"

#include <cmath>
#include <random>
#include <thread>

#include "solver/core/check.h"

namespace hv::devices {
namespace {

// A small, fast random stream per image row (SplitMix64 with Box-Muller):
// seeding a Mersenne twister for each of 242 rows cost more than the noise.
class PixelNoise {
 public:
  PixelNoise(std::uint64_t seed, std::uint64_t capture, std::uint64_t row)
      : state_(Mix(Mix(Mix(seed) ^ capture) ^ row)) {}
  double Uniform() { return (Next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform(), u2 = Uniform();  // u1 in (0, 1]
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2 * M_PI * u2);
  }

 private:
  static std::uint64_t Mix(std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::uint64_t Next() { return Mix(state_ += 0x9e3779b97f4a7c15ULL); }

  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace

EmulatedRangeSensor::EmulatedRangeSensor(WorldProvider world,
                                         const scene::RangeSensorSettings& settings,
                                         std::int64_t seed)
    : world_(std::move(world)),
      settings_(settings),
      intrinsics_(PinholeIntrinsics::FromFieldOfView(settings.width, settings.height,
                                                     kFieldOfViewRad, kFieldOfViewRad)),
      seed_(seed) {}

DeviceResult<RangeImage> EmulatedRangeSensor::Capture(const Eigen::Isometry3d& world_T_sensor) {
  const std::uint64_t capture = captures_++;
  if (faults_.time_out)
    return DeviceResult<RangeImage>::Fail("range sensor: no answer within the timeout");
  const world::Snapshot world = world_();
  RangeImage img;
  img.intrinsics = intrinsics_;
  img.world_T_sensor = world_T_sensor;
  img.depth_m.assign(static_cast<std::size_t>(intrinsics_.width) * intrinsics_.height, 0.0f);

  const world::RayCaster caster(world);
  const int w = intrinsics_.width, h = intrinsics_.height;
  const int n_solids = static_cast<int>(world.solids.size());

  // Image-space culling: the pixel rectangle each solid's bounding box
  // projects to; a solid partly behind the sensor keeps the whole image.
  struct Rect {
    int u0, u1, v0, v1;
  };
  std::vector<Rect> rects(n_solids, Rect{0, w - 1, 0, h - 1});
  const Eigen::Isometry3d sensor_T_world = world_T_sensor.inverse();
  for (int i = 0; i < n_solids; ++i) {
    double u_lo = INFINITY, u_hi = -INFINITY, v_lo = INFINITY, v_hi = -INFINITY;
    bool in_front = true;
    for (const auto& corner : caster.BoundingCorners(i)) {
      const Eigen::Vector3d p = sensor_T_world * corner;
      if (p.z() <= 1e-6) {
        in_front = false;
        break;
      }
      const double u = intrinsics_.fx * p.x() / p.z() + intrinsics_.cx,
                   v = intrinsics_.fy * p.y() / p.z() + intrinsics_.cy;
      u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u), v_lo = std::min(v_lo, v),
      v_hi = std::max(v_hi, v);
    }
    if (!in_front) continue;
    // Pixel (u, v) has its centre at (u + 0.5, v + 0.5); keep one pixel of margin.
    rects[i] = {std::max(0, static_cast<int>(std::floor(u_lo)) - 1),
                std::min(w - 1, static_cast<int>(std::ceil(u_hi)) + 1),
                std::max(0, static_cast<int>(std::floor(v_lo)) - 1),
                std::min(h - 1, static_cast<int>(std::ceil(v_hi)) + 1)};
  }

  const double dropout = std::min(1.0, settings_.dropout + faults_.extra_dropout);
  const Eigen::Vector3d origin = world_T_sensor.translation();
  const Eigen::Matrix3d rot = world_T_sensor.linear();
  // Rows are independent: each has its own random stream, seeded by the
  // scene seed, the capture number and the row, so the image is the same
  // whichever thread computes which row.
  auto render_rows = [&](int v_begin, int v_end) {
    std::vector<int> candidates;
    for (int v = v_begin; v < v_end; ++v) {
      PixelNoise rng(static_cast<std::uint64_t>(seed_), capture, static_cast<std::uint64_t>(v));
      for (int u = 0; u < w; ++u) {
        // Draw for every pixel, hit or not, so one pixel's draws never
        // depend on what the others saw.
        const double n = settings_.noise_m > 0 ? settings_.noise_m * rng.Gaussian() : 0.0;
        const bool dropped = dropout > 0 && rng.Uniform() < dropout;
        if (dropped) continue;
        candidates.clear();
        for (int i = 0; i < n_solids; ++i) {
          if (u >= rects[i].u0 && u <= rects[i].u1 && v >= rects[i].v0 && v <= rects[i].v1)
            candidates.push_back(i);
        }
        const Eigen::Vector3d ray = intrinsics_.RayThrough(u, v);  // z = 1
        const double ray_len = ray.norm();
        const auto hit = caster.CastAmong(origin, rot * (ray / ray_len), candidates.data(),
                                          static_cast<int>(candidates.size()));
        if (!hit) continue;
        const double z = hit->distance / ray_len + n;  // along the optical axis
        const double q = std::round(z / kDepthQuantumM) * kDepthQuantumM;
        if (q > 0.0 && q < 65535 * kDepthQuantumM)
          img.depth_m[static_cast<std::size_t>(v) * w + u] = static_cast<float>(q);
      }
    }
  };
  const int threads = std::max(1u, std::min(4u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k)
    pool.emplace_back(render_rows, h * k / threads, h * (k + 1) / threads);
  render_rows(0, h / threads);
  for (auto& t : pool) t.join();
  return {std::move(img), ""};
}

std::optional<Eigen::Isometry3d> StandardViewpoint(const std::string& name) {
  const Eigen::Vector3d centre(0, 0, 0);
  if (name == "top") return LookAt({0, 0, 0.8}, centre);
  if (name == "front") return LookAt({0.6, 0, 0.25}, centre);
  if (name == "rear") return LookAt({-0.6, 0, 0.25}, centre);
  if (name == "left") return LookAt({0, 0.6, 0.25}, centre);
  if (name == "right") return LookAt({0, -0.6, 0.25}, centre);
  return std::nullopt;
}

}  // namespace hv::devices
