// libFuzzer harness: the hv-scene/1 reader and validator on any bytes. A bad
// document must end in a FormatError (naming the path and the rule), nothing
// else; a good one must survive a write and a second read unchanged.
#include <cstddef>
#include <cstdint>
#include <string>

#include "devices/scene/scene_json.h"
#include "solver/core/format_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hv::scene::Scene s;
  try {
    s = hv::scene::ParseScene(text, "fuzz");
  } catch (const hv::FormatError&) {
    return 0;
  }
  const std::string again = hv::scene::SceneToJsonText(s);
  const hv::scene::Scene back = hv::scene::ParseScene(again, "rewritten");  // must not throw
  if (hv::scene::SceneToJsonText(back) != again) __builtin_trap();
  return 0;
}
