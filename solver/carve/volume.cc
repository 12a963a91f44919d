#include "solver/carve/volume.h"

#include <algorithm>
#include <cmath>
#include <thread>

namespace hv::carve {
namespace {

// Per-voxel evidence gathered over the views: bit 0, a ray passed through;
// bit 1, the top view saw it at or behind a surface; bits 2-7, how many other
// views did (kept for pictures and diagnostics).
constexpr std::uint8_t kSeenFree = 1;
constexpr std::uint8_t kBehindTop = 2;
constexpr std::uint8_t kBehindOtherUnit = 4;
// Only the top view bounds the body. Side views alone would make ghosts of
// the strips they cannot see behind objects wherever the top view has no
// return (beyond the table's edge).
constexpr int kNeighboursToFill = 6;  // of 8: a dropout hole the top view's surroundings close
constexpr int kOpenRayWindow = 2;     // a side view's open ray: no return within 2 pixels

struct PreparedView {
  const RangeImage* image;
  Eigen::Matrix3d r;  // sensor_T_world rotation
  Eigen::Vector3d t;
  std::vector<std::uint8_t> floor_hit;  // the return lies on the floor plane
  std::vector<std::uint8_t> open_ray;   // no return anywhere near: nothing in range
};

// Convex (+): body with free space above and beside. Concave (-): free space
// in an L-joint, with body (or the floor) below and body beside.
void LabelEdges(Volume* vol) {
  const std::vector<Label> base = vol->labels();
  auto label = [&](int i, int j, int k) { return base[vol->Index(i, j, k)]; };
  auto free_at = [&](int i, int j, int k) {
    return vol->Contains(i, j, k) && label(i, j, k) == Label::kFree;
  };
  auto body_at = [&](int i, int j, int k) {
    return vol->Contains(i, j, k) && IsBody(label(i, j, k));
  };
  const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
  for (int k = 0; k < vol->nz(); ++k) {
    for (int j = 0; j < vol->ny(); ++j) {
      for (int i = 0; i < vol->nx(); ++i) {
        const Label l = label(i, j, k);
        if (l == Label::kFree && (k == 0 || body_at(i, j, k - 1))) {
          for (int n = 0; n < 4; ++n) {
            if (body_at(i + di[n], j + dj[n], k)) {
              vol->at(i, j, k) = Label::kConcaveEdge;
              break;
            }
          }
        } else if (l == Label::kBody && (k + 1 == vol->nz() || free_at(i, j, k + 1))) {
          for (int n = 0; n < 4; ++n) {
            if (free_at(i + di[n], j + dj[n], k)) {
              vol->at(i, j, k) = Label::kConvexEdge;
              break;
            }
          }
        }
      }
    }
  }
}

}  // namespace

bool VolumeOptions::IsValid(std::string* why) const {
  auto bad = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(voxel_m >= 0.0005 && voxel_m <= 0.05))
    return bad("voxel_m must be in [0.0005, 0.05] m, got " + std::to_string(voxel_m));
  if (!(workspace_m.x() > 0 && workspace_m.y() > 0 && workspace_m.allFinite()))
    return bad("workspace_m must be positive");
  if (!(max_height_m > voxel_m)) return bad("max_height_m must exceed one voxel");
  if (!(headroom_m >= 0 && depth_noise_m >= 0))
    return bad("headroom_m and depth_noise_m must be >= 0");
  const double cells =
      (workspace_m.x() / voxel_m) * (workspace_m.y() / voxel_m) * (max_height_m / voxel_m);
  if (cells > 2e9) return bad("the grid would have more than 2e9 voxels");
  return true;
}

Volume::Volume(const Eigen::Vector3d& origin, double voxel_m, int nx, int ny, int nz)
    : origin_(origin),
      voxel_m_(voxel_m),
      nx_(nx),
      ny_(ny),
      nz_(nz),
      labels_(static_cast<std::size_t>(nx) * ny * nz, Label::kUnknown) {}

Eigen::Vector3i Volume::VoxelOf(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = (p - origin_) / voxel_m_;
  return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())),
          static_cast<int>(std::floor(q.z()))};
}

