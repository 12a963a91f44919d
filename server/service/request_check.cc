#include "server/service/request_check.h"

#include <cmath>
#include <cstdint>
#include <cstring>

namespace hv::service {
namespace {

constexpr std::size_t kMaxText = 4096;  // a file path or an object id, not a document

bool Finite(double v) { return std::isfinite(v); }

std::optional<Refusal> Invalid(const std::string& message) {
  return Refusal{hv_msg_REPLY_INVALID, message};
}

}  // namespace

const char* OperationName(hv_msg_Operation op) {
  switch (op) {
    case hv_msg_OP_STATUS:
      return "status";
    case hv_msg_OP_SCENE_LOAD:
      return "scene load";
    case hv_msg_OP_SCAN:
      return "scan";
    case hv_msg_OP_PUSH:
      return "push";
    case hv_msg_OP_EXPLORE:
      return "explore";
    case hv_msg_OP_MODEL_GET:
      return "model get";
    case hv_msg_OP_MODEL_LIST:
      return "model list";
    case hv_msg_OP_CANCEL:
      return "cancel";
  }
  return "?";
}

std::optional<Refusal> CheckRequest(const hv_msg_Request& q) {
  // The wire may carry any 32-bit value in the enum's place, and loading one
  // the enum cannot hold is undefined: the bits are read as an integer first.
  std::int32_t op = 0;
  static_assert(sizeof op == sizeof q.op, "an IDL enum is 32 bits");
  std::memcpy(&op, &q.op, sizeof op);
  if (op < hv_msg_OP_STATUS || op > hv_msg_OP_CANCEL || std::strcmp(OperationName(q.op), "?") == 0)
    return Invalid("op: unknown operation " + std::to_string(op));
  for (const char* text : {q.id.requester, q.scene, q.object})
    if (text && std::strlen(text) > kMaxText)
      return Invalid("a text field is longer than " + std::to_string(kMaxText) + " bytes");
  const std::string scene = q.scene ? q.scene : "";
  const std::string object = q.object ? q.object : "";
  switch (q.op) {
    case hv_msg_OP_PUSH:
      if (object.empty()) return Invalid("object: which object to push is missing");
      if (q.has_direction && !(Finite(q.direction.x) && Finite(q.direction.y) &&
                               std::hypot(q.direction.x, q.direction.y) > 1e-9))
        return Invalid("direction: must be finite and not zero");
      if (q.has_point && !(Finite(q.point.x) && Finite(q.point.y) && Finite(q.point.z)))
        return Invalid("point: must be finite");
      if (!(Finite(q.distance) && q.distance >= 0 && q.distance <= 0.2))
        return Invalid("distance: must be in [0, 0.2] m (0: default)");
      return std::nullopt;
    case hv_msg_OP_SCENE_LOAD:
      if (scene.empty()) return Invalid("scene: the scene file path is empty");
      return std::nullopt;
    case hv_msg_OP_MODEL_GET:
      if (q.version < 0)
        return Invalid("version: must be 0 (the latest) or positive, got " +
                       std::to_string(static_cast<long long>(q.version)));
      return std::nullopt;
    default:
      return std::nullopt;
  }
}

}  // namespace hv::service
