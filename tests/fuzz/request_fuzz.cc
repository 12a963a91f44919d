// libFuzzer harness: the daemon's checks of a request as it comes off the
// wire (server/service/request_check), on requests whose every field is
// chosen by the fuzzer: any operation value, null or arbitrary strings
// (unterminated bytes are cut at the first NUL, as CDR strings are), any
// doubles (NaN, infinities), any flags and versions. A refusal must name
// what is wrong; an accepted push must have finite numbers in range.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "server/service/request_check.h"

namespace {

struct Bytes {
  const std::uint8_t* p;
  std::size_t n;
  template <class T>
  T Take() {
    T v{};
    const std::size_t k = n < sizeof v ? n : sizeof v;
    std::memcpy(&v, p, k);
    p += k, n -= k;
    return v;
  }
  // A string of up to 255 bytes, or null.
  bool TakeString(std::string* out) {
    const std::uint8_t len = Take<std::uint8_t>();
    if (len == 255) return false;
    const std::size_t k = n < len ? n : len;
    out->assign(reinterpret_cast<const char*>(p), k);
    p += k, n -= k;
    out->resize(std::strlen(out->c_str()));
    return true;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes b{data, size};
  std::string requester, scene, object;
  hv_msg_Request q;
  std::memset(&q, 0, sizeof q);
  q.id.requester = b.TakeString(&requester) ? requester.data() : nullptr;
  q.id.number = b.Take<std::int64_t>();
  const std::int32_t op = b.Take<std::int32_t>();  // as the wire puts it: any 32 bits
  std::memcpy(&q.op, &op, sizeof op);
  q.scene = b.TakeString(&scene) ? scene.data() : nullptr;
  q.object = b.TakeString(&object) ? object.data() : nullptr;
  q.has_direction = b.Take<std::uint8_t>() & 1;
  q.direction = {b.Take<double>(), b.Take<double>()};
  q.has_point = b.Take<std::uint8_t>() & 1;
  q.point = {b.Take<double>(), b.Take<double>(), b.Take<double>()};
  q.distance = b.Take<double>();
  q.version = b.Take<std::int64_t>();

  const auto refusal = hv::service::CheckRequest(q);
  if (refusal) {
    if (refusal->message.empty() || refusal->code == hv_msg_REPLY_OK) __builtin_trap();
    return 0;
  }
  if (std::strcmp(hv::service::OperationName(q.op), "?") == 0) __builtin_trap();
  if (q.op == hv_msg_OP_PUSH) {
    if (!q.object || !*q.object) __builtin_trap();
    if (!(std::isfinite(q.distance) && q.distance >= 0 && q.distance <= 0.2)) __builtin_trap();
    if (q.has_direction && !(std::isfinite(q.direction.x) && std::isfinite(q.direction.y)))
      __builtin_trap();
  }
  return 0;
}
