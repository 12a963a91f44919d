#pragma once
// The hvd service's topics and their QoS (docs/api.md), made in one place for
// the daemon and its clients alike.

#include "server/dds/entity.h"

namespace hv::dds {

enum class Channel {
  kModel,
  kRequest,
  kReply,
  kProgress,
  kRangeImage,
  kCameraFrame,
  kDeviceStatus
};

/// The topic of `channel` on `participant`.
Entity CreateTopic(dds_entity_t participant, Channel channel);

/// Its QoS (readers and writers alike); the caller deletes it.
///   model:    RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1 (the latest for late joiners)
///   request:  RELIABLE, VOLATILE, KEEP_LAST 64
///   reply:    RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 64 (a reader matching late still gets its
///   reply) progress: RELIABLE, VOLATILE, KEEP_LAST 16
dds_qos_t* CreateQos(Channel channel);

/// A reader or writer of `channel` on `topic`, with its QoS.
Entity CreateReader(dds_entity_t participant, const Entity& topic, Channel channel,
                    const dds_listener_t* listener = nullptr);
Entity CreateWriter(dds_entity_t participant, const Entity& topic, Channel channel);

}  // namespace hv::dds
