#include "solver/decompose/decompose.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace hv::decompose {
namespace {

constexpr double kContinuationShare =
    0.98;                                  // share of cells within the band for "the same outline"
constexpr double kBridgeShare = 0.1;       // a second object under this share of a cross-section
constexpr int kConcaveCellsForPlane = 10;  // concave edge cells that make a contact plane
constexpr int kFlushBandVoxels = 1;        // "flush with the outline below": within one voxel
constexpr int kOverhangRaggedSlices = 6;   // an overhang's ragged underside: this many slices
constexpr double kPiecesFill = 0.9;        // pieces of one cross-section fill this much of it
constexpr int kStrayReachVoxels = 4;       // ragged edge cells of a taller neighbour: this near it
constexpr double kOverhangShare = 0.03;    // a cross-section this much over nothing overhangs
constexpr int kRimVoxels = 5;           // what a taller neighbour leaves thinner than this is a rim
constexpr int kOutlineDepthSlices = 3;  // below the ragged top: a slice with an object's outline
constexpr double kUnderOverhangShare = 0.9;  // a fragment this much under an overhang is its shadow
constexpr int kBulgeSlices = 2;  // a wider cross-section gone this many slices up was a bulge
constexpr double kBulgeLeftShare = 0.25;  // "gone": at most this share of its cells beyond remain
constexpr int kFootSlices = 5;            // a child's foot, wider than the rest: at most this tall
constexpr int kFootBandVoxels = 4;        // and at most this much wider

double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// A set of cells in one slice, as a mask over the nx x ny grid.
struct SliceMask {
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> in;
  bool at(int i, int j) const { return i >= 0 && j >= 0 && i < nx && j < ny && in[j * nx + i]; }
};

// Cells within `band` (Chebyshev) of the mask.
SliceMask Dilate(const SliceMask& m, int band) {
  SliceMask out{m.nx, m.ny, std::vector<std::uint8_t>(m.in.size(), 0)};
  // Separable max filter: rows then columns.
  std::vector<std::uint8_t> rows(m.in.size(), 0);
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i)
      if (m.in[j * m.nx + i])
        for (int d = std::max(0, i - band); d <= std::min(m.nx - 1, i + band); ++d)
          rows[j * m.nx + d] = 1;
  for (int j = 0; j < m.ny; ++j)
    for (int i = 0; i < m.nx; ++i)
      if (rows[j * m.nx + i])
        for (int d = std::max(0, j - band); d <= std::min(m.ny - 1, j + band); ++d)
          out.in[d * m.nx + i] = 1;
  return out;
}

// What of `rest` (one object's cells in a slice, a taller neighbour's
// columns `column` just taken from it) belongs with the neighbour: the
// carving leaves the lower slices of a body a voxel or two wider than higher
// up, and those edge cells stayed behind. They are the rest's cells near the
// column that do not lie beyond the column's face towards the rest's body
// (its cells beyond the column's reach): the rest's own face against the
// column lies beyond it and stays. A rest with no body beyond the reach is
// left whole. `near` is the column dilated by kStrayReachVoxels.
SliceMask StraysOfColumn(const SliceMask& rest, const SliceMask& column, const SliceMask& near) {
  const int nx = rest.nx;
  SliceMask strays{rest.nx, rest.ny, std::vector<std::uint8_t>(rest.in.size(), 0)};
  Eigen::Vector2d body = Eigen::Vector2d::Zero(), middle = Eigen::Vector2d::Zero();
  int n_body = 0, n_column = 0;
  std::vector<Eigen::Vector2d> candidates, column_cells;
  for (std::size_t c = 0; c < rest.in.size(); ++c) {
    const Eigen::Vector2d cell(static_cast<int>(c) % nx, static_cast<int>(c) / nx);
    if (column.in[c]) column_cells.push_back(cell), middle += cell, ++n_column;
    if (!rest.in[c]) continue;
    if (near.in[c]) {
      candidates.push_back(cell);
    } else {
      body += cell;
      ++n_body;
    }
  }
  if (n_body == 0 || n_column == 0) return strays;
  const Eigen::Vector2d towards_body = (body / n_body - middle / n_column).normalized();
  if (!towards_body.allFinite()) return strays;
  double face = -INFINITY;
  for (const Eigen::Vector2d& cell : column_cells) face = std::max(face, towards_body.dot(cell));
  for (const Eigen::Vector2d& cell : candidates)
    if (towards_body.dot(cell) < face)
      strays.in[static_cast<int>(cell.y()) * nx + static_cast<int>(cell.x())] = 1;
  return strays;
}

// Whether a cross-section overhangs a slice: more than kOverhangShare of its
// cells lie over no body, beyond the voxel of ragged edge the carving leaves
// (`near_body`: that slice's body cells dilated by it, see NearBody). A
// taller neighbour is a prism standing on the floor, body under all of its
// cross-section; an object that overhangs what carries it is not.
bool Overhangs(const std::vector<int>& cells, const SliceMask& near_body) {
  int over_nothing = 0;
  for (int c : cells) over_nothing += !near_body.in[c];
  return over_nothing > kOverhangShare * static_cast<double>(cells.size());
}

