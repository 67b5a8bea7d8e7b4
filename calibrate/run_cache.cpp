// SQLite implementation of the run cache: verified reads, claimed computations, atomic writes.
// SPDX-License-Identifier: MIT
#include "calibrate/run_cache.hpp"

#include <signal.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <thread>

#include "calibrate/fnv_hash.hpp"
#include "core/error.hpp"

namespace dem::calibrate {
namespace {

constexpr int kSchemaVersion = 1;
constexpr int kBusyTimeoutMs = 60000;          // a writer holds the lock for milliseconds
constexpr double kStaleClaimSeconds = 3600.0;  // no evaluation takes an hour

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string host_name() {
  char name[256] = {0};
  if (::gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

std::string checksum(const std::string& key, int format, const std::string& value) {
  return Fnv1a64()
      .update(key)
      .update("\n")
      .update(std::to_string(format))
      .update("\n")
      .update(value)
      .hex();
}

}  // namespace

struct RunCache::Impl {
  std::string path;
  int format = 0;
  sqlite3* db = nullptr;
  std::string owner;  // host:pid:nonce, unique per connection
  std::string host;
  CacheStats stats;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError("cache " + path + ": " + what +
                     (db ? std::string(" (") + sqlite3_errmsg(db) + ")" : ""));
  }

  // A prepared statement that finalises itself.
  struct Statement {
    sqlite3_stmt* s = nullptr;
    Impl* impl;
    Statement(Impl* owner_impl, const char* sql) : impl(owner_impl) {
      if (sqlite3_prepare_v2(impl->db, sql, -1, &s, nullptr) != SQLITE_OK) {
        impl->fail(std::string("cannot prepare \"") + sql + "\"");
      }
    }
    ~Statement() { sqlite3_finalize(s); }
    Statement& bind(int k, const std::string& text) {
      sqlite3_bind_text(s, k, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
      return *this;
    }
    Statement& bind(int k, double x) {
      sqlite3_bind_double(s, k, x);
      return *this;
    }
    Statement& bind(int k, long long x) {
      sqlite3_bind_int64(s, k, x);
      return *this;
    }
    bool step() {  // true when a row is available
      const int rc = sqlite3_step(s);
      if (rc == SQLITE_ROW) return true;
      if (rc == SQLITE_DONE) return false;
      impl->fail("statement failed");
    }
    std::string text(int column) const {
      const unsigned char* t = sqlite3_column_text(s, column);
      return t ? std::string(reinterpret_cast<const char*>(t),
                             static_cast<std::size_t>(sqlite3_column_bytes(s, column)))
               : std::string();
    }
    long long integer(int column) const { return sqlite3_column_int64(s, column); }
    double number(int column) const { return sqlite3_column_double(s, column); }
  };

  void exec(const char* sql) {
    char* message = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
      const std::string what = message ? message : "unknown error";
      sqlite3_free(message);
      throw InputError("cache " + path + ": \"" + sql + "\" failed: " + what);
    }
  }

  // Switching a file to WAL rewrites its header: SQLite takes a read lock, then upgrades it to
  // the write lock, and that upgrade fails with SQLITE_BUSY at once, without the busy handler,
  // while another connection holds the write lock (waiting with a lock held could deadlock). So
  // connections opening a new file together fail here despite busy_timeout; retry up to the same
  // timeout. WAL mode is stored in the file: once one connection has switched, the others'
  // pragma changes nothing.
  void enable_wal() {
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(kBusyTimeoutMs);
    auto pause = std::chrono::milliseconds(1);
    for (;;) {
      const int rc = sqlite3_exec(db, "PRAGMA journal_mode = WAL", nullptr, nullptr, nullptr);
      if (rc == SQLITE_OK) return;
      if ((rc & 0xff) != SQLITE_BUSY || std::chrono::steady_clock::now() > deadline) {
        fail("\"PRAGMA journal_mode = WAL\" failed");
      }
      std::this_thread::sleep_for(pause);
      pause = std::min(pause * 2, std::chrono::milliseconds(50));
    }
  }

  // BEGIN IMMEDIATE takes the write lock up front, so a read-then-write sequence cannot be
  // interleaved with another writer's; busy_timeout makes it wait rather than fail.
  struct Transaction {
    Impl* impl;
    bool done = false;
    explicit Transaction(Impl* i) : impl(i) { impl->exec("BEGIN IMMEDIATE"); }
    void commit() {
      impl->exec("COMMIT");
      done = true;
    }
    ~Transaction() {
      if (!done) sqlite3_exec(impl->db, "ROLLBACK", nullptr, nullptr, nullptr);
    }
  };

  // A row read back; nullopt if absent or damaged (then deleted).
  std::optional<std::string> read(const std::string& hash, const std::string& key) {
    std::string stored_key, value, sum;
    long long stored_format = 0;
    {
      Statement q(this, "SELECT key, format, value, checksum FROM runs WHERE hash = ?");
      q.bind(1, hash);
      if (!q.step()) return std::nullopt;
      stored_key = q.text(0);
      stored_format = q.integer(1);
      value = q.text(2);
      sum = q.text(3);
    }
    if (stored_key == key && stored_format == format &&
        sum == checksum(stored_key, static_cast<int>(stored_format), value)) {
      return value;
    }
    // A different key under the same hash (collision) is left alone unless it is itself
    // damaged; our own damaged or stale entry is removed so it gets recomputed.
    const bool is_intact = sum == checksum(stored_key, static_cast<int>(stored_format), value);
    if (stored_key == key || !is_intact || stored_format != format) {
      ++stats.corrupted;
      remove(hash);
    }
    return std::nullopt;
  }

  void remove(const std::string& hash) {
    Transaction t(this);
    Statement(this, "DELETE FROM runs WHERE hash = ?").bind(1, hash).step();
    t.commit();
  }

  bool is_stale(const std::string& claim_host, long long pid, double started) const {
    if (now_seconds() - started > kStaleClaimSeconds) return true;
    if (claim_host == host && pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 &&
        errno == ESRCH) {
      return true;  // the claiming process has died
    }
    return false;
  }

  enum class Claim { ours, taken, present };

  Claim claim(const std::string& hash, const std::string& key) {
    Transaction t(this);
    {
      // Present only if it is our key: a colliding key's entry is simply replaced by ours.
      Statement q(this, "SELECT key FROM runs WHERE hash = ?");
      q.bind(1, hash);
      if (q.step() && q.text(0) == key) return Claim::present;  // rolled back: nothing changed
    }
    {
      Statement q(this, "SELECT owner, host, pid, started FROM claims WHERE hash = ?");
      q.bind(1, hash);
      if (q.step() && q.text(0) != owner && !is_stale(q.text(1), q.integer(2), q.number(3))) {
        return Claim::taken;
      }
    }
    Statement(this,
              "INSERT OR REPLACE INTO claims (hash, owner, host, pid, started) "
              "VALUES (?, ?, ?, ?, ?)")
        .bind(1, hash)
        .bind(2, owner)
        .bind(3, host)
        .bind(4, static_cast<long long>(::getpid()))
        .bind(5, now_seconds())
        .step();
    t.commit();
    return Claim::ours;
  }

  void release(const std::string& hash) {
    Transaction t(this);
    Statement(this, "DELETE FROM claims WHERE hash = ? AND owner = ?")
        .bind(1, hash)
        .bind(2, owner)
        .step();
    t.commit();
  }

  void store(const std::string& hash, const CacheKey& key, const std::string& value) {
    Transaction t(this);
    Statement(this,
              "INSERT OR REPLACE INTO runs (hash, key, family, format, value, checksum, created) "
              "VALUES (?, ?, ?, ?, ?, ?, ?)")
        .bind(1, hash)
        .bind(2, key.text)
        .bind(3, fnv1a64_hex(key.family))
        .bind(4, static_cast<long long>(format))
        .bind(5, value)
        .bind(6, checksum(key.text, format, value))
        .bind(7, now_seconds())
        .step();
    Statement(this, "DELETE FROM claims WHERE hash = ?").bind(1, hash).step();
    t.commit();
  }
};

RunCache::RunCache(const std::string& path, int value_format) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.format = value_format;
  m.host = host_name();
  std::random_device entropy;
  m.owner = m.host + ":" + std::to_string(::getpid()) + ":" + std::to_string(entropy()) +
            std::to_string(entropy());
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!folder.empty()) std::filesystem::create_directories(folder, ec);
  if (ec) throw InputError("cache " + path + ": cannot create folder (" + ec.message() + ")");
  if (sqlite3_open_v2(path.c_str(), &m.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string what = m.db ? sqlite3_errmsg(m.db) : "out of memory";
    sqlite3_close(m.db);
    m.db = nullptr;
    throw InputError("cache " + path + ": cannot open (" + what + ")");
  }
  try {
    sqlite3_busy_timeout(m.db, kBusyTimeoutMs);
    // WAL: readers see a snapshot and never block the single writer; synchronous=NORMAL keeps
    // every commit atomic (a crash loses at most the last commits, never corrupts the file).
    m.enable_wal();
    m.exec("PRAGMA synchronous = NORMAL");
    Impl::Transaction t(&m);
    m.exec(
        "CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);"
        "CREATE TABLE IF NOT EXISTS runs (hash TEXT PRIMARY KEY, key TEXT NOT NULL,"
        " family TEXT NOT NULL, format INTEGER NOT NULL, value TEXT NOT NULL,"
        " checksum TEXT NOT NULL, created REAL NOT NULL);"
        "CREATE INDEX IF NOT EXISTS runs_by_family ON runs (family);"
        "CREATE TABLE IF NOT EXISTS claims (hash TEXT PRIMARY KEY, owner TEXT NOT NULL,"
        " host TEXT NOT NULL, pid INTEGER NOT NULL, started REAL NOT NULL);"
        "INSERT OR IGNORE INTO meta (name, value) VALUES ('format', 'dempc-run-cache');");
    Impl::Statement(&m, "INSERT OR IGNORE INTO meta (name, value) VALUES ('schema', ?)")
        .bind(1, std::to_string(kSchemaVersion))
        .step();
    std::string format, schema;
    {
      Impl::Statement q(&m, "SELECT value FROM meta WHERE name = 'format'");
      if (q.step()) format = q.text(0);
    }
    {
      Impl::Statement q(&m, "SELECT value FROM meta WHERE name = 'schema'");
      if (q.step()) schema = q.text(0);
    }
    if (format != "dempc-run-cache")
      m.fail("is not a dempc run cache (meta.format = \"" + format + "\")");
    if (schema != std::to_string(kSchemaVersion)) {
      m.fail("has schema " + schema + ", this dempc uses " + std::to_string(kSchemaVersion) +
             "; delete the file or choose another with --cache");
    }
    t.commit();
  } catch (...) {
    sqlite3_close(m.db);
    m.db = nullptr;
    throw;
  }
}

RunCache::~RunCache() {
  if (impl_ && impl_->db) sqlite3_close(impl_->db);
}

std::string RunCache::default_path() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && *xdg) return std::string(xdg) + "/dempc/runs.sqlite";
  const char* home = std::getenv("HOME");
  if (home && *home) return std::string(home) + "/.cache/dempc/runs.sqlite";
  return ".dempc-cache/runs.sqlite";
}

