#pragma once
// The client side of the hvd service (docs/api.md): one participant, a
// request writer, reply and progress readers, a model reader for watching.
// Used by hvctl and the tests.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "solver/model/model.h"

namespace hv::dds {

enum class Op { kStatus, kSceneLoad, kScan, kPush, kExplore, kModelGet, kModelList, kCancel };
enum class Code { kOk, kInvalid, kNotFound, kBusy, kFailed, kCancelled, kNoDaemon };

struct Call {
  Op op = Op::kStatus;
  std::string scene;   ///< scene load: file; model get: scene name
  std::string object;  ///< push
  std::optional<Eigen::Vector2d> direction;
  std::optional<Eigen::Vector3d> point;
  double distance = 0.0;
  std::int64_t version = 0;
};

struct Summary {
  std::string scene;
  std::int64_t version = 0;
  bool complete = false;
  std::int64_t versions = 0;
};

struct Answer {
  Code code = Code::kNoDaemon;
  std::string message;
  std::optional<model::Model> model;
  std::vector<Summary> models;
  std::string state, scene;
};

class RpcClient {
 public:
  /// `dds_config`: Cyclone XML, or empty for Cyclone's own (CYCLONEDDS_URI).
  /// @throws DdsError.
  RpcClient(int domain, const std::string& dds_config = "");
  ~RpcClient();
  RpcClient(const RpcClient&) = delete;
  RpcClient& operator=(const RpcClient&) = delete;

  /// Sends and waits for the reply: up to `timeout` for a daemon to match
  /// and, once the request is out, up to `timeout` of silence (progress
  /// resets it when `patient`). `on_progress(fraction, stage)` sees progress.
  /// When `interrupted()` turns true, the daemon is asked to cancel this
  /// requester's jobs and the reply (normally CANCELLED) is still awaited.
  Answer Send(const Call& call, std::chrono::milliseconds timeout, bool patient = false,
              const std::function<void(double, const std::string&)>& on_progress = nullptr,
              const std::function<bool()>& interrupted = nullptr);

  /// Calls `on_model` for each model sample (the latest of every scene at
  /// once, then each new version) until it returns false or `stop()` is true.
  void Watch(const std::function<bool(const model::Model&)>& on_model,
             const std::function<bool()>& stop);

  const std::string& requester() const { return requester_; }

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
  std::string requester_;
  std::int64_t next_ = 1;
};

const char* CodeName(Code code);

}  // namespace hv::dds
