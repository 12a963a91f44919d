// The emulated range sensor: analytic ray casting lands on the surfaces,
// depths match the geometry, and noise, quantisation and dropout have the
// statistics the scene asks for.
#include "devices/range_sensor/range_sensor.h"

#include <cmath>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>
#include <unistd.h>

#include "devices/io/images.h"
#include "tests/support/random_scene.h"
#include "tests/support/truth.h"

namespace hv::devices {
namespace {

constexpr double kQuantumM = EmulatedRangeSensor::kDepthQuantumM;
constexpr double kTopHeightM = 0.8;  // StandardViewpoint("top")

scene::Scene SingleBlock(double noise_m, double dropout) {
  scene::Scene s;
  s.name = "single";
  scene::SceneObject o;
  o.id = "block";
  o.shape = scene::Shape::Box(0.12, 0.06, 0.04);
  o.mass = 0.25;
  s.objects = {o};
  s.devices.range_sensor.noise_m = noise_m;
  s.devices.range_sensor.dropout = dropout;
  s.seed = 3;
  return s;
}

using hv::testing::SignedDistanceToSolid;

TEST(RayCastTest, HitsLieOnSurfacesAndNothingIsCrossedBefore) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const world::Snapshot w = world::SnapshotAtRest(hv::testing::RandomScene(seed));
    const world::RayCaster caster(w);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector3d origin(u(rng) * 0.5, u(rng) * 0.5, 0.2 + std::abs(u(rng)) * 0.6);
      const Eigen::Vector3d target(u(rng) * 0.2, u(rng) * 0.2, std::abs(u(rng)) * 0.05);
      const Eigen::Vector3d dir = (target - origin).normalized();
      bool inside = false;
      for (const auto& s : w.solids) inside = inside || SignedDistanceToSolid(s, origin) < 0;
      if (inside) continue;
      const auto hit = caster.Cast(origin, dir);
      if (!hit) continue;
      ++hits;
      const Eigen::Vector3d p = origin + hit->distance * dir;
      if (hit->solid >= 0) {
        EXPECT_NEAR(SignedDistanceToSolid(w.solids[hit->solid], p), 0.0, 1e-9);
      } else {
        EXPECT_NEAR(p.z(), 0.0, 1e-12);
      }
      // Just short of the hit, the ray is outside every solid.
      const Eigen::Vector3d before = origin + (hit->distance - 1e-6) * dir;
      for (const auto& s : w.solids) EXPECT_GT(SignedDistanceToSolid(s, before), 0.0);
    }
  }
  EXPECT_GT(hits, 4000);
}

TEST(RangeSensorTest, NoiseFreeTopViewMeasuresTheGeometry) {
  const scene::Scene s = SingleBlock(0.0, 0.0);
  const world::Snapshot w = world::SnapshotAtRest(s);
  EmulatedRangeSensor sensor([&] { return w; }, s.devices.range_sensor, s.Seed());
  const auto r = sensor.Capture(*StandardViewpoint("top"));
  ASSERT_TRUE(r.ok()) << r.error;
  const RangeImage& img = *r.value;
  EXPECT_EQ(img.intrinsics.width, 512);
  EXPECT_EQ(img.intrinsics.height, 242);
  // The centre pixel sees the block's top, 0.04 m up.
  EXPECT_NEAR(img.At(256, 121), kTopHeightM - 0.04, kQuantumM / 2 + 1e-7);
  // Every return back-projects onto the floor or the block.
  for (int v = 0; v < img.intrinsics.height; ++v) {
    for (int u = 0; u < img.intrinsics.width; ++u) {
      if (!img.HasReturn(u, v)) continue;
      const Eigen::Vector3d p = img.WorldPoint(u, v);
      const double d = std::min(std::abs(p.z()), std::abs(SignedDistanceToSolid(w.solids[0], p)));
      ASSERT_LT(d, kQuantumM) << "pixel " << u << "," << v << " at " << p.transpose();
    }
  }
  // Beyond the 0.6 m table there is nothing to return (the view spans ~0.75 m).
  EXPECT_FALSE(img.HasReturn(0, 0));
  EXPECT_NEAR(
      img.ReturnFraction(),
      std::pow(0.6 / (2 * kTopHeightM * std::tan(0.5 * EmulatedRangeSensor::kFieldOfViewRad)), 2),
      0.01);
}

TEST(RangeSensorTest, UpperObjectOccludesWhatCarriesIt) {
  scene::Scene s = SingleBlock(0.0, 0.0);
  scene::SceneObject top;
  top.id = "top";
  top.on = "block";
  top.shape = scene::Shape::Cylinder(0.02, 0.03);
  top.mass = 0.1;
  s.objects.push_back(top);
  const world::Snapshot w = world::SnapshotAtRest(s);
  EmulatedRangeSensor sensor([&] { return w; }, s.devices.range_sensor, 1);
  const auto img = *sensor.Capture(*StandardViewpoint("top")).value;
  EXPECT_NEAR(img.At(256, 121), kTopHeightM - 0.07, kQuantumM / 2 + 1e-7);
}