// The 8-connected pieces of a mask (a corner cell belongs with its diagonal
// neighbour), each as its cells, in the order a row-by-row sweep meets them.
std::vector<std::vector<int>> Components(const SliceMask& m) {
  std::vector<std::uint8_t> taken(m.in.size(), 0);
  std::vector<std::vector<int>> pieces;
  for (int j = 0; j < m.ny; ++j) {
    for (int i = 0; i < m.nx; ++i) {
      const int c0 = j * m.nx + i;
      if (taken[c0] || !m.in[c0]) continue;
      std::vector<int> cells{c0};
      taken[c0] = 1;
      for (std::size_t q = 0; q < cells.size(); ++q) {
        const int ci = cells[q] % m.nx, cj = cells[q] / m.nx;
        const int ni[8] = {ci + 1, ci - 1, ci, ci, ci + 1, ci + 1, ci - 1, ci - 1};
        const int nj[8] = {cj, cj, cj + 1, cj - 1, cj + 1, cj - 1, cj + 1, cj - 1};
        for (int n = 0; n < 8; ++n) {
          if (!m.at(ni[n], nj[n])) continue;
          const int c = nj[n] * m.nx + ni[n];
          if (!taken[c]) {
            taken[c] = 1;
            cells.push_back(c);
          }
        }
      }
      pieces.push_back(std::move(cells));
    }
  }
  return pieces;
}

// The cells of the mask with the whole square `side` cells on a side (odd)
// around them in the mask too.
SliceMask SquareCentres(const SliceMask& m, int side) {
  SliceMask outside = m;
  for (auto& x : outside.in) x = !x;
  SliceMask centres = Dilate(outside, side / 2);
  for (auto& x : centres.in) x = !x;
  return centres;
}

// Whether the mask holds a square `side` cells on a side (odd).
bool HoldsSquare(const SliceMask& m, int side) {
  // Fewer cells than the square cannot (most split-off pieces are a few cells).
  if (std::count(m.in.begin(), m.in.end(), 1) < side * side) return false;
  const SliceMask centres = SquareCentres(m, side);
  return std::find(centres.in.begin(), centres.in.end(), 1) != centres.in.end();
}

// How many separate pieces of the mask hold a square `side` cells on a side
// (odd): the squares' centres, 8-connected.
int PiecesHoldingSquare(const SliceMask& m, int side) {
  return static_cast<int>(Components(SquareCentres(m, side)).size());
}

// Whether taking the columns of `taken` (a cross-section grown by the band
// of the carving's wider lower slices) from object `ob` would leave of its
// slice k only a rim: no square kRimVoxels on a side of it beside them.
bool LeavesOnlyARim(const std::vector<int>& owner, int ob, int k, const SliceMask& taken) {
  const std::size_t slice = taken.in.size();
  SliceMask left{taken.nx, taken.ny, std::vector<std::uint8_t>(slice, 0)};
  for (std::size_t c = 0; c < slice; ++c)
    if (owner[k * slice + c] == ob && !taken.in[c]) left.in[c] = 1;
  return !HoldsSquare(left, kRimVoxels);
}

// Slice k's body cells.
SliceMask BodyOf(const carve::Volume& vol, int k) {
  const int nx = vol.nx(), ny = vol.ny();
  SliceMask body{nx, ny, std::vector<std::uint8_t>(static_cast<std::size_t>(nx) * ny, 0)};
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) body.in[j * nx + i] = carve::IsBody(vol.at(i, j, k));
  return body;
}

// And those within kFlushBandVoxels of them.
SliceMask NearBody(const carve::Volume& vol, int k) {
  return Dilate(BodyOf(vol, k), kFlushBandVoxels);
}

// Body the carving left under an object that overhangs its carrier: no view
// sees under an overhang, so the unseen space there stays body and joins the
// carrier's top slices as spurs and rims. It is neither object's: the
// carrier's cells between `k_ref` (a slice with the carrier's own outline)
// and the object's first slice `k` that lie under the object's cross-section
// `column` and outside that outline (within a voxel) are dropped. Without
// this the carrier's footprint takes in the overhang.
void DropUnderside(int carrier, const SliceMask& column, int k, int k_ref,
                   std::vector<int>* owner) {
  const int nx = column.nx, ny = column.ny;
  const std::size_t slice = static_cast<std::size_t>(nx) * ny;
  if (k_ref >= k - 1) return;
  SliceMask outline{nx, ny, std::vector<std::uint8_t>(slice, 0)};
  for (std::size_t c = 0; c < slice; ++c) outline.in[c] = (*owner)[k_ref * slice + c] == carrier;
  const SliceMask near_outline = Dilate(outline, kFlushBandVoxels);
  const SliceMask near_column = Dilate(column, kFlushBandVoxels);  // its ragged edge too
  for (int kk = k_ref + 1; kk < k; ++kk)
    for (std::size_t c = 0; c < slice; ++c) {
      int& own = (*owner)[kk * slice + c];
      if (own == carrier && near_column.in[c] && !near_outline.in[c]) own = -1;
    }
}

