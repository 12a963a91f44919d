#pragma once
// Volume carving (paper 3.2): the five range images projected into a voxel
// grid over the workspace. A voxel is free when some sensor ray passed
// through it, body when none did and some view saw it at or behind a surface,
// and unknown when no view observed it at all (never assumed either way).
// Edges refine the labels: convex (+) body voxels with free space above and
// beside, concave (-) free voxels in an L-joint (body below and beside).

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/core/result.h"
#include "solver/core/sensor_data.h"

namespace hv::carve {

enum class Label : std::uint8_t { kUnknown = 0, kFree, kBody, kConvexEdge, kConcaveEdge };

inline bool IsBody(Label l) { return l == Label::kBody || l == Label::kConvexEdge; }

struct VolumeOptions {
  double voxel_m = 0.6 / 256;             ///< ~2.3 mm: 256 voxels across the 0.6 m table
  Eigen::Vector2d workspace_m{0.6, 0.6};  ///< centred on the origin, floor at z = 0
  double max_height_m = 0.3;              ///< the grid never grows taller
  double headroom_m = 0.01;               ///< above the highest return
  double depth_noise_m = 0.0003;          ///< the sensor's, widens the surface band
  /// A side view's pixel with no return anywhere within two pixels is a ray
  /// that met nothing (past the table's edge) and carves free space. True of
  /// a sensor that returns nothing only there or by random dropout, as the
  /// emulated one; a sensor with occlusion shadows (structured light) needs false.
  bool open_rays = true;
  bool IsValid(std::string* why) const;
};

class Volume {
 public:
  Volume() = default;
  Volume(const Eigen::Vector3d& origin, double voxel_m, int nx, int ny, int nz);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int nz() const { return nz_; }
  double voxel_m() const { return voxel_m_; }
  const Eigen::Vector3d& origin() const { return origin_; }  ///< min corner

  std::size_t Index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * ny_ + j) * nx_ + i;
  }
  bool Contains(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < nx_ && j < ny_ && k < nz_;
  }
  Label at(int i, int j, int k) const { return labels_[Index(i, j, k)]; }
  Label& at(int i, int j, int k) { return labels_[Index(i, j, k)]; }
  Eigen::Vector3d Centre(int i, int j, int k) const {
    return origin_ + voxel_m_ * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5);
  }
  /// The voxel holding world point p (may lie outside the grid).
  Eigen::Vector3i VoxelOf(const Eigen::Vector3d& p) const;

  std::size_t Count(Label l) const;
  std::size_t memory_bytes() const { return labels_.size() * sizeof(Label); }
  const std::vector<Label>& labels() const { return labels_; }
  std::vector<Label>& mutable_labels() { return labels_; }

 private:
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  double voxel_m_ = 0.0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<Label> labels_;
};

/// Carves the views; the first is the top view, whose surfaces bound the body
/// from above (the paper's "from the object surface to the calibration
/// plane"); the others (the four sides) carve it. Fails with
/// a reason when there is no view, or no view has a single return.
Result<Volume> CarveVolume(const std::vector<const RangeImage*>& views,
                           const VolumeOptions& options = {});

}  // namespace hv::carve
