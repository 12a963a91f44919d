#pragma once
// Every model version the daemon produced, in SQLite (WAL journal, so a
// crash loses at most the version being written). One row per (scene,
// version), the model as its hv-model/1 JSON text; read back through the
// same parser and validator as any model file.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "solver/core/result.h"
#include "solver/model/model.h"

struct sqlite3;

namespace hv::store {

struct ModelSummary {
  std::string scene;
  std::int64_t latest_version = 0;
  bool complete = false;  ///< of the latest version
  std::int64_t versions = 0;
};

/// A device job as the journal keeps it: written when it starts and when it
/// ends, so that a daemon killed in between finds it "running" at its next
/// start and reports it as interrupted.
struct JobRecord {
  std::int64_t row = 0;
  std::string requester;
  std::int64_t number = 0;
  std::string op;
  std::string state;  ///< running, done, failed, cancelled, interrupted
  std::string message;
  std::int64_t started_unix_s = 0;
};

class ModelStore {
 public:
  /// Opens or creates the store at `path` (its folder is created).
  static Result<std::unique_ptr<ModelStore>> Open(const std::string& path);
  ~ModelStore();
  ModelStore(const ModelStore&) = delete;
  ModelStore& operator=(const ModelStore&) = delete;

  /// Stores `model` as the next version of its scene (its `version` is
  /// replaced) and returns the stored model.
  Result<model::Model> Put(model::Model model);
  /// The given version of a scene, or its latest for 0; nullopt when absent.
  /// A stored row that no longer parses is a failure with the reason.
  Result<std::optional<model::Model>> Get(const std::string& scene, std::int64_t version = 0);
  Result<std::vector<ModelSummary>> List();

  /// The job journal. JobStarted returns the row to pass to JobEnded.
  Result<std::int64_t> JobStarted(const std::string& requester, std::int64_t number,
                                  const std::string& op);
  Result<bool> JobEnded(std::int64_t row, const std::string& state, const std::string& message);
  /// Jobs still marked running (their daemon died): marks them interrupted
  /// and returns them. Called once at start.
  Result<std::vector<JobRecord>> TakeInterrupted();
  const std::string& path() const { return path_; }

 private:
  ModelStore(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  sqlite3* db_;
  std::string path_;
};

/// Where models persist by default: $XDG_STATE_HOME/hv/models.sqlite, else
/// ~/.local/state/hv/models.sqlite.
std::string DefaultStorePath();

}  // namespace hv::store
