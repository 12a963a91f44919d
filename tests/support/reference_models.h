#pragma once
// Models explored from the reference scenes (../shared/scenes) by the real
// pipeline on the emulators, once per test program.

#include <string>

#include "devices/scene/scene.h"
#include "solver/model/model.h"

namespace hv::testing {

scene::Scene ReferenceScene(const std::string& name);
/// The explored model of a reference scene (cached; a failed explore fails the test).
const model::Model& ExploredReference(const std::string& name);

}  // namespace hv::testing
