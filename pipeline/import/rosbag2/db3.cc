#include "pipeline/import/rosbag2/db3.h"

#include <sqlite3.h>

#include <map>
#include <memory>
#include <set>
#include <string>

#include "pipeline/core/error.h"

namespace semexp::import::rosbag2 {

namespace {

// A file: URI for `path`; characters URIs give meaning to are percent-encoded.
std::string FileUri(const fs::path& path) {
  std::string uri = "file:";
  for (const char c : fs::absolute(path).string()) {
    if (c == '%' || c == '?' || c == '#') {
      static const char* kHex = "0123456789ABCDEF";
      uri += '%';
      uri += kHex[(static_cast<unsigned char>(c) >> 4) & 15];
      uri += kHex[static_cast<unsigned char>(c) & 15];
    } else {
      uri += c;
    }
  }
  return uri + "?immutable=1";
}

struct DbCloser {
  void operator()(sqlite3* db) const { sqlite3_close(db); }
};
struct StmtCloser {
  void operator()(sqlite3_stmt* stmt) const { sqlite3_finalize(stmt); }
};
using DbPtr = std::unique_ptr<sqlite3, DbCloser>;
using StmtPtr = std::unique_ptr<sqlite3_stmt, StmtCloser>;

class Db3 {
 public:
  explicit Db3(const fs::path& path) : file_(path.string()) {
    Require(fs::is_regular_file(path), file_, "file", "no such file");
    sqlite3* raw = nullptr;
    const int rc = sqlite3_open_v2(FileUri(path).c_str(), &raw,
                                   SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    db_.reset(raw);
    if (rc != SQLITE_OK) Fail("open", rc);
  }

  StmtPtr Prepare(const std::string& sql) {
    sqlite3_stmt* raw = nullptr;
    const int rc = sqlite3_prepare_v2(db_.get(), sql.c_str(), -1, &raw, nullptr);
    StmtPtr stmt(raw);
    if (rc != SQLITE_OK) Fail(sql, rc);
    return stmt;
  }

  // SQLITE_ROW → true, SQLITE_DONE → false, anything else throws.
  bool Step(sqlite3_stmt* stmt, const std::string& what) {
    const int rc = sqlite3_step(stmt);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    Fail(what, rc);
  }

  std::set<std::string> Columns(const std::string& table) {
    std::set<std::string> columns;
    StmtPtr stmt = Prepare("PRAGMA table_info(" + table + ")");
    while (Step(stmt.get(), "PRAGMA table_info(" + table + ")")) {
      columns.insert(reinterpret_cast<const char*>(sqlite3_column_text(stmt.get(), 1)));
    }
    return columns;
  }

  void RequireColumns(const std::string& table, const std::set<std::string>& needed) {
    const std::set<std::string> have = Columns(table);
    for (const std::string& column : needed) {
      Require(have.count(column) > 0, file_, table + "." + column,
              have.empty() ? "no table '" + table + "'; not a rosbag2 .db3"
                           : "missing column; not a rosbag2 .db3");
    }
  }

  [[noreturn]] void Fail(const std::string& what, int rc) const {
    const char* message = db_ ? sqlite3_errmsg(db_.get()) : sqlite3_errstr(rc);
    throw Error(file_, what, std::string("SQLite: ") + message);
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
  DbPtr db_;
};

std::string ColumnText(sqlite3_stmt* stmt, int col) {
  const unsigned char* text = sqlite3_column_text(stmt, col);
  return text ? reinterpret_cast<const char*>(text) : "";
}

std::vector<std::pair<int64_t, TopicInfo>> ReadTopics(Db3& db) {
  // Older bags lack offered_qos_profiles and type_description_hash: only these three are needed.
  db.RequireColumns("topics", {"id", "name", "type", "serialization_format"});
  std::vector<std::pair<int64_t, TopicInfo>> topics;
  const std::string sql = "SELECT id, name, type, serialization_format FROM topics ORDER BY id";
  StmtPtr stmt = db.Prepare(sql);
  while (db.Step(stmt.get(), sql)) {
    TopicInfo topic{ColumnText(stmt.get(), 1), ColumnText(stmt.get(), 2),
                    ColumnText(stmt.get(), 3)};
    topics.emplace_back(sqlite3_column_int64(stmt.get(), 0), std::move(topic));
  }
  return topics;
}

}  // namespace

std::vector<TopicInfo> ReadDb3Topics(const fs::path& path) {
  Db3 db(path);
  std::vector<TopicInfo> topics;
  for (auto& [id, topic] : ReadTopics(db)) topics.push_back(std::move(topic));
  return topics;
}

void ReadDb3(const fs::path& path, const RawMessageFn& fn) {
  Db3 db(path);
  std::map<int64_t, TopicInfo> topics;
  for (auto& [id, topic] : ReadTopics(db)) topics[id] = std::move(topic);
  db.RequireColumns("messages", {"id", "topic_id", "timestamp", "data"});
  const std::string sql = "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id";
  StmtPtr stmt = db.Prepare(sql);
  while (db.Step(stmt.get(), sql)) {
    const int64_t topic_id = sqlite3_column_int64(stmt.get(), 0);
    const auto it = topics.find(topic_id);
    Require(it != topics.end(), db.file(), "messages.topic_id",
            "message of unknown topic id " + std::to_string(topic_id));
    const auto* bytes = static_cast<const uint8_t*>(sqlite3_column_blob(stmt.get(), 2));
    const int size = sqlite3_column_bytes(stmt.get(), 2);
    fn(it->second, sqlite3_column_int64(stmt.get(), 1),
       std::span<const uint8_t>(bytes, static_cast<size_t>(size)));
  }
}

}  // namespace semexp::import::rosbag2
