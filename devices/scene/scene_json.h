#pragma once
// Reading, validating and writing hv-scene/1 files.

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "devices/scene/scene.h"

namespace hv::scene {

/// Parses and validates a scene document. `source` names it in errors.
/// @throws FormatError naming the source, the JSON path and the broken rule.
/// @param warnings when given, receives notes that do not make the file
///        invalid (unknown fields that are ignored).
Scene ParseScene(const std::string& text, const std::string& source,
                 std::vector<std::string>* warnings = nullptr);
Scene LoadSceneFile(const std::string& path, std::vector<std::string>* warnings = nullptr);

/// Checks every rule that spans objects (references, cycles, centres on their
/// parent's top face, overlaps) and every value range, on a scene built in
/// code as well as one read from a file. Paths name the objects by index.
/// @throws FormatError.
void ValidateScene(const Scene& scene, const std::string& source);

/// The complete document (every default written out), keys in spec order.
std::string SceneToJsonText(const Scene& scene);
/// Writes atomically (temporary file, then rename). @throws std::runtime_error.
void WriteSceneFile(const Scene& scene, const std::string& path);

}  // namespace hv::scene
