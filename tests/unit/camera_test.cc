// The emulated camera: marks land where the geometry puts them, to a small
// fraction of a pixel; noise, blur and the occlusion fault behave as set.
#include "devices/camera/camera.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <tuple>

#include <gtest/gtest.h>

#include "devices/scene/markers.h"
#include "devices/scene/scene_json.h"

namespace hv::devices {
namespace {

constexpr double kCleanCentroidTolPx = 0.05;  // anti-aliasing at 1/16 px, no noise
constexpr double kNoisyCentroidTolPx = 0.3;   // 2 DN noise on a ~8 px mark
constexpr int kWindowPx = 6;                  // half-size of the window: a mark is ~7.7 px across

scene::Scene Block(double noise_dn, double blur_px) {
  scene::Scene s;
  s.name = "block";
  scene::SceneObject o;
  o.id = "block";
  o.shape = scene::Shape::Box(0.12, 0.06, 0.04);
  o.pose = {0.05, -0.03, 0.4};
  o.mass = 0.25;
  s.objects = {o};
  s.devices.camera.noise_dn = noise_dn;
  s.devices.camera.blur_px = blur_px;
  s.seed = 4;
  return s;
}

// Darkness-weighted centroid of the mark near `guess`, the top's grey taken
// from the window's border.
Eigen::Vector2d MarkCentroid(const CameraFrame& f, const Eigen::Vector2d& guess) {
  const int u0 = static_cast<int>(guess.x()), v0 = static_cast<int>(guess.y());
  std::vector<double> ring;
  for (int dv = -kWindowPx; dv <= kWindowPx; ++dv) {
    for (int du = -kWindowPx; du <= kWindowPx; ++du) {
      if (std::abs(du) == kWindowPx || std::abs(dv) == kWindowPx)
        ring.push_back(f.At(u0 + du, v0 + dv));
    }
  }
  std::nth_element(ring.begin(), ring.begin() + ring.size() / 2, ring.end());
  const double border = ring[ring.size() / 2];
  double sw = 0, su = 0, sv = 0;
  for (int dv = -kWindowPx + 1; dv < kWindowPx; ++dv) {
    for (int du = -kWindowPx + 1; du < kWindowPx; ++du) {
      const double w = std::max(
          0.0, border - f.At(u0 + du, v0 + dv) - 6.0);  // ignore noise near the border grey
      sw += w;
      su += w * (u0 + du + 0.5);
      sv += w * (v0 + dv + 0.5);
    }
  }
  return {su / sw, sv / sw};
}

std::vector<Eigen::Vector2d> TrueMarkPixels(const CameraFrame& f, const world::Solid& s) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& m : s.top_marks)
    out.push_back(f.Project(s.world_T_body * Eigen::Vector3d(m.x(), m.y(), s.shape.Height())));
  return out;
}

TEST(CameraTest, MarksAppearWhereTheGeometryPutsThem) {
  for (const auto& [noise, blur, tol] :
       {std::tuple{0.0, 0.0, kCleanCentroidTolPx}, std::tuple{2.0, 0.7, kNoisyCentroidTolPx}}) {
    const scene::Scene s = Block(noise, blur);
    const world::Snapshot w = world::SnapshotAtRest(s);
    EmulatedCamera camera([&] { return w; }, s.devices.camera, s.Seed());
    const auto frame = camera.Capture();
    ASSERT_TRUE(frame.ok());
    const auto truth = TrueMarkPixels(*frame.value, w.solids[0]);
    ASSERT_EQ(truth.size(), 4u);
    for (const auto& p : truth) {
      EXPECT_LT((MarkCentroid(*frame.value, p) - p).norm(), tol)
          << "noise " << noise << " at " << p.transpose();
    }
  }
}

TEST(CameraTest, AMarkIsFiveMillimetresAcross) {
  const scene::Scene s = Block(0.0, 0.0);
  const world::Snapshot w = world::SnapshotAtRest(s);
  EmulatedCamera camera([&] { return w; }, s.devices.camera, s.Seed());
  const CameraFrame f = *camera.Capture().value;
  // Dark area around one mark times the ground sampling distance squared.
  const Eigen::Vector2d p = TrueMarkPixels(f, w.solids[0])[0];
  const double top = f.At(static_cast<int>(p.x()) + kWindowPx, static_cast<int>(p.y()));
  double dark = 0;
  for (int dv = -kWindowPx; dv <= kWindowPx; ++dv)
    for (int du = -kWindowPx; du <= kWindowPx; ++du)
      dark +=
          (top - f.At(static_cast<int>(p.x()) + du, static_cast<int>(p.y()) + dv)) / (top - 20.0);
  const double gsd_m = (1.0 - 0.04) / f.intrinsics.fx;  // metres per pixel on the top
  const double area = dark * gsd_m * gsd_m;
  EXPECT_NEAR(area, M_PI * std::pow(scene::kMarkDiameterM / 2, 2), 0.05 * area);
}