TEST(RangeSensorTest, NoiseAndDropoutFollowTheSettings) {
  constexpr double kNoiseM = 0.001, kDropout = 0.2;
  const scene::Scene s = SingleBlock(kNoiseM, kDropout);
  const world::Snapshot w = world::SnapshotAtRest(s);
  EmulatedRangeSensor noisy([&] { return w; }, s.devices.range_sensor, s.Seed());
  EmulatedRangeSensor clean([&] { return w; }, SingleBlock(0.0, 0.0).devices.range_sensor,
                            s.Seed());
  const RangeImage a = *noisy.Capture(*StandardViewpoint("top")).value;
  const RangeImage b = *clean.Capture(*StandardViewpoint("top")).value;
  double sum2 = 0;
  int n = 0, table = 0, dropped = 0;
  for (int v = 0; v < 242; ++v) {
    for (int u = 0; u < 512; ++u) {
      if (!b.HasReturn(u, v)) continue;
      ++table;
      if (!a.HasReturn(u, v)) {
        ++dropped;
        continue;
      }
      const double e = a.At(u, v) - b.At(u, v);
      sum2 += e * e;
      ++n;
    }
  }
  const double p = static_cast<double>(dropped) / table;
  EXPECT_NEAR(p, kDropout, 4 * std::sqrt(kDropout * (1 - kDropout) / table));
  // Quantising both images adds about q^2/6 to the variance of the difference.
  const double expected = std::sqrt(kNoiseM * kNoiseM + kQuantumM * kQuantumM / 6);
  EXPECT_NEAR(std::sqrt(sum2 / n), expected, 0.03 * expected);
}

TEST(RangeSensorTest, SeedReplaysAndCapturesDiffer) {
  const scene::Scene s = SingleBlock(0.0005, 0.05);
  const world::Snapshot w = world::SnapshotAtRest(s);
  EmulatedRangeSensor one([&] { return w; }, s.devices.range_sensor, 5);
  EmulatedRangeSensor two([&] { return w; }, s.devices.range_sensor, 5);
  const auto a1 = one.Capture(*StandardViewpoint("front")).value->depth_m;
  const auto a2 = one.Capture(*StandardViewpoint("front")).value->depth_m;
  const auto b1 = two.Capture(*StandardViewpoint("front")).value->depth_m;
  EXPECT_EQ(a1, b1);
  EXPECT_NE(a1, a2);
}

TEST(RangeSensorTest, TimeoutFaultIsAResultWithAReason) {
  const scene::Scene s = SingleBlock(0.0, 0.0);
  const world::Snapshot w = world::SnapshotAtRest(s);
  EmulatedRangeSensor sensor([&] { return w; }, s.devices.range_sensor, 1);
  sensor.set_faults({0.0, true});
  const auto r = sensor.Capture(*StandardViewpoint("top"));
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("timeout"), std::string::npos);
}

TEST(RangeSensorTest, SideViewpointsLookAtTheTableCentre) {
  for (const char* name : {"top", "front", "rear", "left", "right"}) {
    const auto pose = StandardViewpoint(name);
    ASSERT_TRUE(pose) << name;
    const Eigen::Vector3d axis = pose->linear().col(2);
    const Eigen::Vector3d to_centre = (-pose->translation()).normalized();
    EXPECT_NEAR(axis.dot(to_centre), 1.0, 1e-12) << name;
    EXPECT_NEAR(pose->linear().determinant(), 1.0, 1e-12) << name;
  }
  EXPECT_FALSE(StandardViewpoint("below"));
}

TEST(RangePngTest, WriteThenReadKeepsEveryDepth) {
  const scene::Scene s = SingleBlock(0.0003, 0.1);
  const world::Snapshot w = world::SnapshotAtRest(s);
  EmulatedRangeSensor sensor([&] { return w; }, s.devices.range_sensor, 2);
  const RangeImage img = *sensor.Capture(*StandardViewpoint("left")).value;
  const auto path =
      std::filesystem::temp_directory_path() / ("hv_range_" + std::to_string(::getpid()) + ".png");
  WriteRangePng(img, path.string());
  RangeImage back;
  ReadRangePng(path.string(), &back);
  std::filesystem::remove(path);
  ASSERT_EQ(back.depth_m.size(), img.depth_m.size());
  for (std::size_t i = 0; i < img.depth_m.size(); ++i) {
    ASSERT_NEAR(back.depth_m[i], img.depth_m[i], 1e-6) << i;
  }
}

}  // namespace
}  // namespace hv::devices