// Whether a cross-section wider than what it stands on (`b_band`: that
// object's cells below, within the outline band) is only a bulge: the
// carving leaves ghosts (space no view saw, such as the top view's shadow of
// a tall stack) clinging to a body's side for a slice or two. kBulgeSlices
// higher, most of the cells beyond the outline are gone, and the body inside
// the cross-section's columns (`c_band`) has the outline below again, filling
// nearly as much. An object that overhangs what carries it is still wider
// there, however little (random-84: a cylinder 8 mm over its carrier's edge).
bool IsBulge(const carve::Volume& vol, int k, const std::vector<int>& cells,
             const SliceMask& c_band, const SliceMask& b_band, std::size_t below_cells) {
  const int k_up = k + kBulgeSlices;
  if (k_up >= vol.nz()) return false;
  const int nx = vol.nx();
  int beyond = 0, beyond_still = 0;
  for (int c : cells)
    if (!b_band.in[c]) ++beyond, beyond_still += carve::IsBody(vol.at(c % nx, c / nx, k_up));
  if (beyond_still > kBulgeLeftShare * beyond) return false;
  int up = 0, within = 0;
  for (int j = 0; j < vol.ny(); ++j)
    for (int i = 0; i < nx; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * nx + i;
      if (!c_band.in[c] || !carve::IsBody(vol.at(i, j, k_up))) continue;
      ++up;
      within += b_band.in[c];
    }
  return up >= kPiecesFill * static_cast<double>(below_cells) &&
         within >= kContinuationShare * static_cast<double>(up);
}

// What an object holds: its voxels, highest slice and the cells its columns span.
struct Extent {
  int voxels = 0, top = -1;
  Eigen::Vector2i lo{std::numeric_limits<int>::max(), std::numeric_limits<int>::max()};
  Eigen::Vector2i hi{-1, -1};
};

std::vector<Extent> MeasureObjects(const std::vector<int>& owner, int n_obj, int nx, int ny,
                                   int nz) {
  std::vector<Extent> e(n_obj);
  const std::size_t slice = static_cast<std::size_t>(nx) * ny;
  for (int k = 0; k < nz; ++k)
    for (std::size_t c = 0; c < slice; ++c) {
      const int ob = owner[k * slice + c];
      if (ob < 0) continue;
      const Eigen::Vector2i cell(static_cast<int>(c) % nx, static_cast<int>(c) / nx);
      ++e[ob].voxels;
      e[ob].top = k;
      e[ob].lo = e[ob].lo.cwiseMin(cell);
      e[ob].hi = e[ob].hi.cwiseMax(cell);
    }
  return e;
}

// Too small, too thin or too flat to be an object: carving noise along edges
// or a ragged top layer (a fragment, joined to what it touches most). Layers
// of its own count from `k_split`: a taller neighbour must rise above what it
// was split from.
bool IsFragment(const Extent& e, int k_split, const DecomposeOptions& o) {
  const Eigen::Vector2i extent = e.hi - e.lo + Eigen::Vector2i::Ones();
  return e.voxels < o.min_object_voxels || extent.minCoeff() < o.min_thickness_voxels ||
         e.top - k_split + 1 < o.min_height_voxels;
}

double ShareWithin(const std::vector<int>& cells, const SliceMask& dilated) {
  if (cells.empty()) return 1.0;
  int n = 0;
  for (int c : cells) n += dilated.in[c];
  return static_cast<double>(n) / cells.size();
}

}  // namespace

bool DecomposeOptions::IsValid(std::string* why) const {
  auto bad = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (outline_band_voxels < 0 || outline_band_voxels > 10)
    return bad("outline_band_voxels must be in [0, 10]");
  if (!(flush_fraction > 0 && flush_fraction <= 1)) return bad("flush_fraction must be in (0, 1]");
  if (min_object_voxels < 1) return bad("min_object_voxels must be >= 1");
  if (!(adjacency_gap_voxels >= 0)) return bad("adjacency_gap_voxels must be >= 0");
  return true;
}

Polygon2 ConvexHull(Polygon2 p) {
  std::sort(p.begin(), p.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end(),
                      [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a == b; }),
          p.end());
  if (p.size() < 3) return p;
  Polygon2 h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

Polygon2 ClipToHalfPlane(const Polygon2& poly, const Eigen::Vector2d& n, double c) {
  Polygon2 out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
    const double da = n.dot(a) - c, db = n.dot(b) - c;
    if (da <= 0) out.push_back(a);
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out;
}

double ConvexDistance(const Polygon2& a, const Polygon2& b, Eigen::Vector2d* on_a,
                      Eigen::Vector2d* on_b) {
  // A point and a polygon: the distance to its nearest edge, or 0 inside it.
  // The push planner asks this for every 2 mm of every finger path against
  // every footprint; the general case below costs (n + m)^2, this n.
  if ((a.size() == 1) != (b.size() == 1) && !a.empty() && !b.empty()) {
    const bool a_is_point = a.size() == 1;
    const Polygon2& poly = a_is_point ? b : a;
    const Eigen::Vector2d& p = a_is_point ? a[0] : b[0];
    Eigen::Vector2d q = p;
    double best = 0;
    if (poly.size() < 3 || !PolygonContains(poly, p)) {
      best = INFINITY;
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector2d c = ClosestOnSegment(p, poly[i], poly[(i + 1) % poly.size()]);
        const double d = (c - p).norm();
        if (d < best) best = d, q = c;
      }
    }
    if (on_a) *on_a = a_is_point ? p : q;
    if (on_b) *on_b = a_is_point ? q : p;
    return best;
  }
  // Separating axes over both polygons' edge normals: overlap when none separates.
  double gap = -std::numeric_limits<double>::infinity();
  for (const Polygon2* p : {&a, &b}) {
    for (std::size_t i = 0; i < p->size(); ++i) {
      const Eigen::Vector2d e = (*p)[(i + 1) % p->size()] - (*p)[i];
      if (e.squaredNorm() == 0) continue;
      const Eigen::Vector2d n = Eigen::Vector2d(e.y(), -e.x()).normalized();
      double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
      for (const auto& q : a) amin = std::min(amin, n.dot(q)), amax = std::max(amax, n.dot(q));
      for (const auto& q : b) bmin = std::min(bmin, n.dot(q)), bmax = std::max(bmax, n.dot(q));
      gap = std::max(gap, std::max(bmin - amax, amin - bmax));
    }
  }
  double best = INFINITY;
  Eigen::Vector2d pa = a.empty() ? Eigen::Vector2d::Zero() : a[0],
                  pb = b.empty() ? Eigen::Vector2d::Zero() : b[0];
  for (int side = 0; side < 2; ++side) {
    const Polygon2& verts = side == 0 ? a : b;
    const Polygon2& edges = side == 0 ? b : a;
    for (const auto& v : verts) {
      for (std::size_t i = 0; i < edges.size(); ++i) {
        const Eigen::Vector2d q = ClosestOnSegment(v, edges[i], edges[(i + 1) % edges.size()]);
        const double d = (q - v).norm();
        if (d < best) {
          best = d;
          pa = side == 0 ? v : q;
          pb = side == 0 ? q : v;
        }
      }
    }
  }
  if (on_a) *on_a = pa;
  if (on_b) *on_b = pb;
  return gap <= 0 ? 0.0 : best;
}