const std::string& RunCache::path() const { return impl_->path; }

std::string RunCache::folder() const {
  const std::filesystem::path folder = std::filesystem::path(impl_->path).parent_path();
  return folder.empty() ? std::string(".") : folder.string();
}

std::optional<std::string> RunCache::find(const CacheKey& key) {
  return impl_->read(fnv1a64_hex(key.text), key.text);
}

std::string RunCache::get_or_compute(const CacheKey& key,
                                     const std::function<std::string()>& compute,
                                     const std::function<bool(const std::string&)>& is_valid) {
  Impl& m = *impl_;
  const std::string hash = fnv1a64_hex(key.text);
  bool waited = false;
  auto pause = std::chrono::milliseconds(5);
  for (;;) {
    if (std::optional<std::string> value = m.read(hash, key.text)) {
      if (!is_valid || is_valid(*value)) {
        ++m.stats.hits;
        if (waited) ++m.stats.waits;
        return *value;
      }
      ++m.stats.corrupted;
      m.remove(hash);
    }
    switch (m.claim(hash, key.text)) {
      case Impl::Claim::present:
        continue;  // written since our read: read it (or find it damaged)
      case Impl::Claim::taken:
        waited = true;
        std::this_thread::sleep_for(pause);
        pause = std::min(pause * 2, std::chrono::milliseconds(100));
        continue;
      case Impl::Claim::ours:
        break;
    }
    std::string value;
    try {
      value = compute();
    } catch (...) {
      m.release(hash);
      throw;
    }
    m.store(hash, key, value);
    ++m.stats.misses;
    return value;
  }
}

std::vector<std::string> RunCache::family_values(const std::string& family) {
  Impl& m = *impl_;
  std::vector<std::pair<std::string, std::string>> rows;  // (hash, key)
  {
    Impl::Statement q(&m, "SELECT hash, key FROM runs WHERE family = ? ORDER BY created");
    q.bind(1, fnv1a64_hex(family));
    while (q.step()) rows.emplace_back(q.text(0), q.text(1));
  }
  std::vector<std::string> values;
  for (const auto& [hash, key] : rows) {
    if (std::optional<std::string> v = m.read(hash, key)) values.push_back(std::move(*v));
  }
  return values;
}

void RunCache::erase(const CacheKey& key) { impl_->remove(fnv1a64_hex(key.text)); }

std::size_t RunCache::size() {
  Impl::Statement q(impl_.get(), "SELECT COUNT(*) FROM runs");
  q.step();
  return static_cast<std::size_t>(q.integer(0));
}

const CacheStats& RunCache::stats() const { return impl_->stats; }

}  // namespace dem::calibrate