TEST(CameraTest, NoiseHasTheSetSpreadAndTheSeedReplays) {
  const scene::Scene s = Block(2.0, 0.7);
  const world::Snapshot w = world::SnapshotAtRest(s);
  EmulatedCamera a([&] { return w; }, s.devices.camera, 9),
      b([&] { return w; }, s.devices.camera, 9);
  const CameraFrame fa = *a.Capture().value, fb = *b.Capture().value, fa2 = *a.Capture().value;
  EXPECT_EQ(fa.grey, fb.grey);
  EXPECT_NE(fa.grey, fa2.grey);
  // A flat patch of the table, away from the block.
  double sum = 0, sum2 = 0;
  int n = 0;
  const Eigen::Vector2d c = fa.Project({-0.2, 0.2, 0.0});
  for (int v = -20; v < 20; ++v)
    for (int u = -20; u < 20; ++u) {
      const double g = fa.At(static_cast<int>(c.x()) + u, static_cast<int>(c.y()) + v);
      sum += g;
      sum2 += g * g;
      ++n;
    }
  const double sd = std::sqrt(sum2 / n - std::pow(sum / n, 2));
  EXPECT_NEAR(sd, 2.0, 0.3);  // plus 8-bit rounding (1/sqrt(12) DN) in quadrature
}

TEST(CameraTest, OccludedMarksStayHiddenFrameAfterFrame) {
  const scene::Scene s = Block(0.0, 0.0);
  const world::Snapshot w = world::SnapshotAtRest(s);
  EmulatedCamera camera([&] { return w; }, s.devices.camera, s.Seed());
  camera.set_faults({1.0, false});
  const CameraFrame f = *camera.Capture().value;
  for (const auto& p : TrueMarkPixels(f, w.solids[0]))
    EXPECT_GT(f.At(static_cast<int>(p.x()), static_cast<int>(p.y())), 150);
  camera.set_faults({0.5, false});
  const CameraFrame g1 = *camera.Capture().value, g2 = *camera.Capture().value;
  EXPECT_EQ(g1.grey, g2.grey) << "noise-free frames of a still scene are identical";
  camera.set_faults({0.0, true});
  EXPECT_FALSE(camera.Capture().ok());
}

TEST(CameraTest, HigherTopCoversWhatCarriesIt) {
  scene::Scene s = Block(0.0, 0.0);
  scene::SceneObject cup;
  cup.id = "cup";
  cup.on = "block";
  cup.shape = scene::Shape::Cylinder(0.02, 0.05);
  cup.pose = {0.05, -0.03, 0.0};
  cup.mass = 0.1;
  s.objects.push_back(cup);
  const world::Snapshot w = world::SnapshotAtRest(s);
  EmulatedCamera camera([&] { return w; }, s.devices.camera, s.Seed());
  const CameraFrame f = *camera.Capture().value;
  const Eigen::Vector2d centre = f.Project({0.05, -0.03, 0.09});
  const Eigen::Vector2d beside =
      f.Project({0.05 + 0.045 * std::cos(0.4), -0.03 + 0.045 * std::sin(0.4), 0.04});
  EXPECT_NE(f.At(static_cast<int>(centre.x()), static_cast<int>(centre.y())),
            f.At(static_cast<int>(beside.x()), static_cast<int>(beside.y())));
}

TEST(MarkersTest, AutoMarksLieOnTheFreeTopAndSpreadOut) {
  const std::string path = std::string(HV_SHARED_DIR) + "/scenes/stacked-blocks.json";
  if (!std::filesystem::exists(path)) GTEST_SKIP();
  const scene::Scene s = scene::LoadSceneFile(path);
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const auto marks = scene::MarkPositions(s, i);
    ASSERT_EQ(marks.size(), 4u) << s.objects[i].id;
    const Footprint top = s.objects[i].shape.FootprintAt({0, 0}, 0);
    for (std::size_t a = 0; a < marks.size(); ++a) {
      EXPECT_TRUE(top.Contains(marks[a], -scene::kMarkDiameterM / 2)) << "whole mark on the top";
      for (std::size_t b = 0; b < a; ++b) EXPECT_GT((marks[a] - marks[b]).norm(), 0.02);
    }
  }
  // The bottom block's marks avoid the upper block standing on it.
  const auto bottom = scene::MarkPositions(s, 0);
  const Footprint upper =
      s.objects[1].shape.FootprintAt({s.objects[1].pose.x, s.objects[1].pose.y}, 0);
  for (const auto& m : bottom)
    EXPECT_GT(SignedSeparation(Footprint::Disk(m, scene::kMarkDiameterM / 2), upper), 0);
}

}  // namespace
}  // namespace hv::devices