void RelateParts(const Eigen::Vector2d& workspace_m, double adjacency_gap_m, Decomposition* d) {
  // Adjacency and free spaces among objects on the same carrier.
  d->adjacent.clear();
  d->free_space.clear();
  const double hx = workspace_m.x() / 2, hy = workspace_m.y() / 2;
  const Polygon2 table{{hx, hy}, {-hx, hy}, {-hx, -hy}, {hx, -hy}};
  const std::vector<Part>& parts = d->parts;
  for (std::size_t a = 0; a < parts.size(); ++a) {
    const Part& pa = parts[a];
    Polygon2 fs = pa.parent < 0 ? table : parts[pa.parent].top;
    for (std::size_t b = 0; b < parts.size(); ++b) {
      if (a == b || parts[b].parent != pa.parent) continue;
      Eigen::Vector2d ca, cb;
      const double dist = ConvexDistance(pa.footprint, parts[b].footprint, &ca, &cb);
      if (a < b && dist <= adjacency_gap_m)
        d->adjacent.emplace_back(static_cast<int>(a), static_cast<int>(b));
      // The half of the carrier on this side of the line between them (4.3).
      Eigen::Vector2d n =
          dist > 1e-9 ? Eigen::Vector2d((cb - ca) / dist)
                      : Eigen::Vector2d((parts[b].centroid - pa.centroid).head<2>().normalized());
      if (!n.allFinite()) continue;
      fs = ClipToHalfPlane(fs, n, n.dot(0.5 * (ca + cb)));
    }
    d->free_space.push_back(fs);
  }
}

