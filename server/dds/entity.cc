#include "server/dds/entity.h"

namespace hv::dds {

DdsError::DdsError(const std::string& what, dds_return_t rc)
    : std::runtime_error(what + ": " + dds_strretcode(-rc)), code_(rc) {}

dds_return_t Check(dds_return_t rc, const char* what) {
  if (rc < 0) throw DdsError(what, rc);
  return rc;
}

Entity::Entity(dds_entity_t handle, const char* what) : handle_(Check(handle, what)) {}

Entity::~Entity() { Reset(); }

Entity::Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    Reset();
    handle_ = other.handle_;
    other.handle_ = 0;
  }
  return *this;
}

void Entity::Reset() {
  // Deleting a child of an already deleted participant returns an error
  // that is harmless here: the entity is gone either way.
  if (handle_ > 0) dds_delete(handle_);
  handle_ = 0;
}

std::string LoopbackConfigXml() {
  return "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/>"
         "</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>"
         "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>64"
         "</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
         "</Domain></CycloneDDS>";
}

}  // namespace hv::dds
