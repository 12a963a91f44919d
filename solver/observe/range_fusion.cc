#include "solver/observe/range_fusion.h"

namespace hv::observe {

double EstimateDropout(const RangeImage& img) {
  const int w = img.intrinsics.width, h = img.intrinsics.height;
  long surrounded = 0, holes = 0;
  for (int v = 1; v + 1 < h; ++v) {
    for (int u = 1; u + 1 < w; ++u) {
      if (!(img.HasReturn(u - 1, v) && img.HasReturn(u + 1, v) && img.HasReturn(u, v - 1) &&
            img.HasReturn(u, v + 1)))
        continue;
      ++surrounded;
      holes += !img.HasReturn(u, v);
    }
  }
  // Among pixels whose neighbours returned, a hole is a dropped return; the
  // neighbours' own survival (1 - p)^4 cancels out of the ratio.
  return surrounded > 0 ? static_cast<double>(holes) / surrounded : 0.0;
}

int FillMissingReturns(RangeImage* into, const RangeImage& other) {
  int filled = 0;
  for (std::size_t i = 0; i < into->depth_m.size() && i < other.depth_m.size(); ++i) {
    if (into->depth_m[i] <= 0.0f && other.depth_m[i] > 0.0f) {
      into->depth_m[i] = other.depth_m[i];
      ++filled;
    }
  }
  return filled;
}

}  // namespace hv::observe