Result<Decomposition> Decompose(const carve::Volume& vol, const Eigen::Vector2d& workspace_m,
                                const DecomposeOptions& o) {
  using R = Result<Decomposition>;
  std::string why;
  if (!o.IsValid(&why)) return R::Fail("decompose: " + why);
  const int nx = vol.nx(), ny = vol.ny(), nz = vol.nz();
  const double s = vol.voxel_m();
  const std::size_t slice = static_cast<std::size_t>(nx) * ny;
  std::vector<int> owner(slice * nz, -1);
  struct Building {
    int parent = -1;
    int k_base = 0;          // lowest slice
    int k_split = 0;         // where it first showed as a cross-section of its own
    bool overhangs = false;  // wider than what carries it where it began
  };
  std::vector<Building> objects;
  // A taller neighbour split from the object below it: what it took from
  // (`from`) and its cross-section where it split (`column`).
  struct Split {
    int from = -1, neighbour = -1, k = 0;
    SliceMask column;
  };
  std::vector<Split> splits;
  // Slices a taller neighbour would stand on, made once (see Overhangs).
  std::map<int, SliceMask> near_body_at;
  // A slice of an object (below k) that shows its own outline: its first,
  // unless its underside is an overhang's, ragged for a few slices.
  auto outline_slice = [&](int ob, int k) {
    const Building& b = objects[ob];
    return b.overhangs ? std::min(k - 1, b.k_base + kOverhangRaggedSlices) : b.k_base;
  };

  // Whether object `ob`, begun on a carrier a few slices below k, is only the
  // foot of the cross-section `column` at k: the carving leaves a child's
  // lowest slices wider than the rest (the carrier's top, seen at grazing
  // angles, keeps a band of body beside it), and when that foot was more
  // than the outline band wider, the rest of the child was taken for an
  // object standing on it (random-214, 216, 219: a layer 9 mm tall under a
  // box or a cylinder). Its own first slice, which holds the carrier's ragged
  // top, does not count.
  auto is_foot_of = [&](int ob, int k, const SliceMask& column) {
    const Building& b = objects[ob];
    if (b.parent < 0 || k - b.k_split < 2 || k - b.k_split > kFootSlices) return false;
    const SliceMask near = Dilate(column, kFootBandVoxels);
    int n = 0, within = 0;
    for (int kk = b.k_split + 1; kk < k; ++kk)
      for (std::size_t c = 0; c < slice; ++c)
        if (owner[kk * slice + c] == ob) ++n, within += near.in[c];
    return n > 0 && within >= kContinuationShare * n;
  };

  for (int k = 0; k < nz; ++k) {
    // Connected cross-sections of this slice.
    const std::vector<std::vector<int>> components = Components(BodyOf(vol, k));
    // What each object occupies in the slice below.
    std::map<int, std::vector<int>> below;
    if (k > 0) {
      for (std::size_t c = 0; c < slice; ++c) {
        const int ob = owner[(k - 1) * slice + c];
        if (ob >= 0) below[ob].push_back(static_cast<int>(c));
      }
    }
    // Each cross-section's main support below (the object it overlaps most),
    // or -1, and whether it bridges to a second one.
    std::vector<int> main_of(components.size(), -1);
    std::vector<int> bridged_of(components.size(), 0);
    for (std::size_t q = 0; q < components.size() && k > 0; ++q) {
      std::map<int, int> overlap;
      for (int c : components[q])
        if (owner[(k - 1) * slice + c] >= 0) ++overlap[owner[(k - 1) * slice + c]];
      if (overlap.empty()) continue;
      int main = overlap.begin()->first;
      for (const auto& [ob, n] : overlap)
        if (n > overlap[main]) main = ob;
      main_of[q] = main;
      for (const auto& [ob, n] : overlap)
        bridged_of[q] += ob != main && n > kBridgeShare * components[q].size();
    }
    // The cross-sections on one support, together: a gap that the carving
    // cut through an object (a grazing ray) splits its cross-section, and the
    // pieces together still have the outline below.
    std::map<int, SliceMask> pieces_on;
    for (std::size_t q = 0; q < components.size(); ++q) {
      if (main_of[q] < 0 || bridged_of[q] > 0) continue;
      SliceMask& m = pieces_on[main_of[q]];
      if (m.in.empty()) m = {nx, ny, std::vector<std::uint8_t>(slice, 0)};
      for (int c : components[q]) m.in[c] = 1;
    }
    for (std::size_t comp_i = 0; comp_i < components.size(); ++comp_i) {
      const std::vector<int>& cells = components[comp_i];
      std::vector<int> bulge;  // its cells that are a bulge's, owned by none
      int assign;
      if (main_of[comp_i] < 0) {
        // Only the floor layer may start an object: anything else with
        // nothing under it cannot stand (rim artefacts where no view reached).
        if (k > 0) continue;
        assign = static_cast<int>(objects.size());
        objects.push_back({-1, k, k});
      } else {
        const int main = main_of[comp_i], bridged = bridged_of[comp_i];
        SliceMask b_mask{nx, ny, std::vector<std::uint8_t>(slice, 0)},
            c_mask{nx, ny, std::vector<std::uint8_t>(slice, 0)};
        const auto& b_cells = below[main];
        for (int c : b_cells) b_mask.in[c] = 1;
        for (int c : cells) c_mask.in[c] = 1;
        const SliceMask b_band = Dilate(b_mask, o.outline_band_voxels);
        const double c_in_b = ShareWithin(cells, b_band);
        // The cross-section within the band, made once for every comparison.
        const SliceMask c_band = Dilate(c_mask, o.outline_band_voxels);
        const double b_in_c = ShareWithin(b_cells, c_band);
        // With other pieces on the same object: they and this one together
        // against the outline below. They must also fill nearly as much as
        // below: a carrier's ragged top layer beside what stands on it does not.
        auto pieces_continue = [&] {
          const SliceMask& pieces = pieces_on[main];
          const auto filled = std::count(pieces.in.begin(), pieces.in.end(), 1);
          return filled > static_cast<std::ptrdiff_t>(cells.size()) &&
                 filled >= kPiecesFill * static_cast<double>(b_cells.size()) &&
                 ShareWithin(b_cells, Dilate(pieces, o.outline_band_voxels)) >= kContinuationShare;
        };
        // The slice right below may be the ragged, shrunken top of what the
        // cross-section stands on; a few slices lower it shows its outline.
        // Not in its own first slice, which holds its carrier's ragged top
        // as well (random-224: a box split in two 3 slices above it).
        auto ref_in_c = [&] {
          const int k_ref = k - kOutlineDepthSlices;
          if (k_ref <= objects[main].k_split) return 1.0;
          std::vector<int> ref_cells;
          for (std::size_t c = 0; c < slice; ++c)
            if (owner[k_ref * slice + c] == main) ref_cells.push_back(static_cast<int>(c));
          return ShareWithin(ref_cells, c_band);
        };
        if (bridged == 0 && c_in_b >= kContinuationShare && b_in_c >= kContinuationShare &&
            ref_in_c() >= kContinuationShare) {
          assign = main;  // the same outline: the same object
        } else if (bridged == 0 && c_in_b >= kContinuationShare && pieces_continue()) {
          assign = main;  // a piece of the same outline
        } else if (bridged == 0 && objects[main].overhangs &&
                   k - objects[main].k_split <= kOverhangRaggedSlices) {
          // Just above where an object began wider than its carrier: no view
          // sees under an overhang, so the carving of its underside is ragged
          // and the cross-section grows and shrinks for a few slices.
          assign = main;
        } else if (bridged == 0 && c_in_b >= kContinuationShare && is_foot_of(main, k, c_mask)) {
          assign = main;  // the object going on above its foot
        } else if (bridged == 0 && c_in_b >= kContinuationShare) {
          // Smaller than what is below: standing on it, or a taller neighbour
          // flush against its outline.
          // The share of the cross-section's boundary cells within `band`
          // voxels of the outside of `under` (an object's cells in a lower slice).
          auto flush_with = [&](const SliceMask& under, int band = kFlushBandVoxels) {
            SliceMask outside = under;
            for (auto& x : outside.in) x = !x;
            const SliceMask near_outside = Dilate(outside, band);
            int boundary = 0, flush = 0;
            for (int c : cells) {
              const int ci = c % nx, cj = c / nx;
              if (c_mask.at(ci + 1, cj) && c_mask.at(ci - 1, cj) && c_mask.at(ci, cj + 1) &&
                  c_mask.at(ci, cj - 1))
                continue;
              ++boundary;
              flush += near_outside.in[c];
            }
            return boundary > 0 ? static_cast<double>(flush) / boundary : 0.0;
          };
          assign = static_cast<int>(objects.size());
          if (flush_with(b_mask) >= o.flush_fraction) {
            // What it splits from: where the lower body's top is ragged, the
            // slice pass may have started a part a layer or so thick on it
            // (too few layers to be an object). When the cross-section is
            // flush with that part's carrier too, it stands beside the
            // carrier, not on it (random-21: a box 17 mm taller beside a low
            // one became a box on it).
            std::vector<int> chain{main};
            while (objects[chain.back()].parent >= 0 &&
                   k - objects[chain.back()].k_split < o.min_height_voxels) {
              const int carrier = objects[chain.back()].parent;
              // The carrier's outline a few slices below its top, which is
              // ragged and shrunk: against that top slice a child inside the
              // outline looked flush (random-76 at 3x noise: a box on a wider
              // cylinder, 0.51 of its boundary there, 0.31 two slices down).
              const int k_under = std::max(objects[carrier].k_base,
                                           objects[chain.back()].k_base - kOutlineDepthSlices);
              SliceMask under{nx, ny, std::vector<std::uint8_t>(slice, 0)};
              for (std::size_t c = 0; c < slice; ++c)
                under.in[c] = owner[k_under * slice + c] == carrier;
              // The carving leaves lower slices a voxel wider: a wider band.
              if (flush_with(under, kFlushBandVoxels + 1) < o.flush_fraction) break;
              // Beside the carrier, it leaves the carrier whole; in the middle
              // of it, with the carrier going on on two sides, it stands on it
              // (random-424: a cylinder on a box as wide as it, flush with
              // both long sides).
              for (std::size_t c = 0; c < slice; ++c) under.in[c] = under.in[c] && !c_band.in[c];
              if (PiecesHoldingSquare(under, kRimVoxels) >= 2) break;
              chain.push_back(carrier);
            }
            const int from = chain.back();
            const int k_from = objects[from].k_base;
            if (!near_body_at.count(k_from)) near_body_at[k_from] = NearBody(vol, k_from);
            // A real object (layers of its own) that a taller neighbour
            // split from goes on beside it. When the neighbour would leave it
            // only a rim, the cross-section stands on it instead: no view
            // saw under its overhang, and that shadow made it look flush
            // (random-35: a cylinder on a narrower box).
            const bool leaves_a_rim = from == main &&
                                      k - objects[from].k_split >= o.min_height_voxels &&
                                      LeavesOnlyARim(owner, from, k_from, c_band);
            if (leaves_a_rim) {
              objects.push_back({main, k, k});
              DropUnderside(main, c_mask, k, outline_slice(main, k), &owner);
            } else if (Overhangs(cells, near_body_at[k_from])) {
              // Flush on one side but wider than what stands under it at
              // the bottom: it overhangs, so it stands on what it is flush
              // with (random-5: a box overhanging the cylinder it stands on).
              objects.push_back({main, k, k, true});
              DropUnderside(main, c_mask, k, outline_slice(main, k), &owner);
            } else {
              objects.push_back({objects[from].parent, objects[from].k_base, k});
              for (int kk = objects[from].k_base; kk < k; ++kk)
                for (int c : cells) {
                  int& own = owner[kk * slice + c];
                  if (std::find(chain.begin(), chain.end(), own) != chain.end()) own = assign;
                }
              splits.push_back({from, assign, k, c_mask});
            }
          } else {
            objects.push_back({main, k, k});
            // Within the outline below, but its corners may overhang.
            DropUnderside(main, c_mask, k, outline_slice(main, k), &owner);
          }
        } else if (bridged == 0 && IsBulge(vol, k, cells, c_band, b_band, b_cells.size())) {
          // The same object, less the bulge: its cells beyond the outline go.
          assign = main;
          for (int c : cells)
            if (!b_band.in[c]) bulge.push_back(c);
        } else {
          assign = static_cast<int>(
              objects.size());  // overhanging or bridging: carried by the main support
          objects.push_back({main, k, k, bridged == 0});
          if (bridged == 0) DropUnderside(main, c_mask, k, outline_slice(main, k), &owner);
        }
      }
      for (int c : cells) owner[k * slice + c] = assign;
      for (int c : bulge) owner[k * slice + c] = -1;
    }
  }

  // The ragged edge cells a real taller neighbour (not a fragment, see below:
  // big enough, thick enough, rising min_height_voxels above where it split)
  // left in the lower slices of what it split from, or of what that split
  // from, when one of those is a real object too.
  const std::vector<Extent> unmerged =
      MeasureObjects(owner, static_cast<int>(objects.size()), nx, ny, nz);
  // A taller neighbour whose cross-section where it split holds no square
  // kRimVoxels on a side is a rim, not an object: the ragged top edge of what
  // it split from, left beside a child's foot (random-59, 76, 117 at 3x noise:
  // 6 to 37 cells, against 450 or more for the neighbours those scenes hold).
  std::vector<std::uint8_t> rim(objects.size(), 0);
  for (const Split& sp : splits) rim[sp.neighbour] = !HoldsSquare(sp.column, kRimVoxels);
  auto real = [&](int ob) { return !rim[ob] && !IsFragment(unmerged[ob], objects[ob].k_split, o); };
  std::vector<int> split_from(objects.size(), -1);
  for (const Split& sp : splits) split_from[sp.neighbour] = sp.from;
  for (const Split& sp : splits) {
    if (!real(sp.neighbour)) continue;
    std::vector<std::uint8_t> lineage(objects.size(), 0);
    bool lower_object = false;  // not only the ragged top layer of something below
    for (int ob = sp.from; ob >= 0; ob = split_from[ob]) lineage[ob] = 1, lower_object |= real(ob);
    if (!lower_object) continue;
    const SliceMask near = Dilate(sp.column, kStrayReachVoxels);
    for (int kk = objects[sp.neighbour].k_base; kk < sp.k; ++kk) {
      SliceMask rest{nx, ny, std::vector<std::uint8_t>(slice, 0)};
      for (std::size_t c = 0; c < slice; ++c) {
        const int who = owner[kk * slice + c];
        rest.in[c] = who >= 0 && lineage[who];
      }
      const SliceMask strays = StraysOfColumn(rest, sp.column, near);
      for (std::size_t c = 0; c < slice; ++c)
        if (strays.in[c]) owner[kk * slice + c] = sp.neighbour;
    }
  }

  // Fragments (too small or too thin to be an object: carving noise along
  // edges) join the real object they touch most; with none, they go.
  const int n_obj = static_cast<int>(objects.size());
  const std::vector<Extent> extent = MeasureObjects(owner, n_obj, nx, ny, nz);
  std::map<std::pair<int, int>, int> touching;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const int ob = owner[k * slice + j * nx + i];
        if (ob < 0) continue;
        const int nb[3] = {i + 1 < nx ? owner[k * slice + j * nx + i + 1] : -1,
                           j + 1 < ny ? owner[k * slice + (j + 1) * nx + i] : -1,
                           k + 1 < nz ? owner[(k + 1) * slice + j * nx + i] : -1};
        for (int other : nb) {
          if (other >= 0 && other != ob) {
            ++touching[{ob, other}];
            ++touching[{other, ob}];
          }
        }
      }
    }
  }
  auto fragment = [&](int ob) { return rim[ob] || IsFragment(extent[ob], objects[ob].k_split, o); };
  // A fragment under an object that overhangs its carrier and begins above
  // the fragment's top (nearly all its cells under that object's columns) is
  // the unseen space under the overhang (see DropUnderside): dropped.
  std::vector<int> overhanging;
  std::vector<SliceMask> overhang_columns;
  std::vector<std::vector<int>> fragment_cells(n_obj);
  {
    std::vector<int> column_of(n_obj, -1);
    for (int ob = 0; ob < n_obj; ++ob)
      if (objects[ob].overhangs && extent[ob].voxels > 0 && !fragment(ob)) {
        column_of[ob] = static_cast<int>(overhanging.size());
        overhanging.push_back(ob);
        overhang_columns.push_back({nx, ny, std::vector<std::uint8_t>(slice, 0)});
      }
    for (int k = 0; k < nz; ++k)
      for (std::size_t c = 0; c < slice; ++c) {
        const int ob = owner[k * slice + c];
        if (ob < 0) continue;
        if (column_of[ob] >= 0) overhang_columns[column_of[ob]].in[c] = 1;
        if (fragment(ob)) fragment_cells[ob].push_back(static_cast<int>(c));
      }
    for (auto& m : overhang_columns) m = Dilate(m, kFlushBandVoxels);
  }
  auto under_an_overhang = [&](int ob, int top) {
    std::vector<int>& cells = fragment_cells[ob];
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    for (std::size_t i = 0; i < overhanging.size(); ++i)
      if (objects[overhanging[i]].k_base > top &&
          ShareWithin(cells, overhang_columns[i]) >= kUnderOverhangShare)
        return true;
    return false;
  };
  std::vector<int> remap(n_obj, -1);  // -1 kept, >= 0 merged into, -2 dropped
  for (int ob = 0; ob < n_obj; ++ob) {
    if (extent[ob].voxels == 0) {
      remap[ob] = -2;
      continue;
    }
    if (!fragment(ob)) continue;
    if (under_an_overhang(ob, extent[ob].top)) {
      remap[ob] = -2;
      continue;
    }
    int best = -2, best_n = 0;
    for (const auto& [pair, n] : touching) {
      if (pair.first == ob && !fragment(pair.second) && n > best_n) best = pair.second, best_n = n;
    }
    remap[ob] = best;
  }
  std::vector<int> final_id(n_obj, -1);
  Decomposition out;
  for (int ob = 0; ob < n_obj; ++ob) {
    if (remap[ob] != -1) continue;
    final_id[ob] = static_cast<int>(out.parts.size());
    Part p;
    // The carrier: the first kept object down the chain of original
    // carriers. A carrier merged into this object or into one created after
    // it (possibly something it carries) does not count: parents are always
    // created before their children, which keeps the support arcs a tree.
    int par = -1;
    for (int up = objects[ob].parent; up >= 0; up = objects[up].parent) {
      int r = up;
      while (r >= 0 && remap[r] >= 0) r = remap[r];
      if (r >= 0 && remap[r] == -1 && r < ob) {
        par = r;
        break;
      }
    }
    p.parent = par >= 0 ? final_id[par] : -1;
    out.parts.push_back(p);
  }
  if (out.parts.empty())
    return R::Fail("decompose: the volume holds no object (no body voxels above the floor)");

  std::vector<Polygon2> all_pts(out.parts.size()), low_pts(out.parts.size()),
      top_pts(out.parts.size());
  std::vector<int> k_min(out.parts.size(), nz), k_max(out.parts.size(), -1);
  std::vector<Eigen::Vector3d> sum(out.parts.size(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> lo(out.parts.size(), Eigen::Vector3d::Constant(INFINITY)),
      hi(out.parts.size(), Eigen::Vector3d::Constant(-INFINITY));
  // The final part of every voxel (-1: none), resolved once.
  std::vector<int> part_of(owner.size(), -1);
  for (std::size_t n = 0; n < owner.size(); ++n) {
    int ob = owner[n];
    if (ob < 0) continue;
    while (remap[ob] >= 0) ob = remap[ob];
    if (remap[ob] != -2) part_of[n] = final_id[ob];
  }
  std::vector<std::vector<int>> area(out.parts.size(), std::vector<int>(nz, 0));
  for (int k = 0; k < nz; ++k) {
    for (std::size_t c = 0; c < slice; ++c) {
      const int id = part_of[k * slice + c];
      if (id < 0) continue;
      const int i = static_cast<int>(c) % nx, j = static_cast<int>(c) / nx;
      const Eigen::Vector3d ctr = vol.Centre(i, j, k);
      ++area[id][k];
      Part& p = out.parts[id];
      ++p.voxels;
      sum[id] += ctr;
      lo[id] = lo[id].cwiseMin(ctr);
      hi[id] = hi[id].cwiseMax(ctr);
      k_min[id] = std::min(k_min[id], k);
      k_max[id] = std::max(k_max[id], k);
    }
  }
  // A ragged top layer (edge voxels that no view carved) should not lift the
  // top: it is the highest slice holding half the part's largest cross-section.
  for (std::size_t id = 0; id < out.parts.size(); ++id) {
    const int biggest = *std::max_element(area[id].begin(), area[id].end());
    int k = k_max[id];
    while (k > k_min[id] && 2 * area[id][k] < biggest) --k;
    k_max[id] = k;
  }
  // Outlines: the cell corners of each object's columns, lowest and highest slices.
  for (int k = 0; k < nz; ++k) {
    for (std::size_t c = 0; c < slice; ++c) {
      const int id = part_of[k * slice + c];
      if (id < 0) continue;
      const int i = static_cast<int>(c) % nx, j = static_cast<int>(c) / nx;
      const Eigen::Vector2d ctr = vol.Centre(i, j, k).head<2>();
      for (const Eigen::Vector2d& corner : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1),
                                            Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1)}) {
        const Eigen::Vector2d q = ctr + 0.5 * s * corner;
        // Not above its top: a ragged top layer, or a ghost the carving left
        // on it beside what it carries (random-40: 8 mm beyond a cylinder's
        // edge), is not its outline.
        if (k <= k_max[id]) all_pts[id].push_back(q);
        if (k == k_min[id]) low_pts[id].push_back(q);
        if (k == k_max[id]) top_pts[id].push_back(q);
      }
    }
    // Keep the point sets small: hull them slice by slice.
    for (std::size_t id = 0; id < out.parts.size(); ++id) {
      if (all_pts[id].size() > 4096) all_pts[id] = ConvexHull(all_pts[id]);
    }
  }
  for (std::size_t id = 0; id < out.parts.size(); ++id) {
    Part& p = out.parts[id];
    p.centroid = sum[id] / p.voxels;
    p.base_height = k_min[id] * s;
    p.top_height = (k_max[id] + 1) * s;
    p.bbox_min = Eigen::Vector3d(lo[id].x() - s / 2, lo[id].y() - s / 2, p.base_height);
    p.bbox_max = Eigen::Vector3d(hi[id].x() + s / 2, hi[id].y() + s / 2, p.top_height);
    p.volume = p.voxels * s * s * s;
    p.footprint = ConvexHull(all_pts[id]);
    p.contact = ConvexHull(low_pts[id]);
    p.top = ConvexHull(top_pts[id]);
  }

  RelateParts(workspace_m, o.adjacency_gap_voxels * s, &out);

  // Contact planes: slices with concave L-joint edges.
  for (int k = 0; k < nz; ++k) {
    int concave = 0;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) concave += vol.at(i, j, k) == carve::Label::kConcaveEdge;
    if (concave >= kConcaveCellsForPlane) out.contact_planes.push_back(k * s);
  }
  return R::Ok(std::move(out));
}

}  // namespace hv::decompose
