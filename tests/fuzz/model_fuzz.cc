// libFuzzer harness: the hv-model/1 reader and validator on any bytes, and
// every consumer of a valid model: the JSON writer (round trip), DOT, URDF
// and SDF. Only FormatError may come out of the reader.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "solver/core/format_error.h"
#include "solver/model/model_dot.h"
#include "solver/model/model_export.h"
#include "solver/model/model_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  hv::model::Model m;
  try {
    m = hv::model::ParseModel(text, "fuzz");
  } catch (const hv::FormatError&) {
    return 0;
  }
  const std::string again = hv::model::ModelToJsonText(m);
  if (hv::model::ParseModel(again, "rewritten") != m) __builtin_trap();
  (void)hv::model::ModelToDot(m);
  try {
    (void)hv::model::ModelToUrdf(m);
    (void)hv::model::ModelToSdf(m);
  } catch (const std::invalid_argument&) {
    // An object without a support arc cannot be exported: a clear refusal.
  }
  return 0;
}
