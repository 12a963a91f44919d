#pragma once
// A reader of rt/hv/model and nothing else (docs/api.md): what a simulator
// needs, and all a `simulator` role may do. The latest version of every
// scene arrives at once (TRANSIENT_LOCAL), then each new one.

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "solver/model/model.h"

namespace hv::dds {

class ModelSubscriber {
 public:
  /// `dds_config`: Cyclone XML, or empty for Cyclone's own (CYCLONEDDS_URI).
  /// @throws DdsError.
  explicit ModelSubscriber(int domain, const std::string& dds_config = "");
  ~ModelSubscriber();
  ModelSubscriber(const ModelSubscriber&) = delete;
  ModelSubscriber& operator=(const ModelSubscriber&) = delete;

  /// The next model sample within `timeout`, or nullopt. A sample that breaks
  /// hv-model/1 is skipped; `last_rejection()` says why.
  std::optional<model::Model> Next(std::chrono::milliseconds timeout);
  const std::string& last_rejection() const { return rejection_; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::string rejection_;
};

}  // namespace hv::dds