std::size_t Volume::Count(Label l) const {
  return static_cast<std::size_t>(std::count(labels_.begin(), labels_.end(), l));
}

Result<Volume> CarveVolume(const std::vector<const RangeImage*>& views, const VolumeOptions& o) {
  using R = Result<Volume>;
  std::string why;
  if (!o.IsValid(&why)) return R::Fail("carve: " + why);
  if (views.empty()) return R::Fail("carve: no range image to carve");
  const double s = o.voxel_m;
  const double floor_band = 0.5 * s + 3 * o.depth_noise_m;

  // Grid height: the highest return inside the workspace, plus headroom.
  double top = 0.0;
  std::size_t returns = 0;
  std::vector<PreparedView> prepared;
  for (const RangeImage* img : views) {
    if (!img ||
        img->depth_m.size() !=
            static_cast<std::size_t>(img->intrinsics.width) * img->intrinsics.height ||
        img->intrinsics.width <= 0) {
      return R::Fail("carve: a range image is empty or malformed");
    }
    PreparedView pv{img,
                    img->world_T_sensor.inverse().linear(),
                    img->world_T_sensor.inverse().translation(),
                    {},
                    {}};
    pv.floor_hit.assign(img->depth_m.size(), 0);
    for (int v = 0; v < img->intrinsics.height; ++v) {
      for (int u = 0; u < img->intrinsics.width; ++u) {
        if (!img->HasReturn(u, v)) continue;
        ++returns;
        const Eigen::Vector3d p = img->WorldPoint(u, v);
        if (std::abs(p.x()) <= o.workspace_m.x() / 2 && std::abs(p.y()) <= o.workspace_m.y() / 2)
          top = std::max(top, p.z());
        pv.floor_hit[static_cast<std::size_t>(v) * img->intrinsics.width + u] = p.z() < floor_band;
      }
    }
    // A side view's ray with no return in a whole neighbourhood went past
    // everything, off the table: it crossed free space (else the top view's
    // perspective shadow of a tall object near the table's edge, which no
    // side view returns from, stays body). A single pixel without return
    // amid returns is a dropout, which says nothing.
    pv.open_ray.assign(img->depth_m.size(), 0);
    if (!prepared.empty() && o.open_rays) {
      const int w = img->intrinsics.width, h = img->intrinsics.height;
      for (int v = kOpenRayWindow; v + kOpenRayWindow < h; ++v) {
        for (int u = kOpenRayWindow; u + kOpenRayWindow < w; ++u) {
          bool any = false;
          for (int dv = -kOpenRayWindow; dv <= kOpenRayWindow && !any; ++dv)
            for (int du = -kOpenRayWindow; du <= kOpenRayWindow && !any; ++du)
              any = img->HasReturn(u + du, v + dv);
          pv.open_ray[static_cast<std::size_t>(v) * w + u] = !any;
        }
      }
    }
    prepared.push_back(std::move(pv));
  }
  // The top view's isolated dropouts (a pixel without return amid returns)
  // take the median depth of their neighbours, for the body bound only, so a
  // few percent of dropout does not riddle the objects with unknown columns.
  RangeImage top_filled = *views[0];
  {
    const auto& in = top_filled.intrinsics;
    for (int v = 1; v + 1 < in.height; ++v) {
      for (int u = 1; u + 1 < in.width; ++u) {
        if (views[0]->HasReturn(u, v)) continue;
        std::vector<float> around;
        for (int dv = -1; dv <= 1; ++dv)
          for (int du = -1; du <= 1; ++du)
            if ((du || dv) && views[0]->HasReturn(u + du, v + dv))
              around.push_back(views[0]->At(u + du, v + dv));
        if (static_cast<int>(around.size()) < kNeighboursToFill) continue;
        std::nth_element(around.begin(), around.begin() + around.size() / 2, around.end());
        top_filled.depth_m[static_cast<std::size_t>(v) * in.width + u] = around[around.size() / 2];
      }
    }
  }
  if (returns == 0) return R::Fail("carve: no view has a single valid pixel");

  const int nx = static_cast<int>(std::ceil(o.workspace_m.x() / s - 1e-9));
  const int ny = static_cast<int>(std::ceil(o.workspace_m.y() / s - 1e-9));
  const int nz =
      std::max(1, static_cast<int>(std::ceil(std::min(top + o.headroom_m, o.max_height_m) / s)));
  Volume vol(Eigen::Vector3d(-0.5 * nx * s, -0.5 * ny * s, 0.0), s, nx, ny, nz);
  std::vector<std::uint8_t> evidence(static_cast<std::size_t>(nx) * ny * nz, 0);
  // A voxel whose centre lies in front of the measured surface is free. The
  // top view meets the tops head-on: a band of three standard deviations of
  // depth noise keeps noise from carving into them (half a voxel diagonal
  // would thicken every top by a layer). The side views meet the tops at
  // grazing angles, where a ray passing a hair above a voxel's centre ends
  // far behind it: for them, a voxel within half its diagonal of the
  // surface is not seen through.
  const double band_top = 3 * o.depth_noise_m;
  const double band_side = 0.5 * s * std::sqrt(3.0) + 3 * o.depth_noise_m;

  auto carve_slabs = [&](int k_begin, int k_end) {
    for (std::size_t view = 0; view < prepared.size(); ++view) {
      const PreparedView& pv = prepared[view];
      const std::uint8_t behind = view == 0 ? kBehindTop : kBehindOtherUnit;
      const double band = view == 0 ? band_top : band_side;
      const auto& in = pv.image->intrinsics;
      // The sensor-frame position is affine in the voxel indices.
      const Eigen::Vector3d base = pv.r * vol.Centre(0, 0, 0) + pv.t;
      const Eigen::Vector3d di = pv.r.col(0) * s, dj = pv.r.col(1) * s, dk = pv.r.col(2) * s;
      for (int k = k_begin; k < k_end; ++k) {
        for (int j = 0; j < ny; ++j) {
          Eigen::Vector3d p = base + dj * j + dk * k;
          std::size_t idx = vol.Index(0, j, k);
          for (int i = 0; i < nx; ++i, p += di, ++idx) {
            if (p.z() <= 1e-6) continue;
            const double uc = in.fx * p.x() / p.z() + in.cx, vc = in.fy * p.y() / p.z() + in.cy;
            if (uc < 0 || vc < 0 || uc >= in.width || vc >= in.height) continue;
            const std::size_t px =
                static_cast<std::size_t>(vc) * in.width + static_cast<std::size_t>(uc);
            double d = pv.image->depth_m[px];
            if (d <= 0 && view == 0 && top_filled.depth_m[px] > 0) {
              // A filled hole: it may bound the body, never carve.
              if (p.z() >= top_filled.depth_m[px] - band) evidence[idx] |= kBehindTop;
              continue;
            }
            if (d <= 0) {
              if (pv.open_ray[px]) evidence[idx] |= kSeenFree;
              continue;  // else no return: this view says nothing here
            }
            // Rays that end on the floor cross free space all the way down.
            const double margin = pv.floor_hit[px] ? 0.0 : band;
            std::uint8_t& e = evidence[idx];
            if (p.z() < d - margin) {
              e |= kSeenFree;
            } else if (behind == kBehindTop) {
              e |= kBehindTop;
            } else if ((e >> 2) < 63) {
              e = static_cast<std::uint8_t>(e + kBehindOtherUnit);
            }
          }
        }
      }
    }
  };
  const int threads =
      static_cast<int>(std::max(1u, std::min(4u, std::thread::hardware_concurrency())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t)
    pool.emplace_back(carve_slabs, nz * t / threads, nz * (t + 1) / threads);
  carve_slabs(0, nz / threads);
  for (auto& t : pool) t.join();

  std::vector<Label>& labels = vol.mutable_labels();
  for (std::size_t n = 0; n < evidence.size(); ++n) {
    const std::uint8_t e = evidence[n];
    const bool body = (e & kBehindTop) != 0;
    labels[n] = e & kSeenFree ? Label::kFree : body ? Label::kBody : Label::kUnknown;
  }
  LabelEdges(&vol);
  return R::Ok(std::move(vol));
}

}  // namespace hv::carve
