#pragma once
// A move-only owner of one Cyclone DDS entity (participant, topic, reader,
// writer, waitset, ...): deleted exactly once, when the owner goes.

#include <stdexcept>
#include <string>

#include <dds/dds.h>

namespace hv::dds {

/// Thrown when a DDS call fails; the message names the call and
/// dds_strretcode's reason.
class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& what, dds_return_t rc);
  dds_return_t code() const { return code_; }

 private:
  dds_return_t code_;
};

/// Throws DdsError when `rc` < 0; returns `rc` otherwise.
dds_return_t Check(dds_return_t rc, const char* what);

class Entity {
 public:
  Entity() = default;
  /// Takes ownership. @throws DdsError when `handle` is an error code.
  Entity(dds_entity_t handle, const char* what);
  ~Entity();
  Entity(Entity&& other) noexcept;
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t get() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }

 private:
  void Reset();
  dds_entity_t handle_ = 0;
};

/// Cyclone configuration for tests and single-host runs: loopback only,
/// unicast discovery to 127.0.0.1, room for 64 participants on one domain
/// (the default cap of 9 fails beyond 10 processes).
std::string LoopbackConfigXml();

}  // namespace hv::dds
