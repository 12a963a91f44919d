#include "tests/support/reference_models.h"

#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "devices/rig/emulated_rig.h"
#include "devices/scene/scene_json.h"
#include "server/jobs/explore_job.h"

namespace hv::testing {

scene::Scene ReferenceScene(const std::string& name) {
  return scene::LoadSceneFile(
      (std::filesystem::path(HV_SHARED_DIR) / "scenes" / (name + ".json")).string());
}

const model::Model& ExploredReference(const std::string& name) {
  static std::map<std::string, model::Model> cache;
  auto it = cache.find(name);
  if (it != cache.end()) return it->second;
  const scene::Scene s = ReferenceScene(name);
  devices::EmulatedRig rig(s);
  auto r = jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, s.name);
  EXPECT_TRUE(r.ok()) << r.error;
  return cache[name] = r.ok() ? r.value->model : model::Model{};
}

}  // namespace hv::testing
