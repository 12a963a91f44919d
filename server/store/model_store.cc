#include "server/store/model_store.h"

#include <cstdlib>
#include <filesystem>

#include <sqlite3.h>

#include "solver/core/format_error.h"
#include "solver/model/model_json.h"

namespace hv::store {
namespace {

// A prepared statement, finalised when it goes.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) stmt_ = nullptr;
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  sqlite3_stmt* get() const { return stmt_; }
  explicit operator bool() const { return stmt_ != nullptr; }
  std::string error() const { return sqlite3_errmsg(db_); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

std::string Text(sqlite3_stmt* s, int col) {
  const unsigned char* t = sqlite3_column_text(s, col);
  return t ? reinterpret_cast<const char*>(t) : "";
}

}  // namespace

std::string DefaultStorePath() {
  namespace fs = std::filesystem;
  if (const char* x = std::getenv("XDG_STATE_HOME"); x && *x)
    return (fs::path(x) / "hv" / "models.sqlite").string();
  const char* home = std::getenv("HOME");
  return (fs::path(home && *home ? home : ".") / ".local" / "state" / "hv" / "models.sqlite")
      .string();
}

Result<std::unique_ptr<ModelStore>> ModelStore::Open(const std::string& path) {
  using R = Result<std::unique_ptr<ModelStore>>;
  std::error_code ec;
  const auto dir = std::filesystem::path(path).parent_path();
  if (!dir.empty()) std::filesystem::create_directories(dir, ec);
  if (ec) return R::Fail("store " + path + ": cannot create its folder: " + ec.message());
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) {
    const std::string why = db ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return R::Fail("store " + path + ": " + why);
  }
  std::unique_ptr<ModelStore> store(new ModelStore(db, path));
  char* err = nullptr;
  const char* schema =
      "PRAGMA journal_mode=WAL;"
      "PRAGMA synchronous=NORMAL;"
      "PRAGMA busy_timeout=2000;"
      "CREATE TABLE IF NOT EXISTS models ("
      "  scene TEXT NOT NULL, version INTEGER NOT NULL, complete INTEGER NOT NULL,"
      "  json TEXT NOT NULL, stored_unix_s INTEGER NOT NULL DEFAULT (strftime('%s','now')),"
      "  PRIMARY KEY (scene, version));"
      "CREATE TABLE IF NOT EXISTS jobs ("
      "  row INTEGER PRIMARY KEY AUTOINCREMENT, requester TEXT NOT NULL, number INTEGER NOT NULL,"
      "  op TEXT NOT NULL, state TEXT NOT NULL, message TEXT NOT NULL DEFAULT '',"
      "  started_unix_s INTEGER NOT NULL DEFAULT (strftime('%s','now')), ended_unix_s INTEGER);";
  if (sqlite3_exec(db, schema, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : "unknown error";
    sqlite3_free(err);
    return R::Fail("store " + path + ": " + why);
  }
  return R::Ok(std::move(store));
}

ModelStore::~ModelStore() { sqlite3_close(db_); }

Result<model::Model> ModelStore::Put(model::Model m) {
  using R = Result<model::Model>;
  // The next version and the insert in one transaction: versions never repeat.
  if (sqlite3_exec(db_, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr) != SQLITE_OK)
    return R::Fail("store: " + std::string(sqlite3_errmsg(db_)));
  auto rollback = [&](const std::string& why) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    return R::Fail("store: " + why);
  };
  {
    Statement q(db_, "SELECT COALESCE(MAX(version), 0) FROM models WHERE scene = ?");
    if (!q) return rollback(q.error());
    sqlite3_bind_text(q.get(), 1, m.scene.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(q.get()) != SQLITE_ROW) return rollback(q.error());
    m.version = sqlite3_column_int64(q.get(), 0) + 1;
  }
  const std::string json = model::ModelToJsonText(m, -1);
  Statement ins(db_, "INSERT INTO models (scene, version, complete, json) VALUES (?, ?, ?, ?)");
  if (!ins) return rollback(ins.error());
  sqlite3_bind_text(ins.get(), 1, m.scene.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(ins.get(), 2, m.version);
  sqlite3_bind_int(ins.get(), 3, m.complete ? 1 : 0);
  sqlite3_bind_text(ins.get(), 4, json.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(ins.get()) != SQLITE_DONE) return rollback(ins.error());
  if (sqlite3_exec(db_, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK)
    return rollback(sqlite3_errmsg(db_));
  return R::Ok(std::move(m));
}

Result<std::optional<model::Model>> ModelStore::Get(const std::string& scene,
                                                    std::int64_t version) {
  using R = Result<std::optional<model::Model>>;
  Statement q(db_, version > 0
                       ? "SELECT json, version FROM models WHERE scene = ? AND version = ?"
                       : "SELECT json, version FROM models WHERE scene = ? ORDER BY version DESC "
                         "LIMIT 1");
  if (!q) return R::Fail("store: " + q.error());
  sqlite3_bind_text(q.get(), 1, scene.c_str(), -1, SQLITE_TRANSIENT);
  if (version > 0) sqlite3_bind_int64(q.get(), 2, version);
  const int rc = sqlite3_step(q.get());
  if (rc == SQLITE_DONE) return R::Ok(std::nullopt);
  if (rc != SQLITE_ROW) return R::Fail("store: " + q.error());
  const std::string source =
      path_ + " (" + scene + " v" + std::to_string(sqlite3_column_int64(q.get(), 1)) + ")";
  try {
    return R::Ok(model::ParseModel(Text(q.get(), 0), source));
  } catch (const FormatError& e) {
    return R::Fail(std::string("store: a stored model does not parse: ") + e.what());
  }
}

Result<std::vector<ModelSummary>> ModelStore::List() {
  using R = Result<std::vector<ModelSummary>>;
  Statement q(db_,
              "SELECT m.scene, m.version, m.complete, c.n FROM models m JOIN "
              "(SELECT scene, MAX(version) AS v, COUNT(*) AS n FROM models GROUP BY scene) c "
              "ON m.scene = c.scene AND m.version = c.v ORDER BY m.scene");
  if (!q) return R::Fail("store: " + q.error());
  std::vector<ModelSummary> out;
  int rc;
  while ((rc = sqlite3_step(q.get())) == SQLITE_ROW) {
    out.push_back({Text(q.get(), 0), sqlite3_column_int64(q.get(), 1),
                   sqlite3_column_int(q.get(), 2) != 0, sqlite3_column_int64(q.get(), 3)});
  }
  if (rc != SQLITE_DONE) return R::Fail("store: " + q.error());
  return R::Ok(std::move(out));
}

Result<std::int64_t> ModelStore::JobStarted(const std::string& requester, std::int64_t number,
                                            const std::string& op) {
  using R = Result<std::int64_t>;
  Statement q(db_, "INSERT INTO jobs (requester, number, op, state) VALUES (?, ?, ?, 'running')");
  if (!q) return R::Fail("store: " + q.error());
  sqlite3_bind_text(q.get(), 1, requester.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(q.get(), 2, number);
  sqlite3_bind_text(q.get(), 3, op.c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(q.get()) != SQLITE_DONE) return R::Fail("store: " + q.error());
  return R::Ok(sqlite3_last_insert_rowid(db_));
}

Result<bool> ModelStore::JobEnded(std::int64_t row, const std::string& state,
                                  const std::string& message) {
  using R = Result<bool>;
  Statement q(db_,
              "UPDATE jobs SET state = ?, message = ?, ended_unix_s = strftime('%s','now') "
              "WHERE row = ?");
  if (!q) return R::Fail("store: " + q.error());
  sqlite3_bind_text(q.get(), 1, state.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(q.get(), 2, message.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int64(q.get(), 3, row);
  if (sqlite3_step(q.get()) != SQLITE_DONE) return R::Fail("store: " + q.error());
  return R::Ok(sqlite3_changes(db_) == 1);
}

Result<std::vector<JobRecord>> ModelStore::TakeInterrupted() {
  using R = Result<std::vector<JobRecord>>;
  std::vector<JobRecord> out;
  {
    Statement q(db_,
                "SELECT row, requester, number, op, started_unix_s FROM jobs "
                "WHERE state = 'running' ORDER BY row");
    if (!q) return R::Fail("store: " + q.error());
    int rc;
    while ((rc = sqlite3_step(q.get())) == SQLITE_ROW) {
      JobRecord j;
      j.row = sqlite3_column_int64(q.get(), 0);
      j.requester = Text(q.get(), 1);
      j.number = sqlite3_column_int64(q.get(), 2);
      j.op = Text(q.get(), 3);
      j.state = "interrupted";
      j.message = "hvd stopped while it ran (killed or crashed)";
      j.started_unix_s = sqlite3_column_int64(q.get(), 4);
      out.push_back(j);
    }
    if (rc != SQLITE_DONE) return R::Fail("store: " + q.error());
  }
  for (const auto& j : out) {
    auto ended = JobEnded(j.row, j.state, j.message);
    if (!ended.ok()) return R::Fail(ended.error);
  }
  return R::Ok(std::move(out));
}

}  // namespace hv::store
