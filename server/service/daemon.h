#pragma once
// The hvd service over Cyclone DDS (docs/api.md): requests on
// rq/hv/commandRequest answered on rr/hv/commandReply, progress on
// rt/hv/progress, every stored model version on rt/hv/model (keyed by scene,
// the latest at once for late joiners). Device jobs (scene load, scan, push,
// explore) wait in a bounded queue and run one at a time on a worker thread,
// while reads (status, model get, model list) are answered at once; a job
// that finds the queue full is refused with the reason, never dropped.
// This class is the one place that turns exceptions into replies.

#include <atomic>
#include <memory>
#include <string>

#include "devices/scene/scene.h"

namespace hv::service {

struct DaemonOptions {
  int domain = 0;
  std::string store_path;  ///< SQLite file
  scene::Scene scene;      ///< what the emulators start on
  /// Cyclone configuration XML; empty: Cyclone's own (CYCLONEDDS_URI).
  std::string dds_config;
  /// Device jobs that may wait behind the running one; one more is refused.
  int queue_limit = 8;
  /// Seconds between progress heartbeats of the running and the queued jobs,
  /// so that their clients know the daemon is alive during a long stage.
  double heartbeat_s = 2.0;
};

class Daemon {
 public:
  /// @throws std::runtime_error (DDS, store) with the reason.
  explicit Daemon(const DaemonOptions& options);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  /// Serves until `stop` becomes true; then cancels the running job and the
  /// queued ones, answers each, and returns.
  void Run(const std::atomic<bool>& stop);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hv::service
