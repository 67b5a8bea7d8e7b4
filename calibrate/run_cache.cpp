// SQLite implementation of the run cache: verified reads, claimed computations, atomic writes.
// SPDX-License-Identifier: MIT
#include "calibrate/run_cache.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "calibrate/fnv_hash.hpp"
#include "core/error.hpp"
#include "core/io/process_identity.hpp"
#include "core/io/text_file.hpp"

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

// SQLite returns SQLITE_BUSY without calling the busy handler wherever waiting with a lock held
// could deadlock: the switch to WAL (a read lock upgraded to the write lock), a schema read
// while a peer converts a new file, WAL recovery after a crash. The peer may be any SQLite
// client, so every statement retries on busy, with a jittered backoff (1 ms doubling to 50 ms)
// up to the busy timeout.
bool is_busy(int rc) { return (rc & 0xff) == SQLITE_BUSY || (rc & 0xff) == SQLITE_LOCKED; }

class Backoff {
 public:
  Backoff()
      : deadline_(std::chrono::steady_clock::now() + std::chrono::milliseconds(kBusyTimeoutMs)) {}
  /// Sleeps before the next try; false once the busy timeout has passed.
  bool wait() {
    if (std::chrono::steady_clock::now() > deadline_) return false;
    thread_local std::minstd_rand jitter(
        static_cast<unsigned>(::getpid()) * 2654435761u +
        static_cast<unsigned>(std::hash<std::thread::id>()(std::this_thread::get_id())));
    std::this_thread::sleep_for(pause_ + std::chrono::microseconds(jitter() % 1000));
    pause_ = std::min(pause_ * 2, std::chrono::milliseconds(50));
    return true;
  }

 private:
  std::chrono::steady_clock::time_point deadline_;
  std::chrono::milliseconds pause_{1};
};

// Thrown inside a transaction whose statement met SQLITE_BUSY: SQLite then advises rolling the
// transaction back, so the whole transaction is retried (Impl::transact).
struct BusyInTransaction {};

// The first bytes of every SQLite 3 database file.
constexpr char kSqliteMagic[] = "SQLite format 3";  // followed by '\0': 16 bytes in all

// True if the file is absent, empty, or starts with (a prefix of) the SQLite header; false for
// anything else, devices and FIFOs included (never opened: reading /dev/zero looks like zeros,
// a FIFO would block).
bool looks_like_sqlite(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return true;  // sqlite3_open_v2 creates or names it
  if (S_ISDIR(info.st_mode)) return true;             // sqlite3_open_v2 refuses it by name
  if (!S_ISREG(info.st_mode)) return false;
  std::ifstream in(path, std::ios::binary);
  char head[16] = {0};
  in.read(head, sizeof head);
  const std::streamsize n = in.gcount();
  return std::memcmp(head, kSqliteMagic, static_cast<std::size_t>(n)) == 0;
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
  std::vector<std::string> notes;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError("cache " + path + ": " + what +
                     (db ? std::string(" (") + sqlite3_errmsg(db) + ")" : ""));
  }

  // A prepared statement that finalises itself.
  struct Statement {
    sqlite3_stmt* s = nullptr;
    Impl* impl;
    bool has_row = false;
    Statement(Impl* owner_impl, const char* sql) : impl(owner_impl) {
      Backoff backoff;
      for (;;) {
        const int rc = sqlite3_prepare_v2(impl->db, sql, -1, &s, nullptr);
        if (rc == SQLITE_OK) return;
        if (!is_busy(rc)) impl->fail(std::string("cannot prepare \"") + sql + "\"");
        impl->on_busy(backoff, sql);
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
      Backoff backoff;
      for (;;) {
        const int rc = sqlite3_step(s);
        if (rc == SQLITE_ROW) return has_row = true;
        if (rc == SQLITE_DONE) return false;
        // A query that has returned rows is never restarted (it would return them again).
        if (!is_busy(rc) || has_row) impl->fail("statement failed");
        sqlite3_reset(s);  // keeps the bindings
        impl->on_busy(backoff, sqlite3_sql(s));
      }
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

  // Outside a transaction a busy statement is simply retried; inside one, the transaction is
  // (BusyInTransaction). COMMIT is the exception SQLite documents: it may be retried as is.
  void on_busy(Backoff& backoff, const char* sql) {
    const bool is_in_transaction = sqlite3_get_autocommit(db) == 0;
    if (is_in_transaction && std::strcmp(sql, "COMMIT") != 0) throw BusyInTransaction{};
    if (!backoff.wait()) {
      fail(std::string("\"") + sql + "\" still busy after " +
           std::to_string(kBusyTimeoutMs / 1000) + " s");
    }
  }

  void exec(const char* sql) {
    Backoff backoff;
    for (;;) {
      char* message = nullptr;
      const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &message);
      const std::string what = message ? message : "unknown error";
      sqlite3_free(message);
      if (rc == SQLITE_OK) return;
      if (!is_busy(rc)) throw InputError("cache " + path + ": \"" + sql + "\" failed: " + what);
      on_busy(backoff, sql);
    }
  }

  // Runs body() in a BEGIN IMMEDIATE transaction and commits it. BEGIN IMMEDIATE takes the
  // write lock up front, so a read-then-write sequence cannot be interleaved with another
  // writer's; busy_timeout makes it wait rather than fail. A statement that is busy all the
  // same rolls the transaction back, and it is run again from the start.
  template <class Body>
  auto transact(Body&& body) -> decltype(body()) {
    Backoff backoff;
    for (;;) {
      exec("BEGIN IMMEDIATE");
      try {
        if constexpr (std::is_void_v<decltype(body())>) {
          body();
          exec("COMMIT");
          return;
        } else {
          auto result = body();
          exec("COMMIT");
          return result;
        }
      } catch (const BusyInTransaction&) {
        sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
        if (!backoff.wait()) fail("a transaction stayed busy for the whole busy timeout");
      } catch (...) {
        if (sqlite3_get_autocommit(db) == 0)
          sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
        throw;
      }
    }
  }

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
    transact([&] { Statement(this, "DELETE FROM runs WHERE hash = ?").bind(1, hash).step(); });
  }

  // A claim is stale when it is older than an hour, or when its process, on this machine, no
  // longer runs: it has exited, is a zombie (kill(pid, 0) succeeds on those, so that alone
  // would keep a killed child's claim alive until its parent reaps it), or its PID now names a
  // process with another start time or boot id (PID reuse). Claims from other hosts sharing
  // the file only age out.
  bool is_stale(const std::string& claim_host, const ProcessIdentity& claimant,
                double started) const {
    if (now_seconds() - started > kStaleClaimSeconds) return true;
    return claim_host == host && claimant.pid > 0 && !is_running(claimant);
  }

  enum class Claim { ours, taken, present };

  Claim claim(const std::string& hash, const std::string& key) {
    return transact([&] {
      {
        // Present only if it is our key: a colliding key's entry is simply replaced by ours.
        Statement q(this, "SELECT key FROM runs WHERE hash = ?");
        q.bind(1, hash);
        if (q.step() && q.text(0) == key) return Claim::present;  // nothing changed
      }
      {
        Statement q(this,
                    "SELECT owner, host, pid, started, start_ticks, boot_id FROM claims "
                    "WHERE hash = ?");
        q.bind(1, hash);
        if (q.step() && q.text(0) != owner) {
          const ProcessIdentity claimant{q.integer(2), q.integer(4), q.text(5)};
          if (!is_stale(q.text(1), claimant, q.number(3))) return Claim::taken;
        }
      }
      const ProcessIdentity self = this_process();
      Statement(this,
                "INSERT OR REPLACE INTO claims (hash, owner, host, pid, started, start_ticks, "
                "boot_id) VALUES (?, ?, ?, ?, ?, ?, ?)")
          .bind(1, hash)
          .bind(2, owner)
          .bind(3, host)
          .bind(4, self.pid)
          .bind(5, now_seconds())
          .bind(6, self.start_ticks)
          .bind(7, self.boot_id)
          .step();
      return Claim::ours;
    });
  }

  void release(const std::string& hash) {
    transact([&] {
      Statement(this, "DELETE FROM claims WHERE hash = ? AND owner = ?")
          .bind(1, hash)
          .bind(2, owner)
          .step();
    });
  }

  void store(const std::string& hash, const CacheKey& key, const std::string& value) {
    transact([&] {
      Statement(this,
                "INSERT OR REPLACE INTO runs (hash, key, family, format, value, checksum, "
                "created) VALUES (?, ?, ?, ?, ?, ?, ?)")
          .bind(1, hash)
          .bind(2, key.text)
          .bind(3, fnv1a64_hex(key.family))
          .bind(4, static_cast<long long>(format))
          .bind(5, value)
          .bind(6, checksum(key.text, format, value))
          .bind(7, now_seconds())
          .step();
      Statement(this, "DELETE FROM claims WHERE hash = ?").bind(1, hash).step();
    });
  }

  void close() {
    sqlite3_close(db);
    db = nullptr;
  }

  // What the file holds, looked at before anything is written to it, so that a database of
  // another program is refused untouched and a damaged cache is recognised.
  enum class Contents { cache, empty, foreign, damaged };

  Contents inspect(std::string& detail) {
    std::vector<std::string> tables;
    try {
      Statement q(this, "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
      while (q.step()) tables.push_back(q.text(0));
    } catch (const InputError& e) {
      const int rc = sqlite3_errcode(db) & 0xff;
      if (rc != SQLITE_CORRUPT && rc != SQLITE_NOTADB) throw;
      detail = sqlite3_errmsg(db);
      return Contents::damaged;
    }
    if (tables.empty()) return Contents::empty;
    if (std::find(tables.begin(), tables.end(), "meta") == tables.end()) {
      for (const std::string& t : tables) detail += (detail.empty() ? "" : ", ") + t;
      return Contents::foreign;
    }
    try {
      {
        Statement q(this, "SELECT value FROM meta WHERE name = 'format'");
        detail = q.step() ? q.text(0) : std::string();
      }
      if (detail != "dempc-run-cache") return Contents::foreign;
      Statement q(this, "PRAGMA quick_check");
      detail = q.step() ? q.text(0) : std::string("no answer");
      return detail == "ok" ? Contents::cache : Contents::damaged;
    } catch (const InputError&) {
      const int rc = sqlite3_errcode(db) & 0xff;
      if (rc != SQLITE_CORRUPT && rc != SQLITE_NOTADB) throw;
      detail = sqlite3_errmsg(db);
      return Contents::damaged;
    }
  }

  // Moves a damaged cache (and its WAL) aside, keeping it for inspection; a cache holds only
  // values that can be recomputed. The file is locked and checked to be the same one, so two
  // processes finding it damaged together move it once (the second one opens the new file).
  void quarantine(const std::string& why) {
    close();
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;  // already moved by another process
    ::flock(fd, LOCK_EX);
    struct stat held {
    }, now{};
    const bool is_same = ::fstat(fd, &held) == 0 && ::stat(path.c_str(), &now) == 0 &&
                         held.st_ino == now.st_ino && held.st_dev == now.st_dev;
    if (is_same) {
      const std::string aside =
          path + ".damaged-" + std::to_string(static_cast<long long>(now_seconds()));
      if (std::rename(path.c_str(), aside.c_str()) != 0) {
        ::close(fd);
        throw InputError("cache " + path + ": is damaged (" + why +
                         ") and cannot be moved aside (" + std::strerror(errno) +
                         "); delete it or choose another with --cache");
      }
      for (const char* side : {"-wal", "-shm"})
        std::rename((path + side).c_str(), (aside + side).c_str());
      notes.push_back("cache " + path + " was damaged (" + why + "): moved to " + aside +
                      "; starting an empty cache (its values are recomputed when needed)");
    }
    ::close(fd);
  }

  void open_file() {
    if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
        SQLITE_OK) {
      const std::string what = db ? sqlite3_errmsg(db) : "out of memory";
      close();
      throw InputError("cache " + path + ": cannot open (" + what + ")");
    }
    sqlite3_busy_timeout(db, kBusyTimeoutMs);
  }

  // The tables, created if absent. Columns added since schema 1 was first written (the claim's
  // start time and boot id) are added to older files; older programs name their columns and
  // leave the defaults.
  void create_schema() {
    transact([&] {
      exec(
          "CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);"
          "CREATE TABLE IF NOT EXISTS runs (hash TEXT PRIMARY KEY, key TEXT NOT NULL,"
          " family TEXT NOT NULL, format INTEGER NOT NULL, value TEXT NOT NULL,"
          " checksum TEXT NOT NULL, created REAL NOT NULL);"
          "CREATE INDEX IF NOT EXISTS runs_by_family ON runs (family);"
          "CREATE TABLE IF NOT EXISTS claims (hash TEXT PRIMARY KEY, owner TEXT NOT NULL,"
          " host TEXT NOT NULL, pid INTEGER NOT NULL, started REAL NOT NULL,"
          " start_ticks INTEGER NOT NULL DEFAULT 0, boot_id TEXT NOT NULL DEFAULT '');"
          "INSERT OR IGNORE INTO meta (name, value) VALUES ('format', 'dempc-run-cache');");
      bool has_start_ticks = false;
      {
        Statement q(this, "SELECT name FROM pragma_table_info('claims')");
        while (q.step()) has_start_ticks = has_start_ticks || q.text(0) == "start_ticks";
      }
      if (!has_start_ticks) {
        exec(
            "ALTER TABLE claims ADD COLUMN start_ticks INTEGER NOT NULL DEFAULT 0;"
            "ALTER TABLE claims ADD COLUMN boot_id TEXT NOT NULL DEFAULT ''");
      }
      Statement(this, "INSERT OR IGNORE INTO meta (name, value) VALUES ('schema', ?)")
          .bind(1, std::to_string(kSchemaVersion))
          .step();
      std::string file_format, schema;
      {
        Statement q(this, "SELECT value FROM meta WHERE name = 'format'");
        if (q.step()) file_format = q.text(0);
      }
      {
        Statement q(this, "SELECT value FROM meta WHERE name = 'schema'");
        if (q.step()) schema = q.text(0);
      }
      if (file_format != "dempc-run-cache")
        fail("is not a dempc run cache (meta.format = \"" + file_format + "\")");
      if (schema != std::to_string(kSchemaVersion)) {
        fail("has schema " + schema + ", this dempc uses " + std::to_string(kSchemaVersion) +
             "; delete the file or choose another with --cache");
      }
    });
  }

  void open() {
    for (int attempt = 0;; ++attempt) {
      if (!looks_like_sqlite(path)) {
        throw InputError("cache " + path +
                         ": is not an SQLite database (or not a regular file), so not a dempc run "
                         "cache; choose another file with --cache");
      }
      open_file();
      std::string detail;
      switch (inspect(detail)) {
        case Contents::foreign:
          fail("is an SQLite database of another program (" +
               (detail.empty() ? std::string("its meta.format is empty") : "tables: " + detail) +
               "), not a dempc run cache; choose another file with --cache");
        case Contents::damaged:
          if (attempt >= 2) fail("stays damaged after being moved aside (" + detail + ")");
          quarantine(detail);
          continue;
        case Contents::cache:
        case Contents::empty:
          break;
      }
      // WAL: readers see a snapshot and never block the single writer; synchronous=NORMAL keeps
      // every commit atomic (a crash loses at most the last commits, never corrupts the file).
      // The switch to WAL is the statement that meets SQLITE_BUSY without the busy handler
      // when peers open a new file together; exec() retries it. WAL mode is stored in the
      // file: once one connection has switched, the others' pragma changes nothing.
      exec("PRAGMA journal_mode = WAL");
      exec("PRAGMA synchronous = NORMAL");
      create_schema();
      return;
    }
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
  report_file_size_limit_as_error();  // a full disk or file-size limit is an error, not SIGXFSZ
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!folder.empty()) std::filesystem::create_directories(folder, ec);
  if (ec) throw InputError("cache " + path + ": cannot create folder (" + ec.message() + ")");
  try {
    m.open();
  } catch (...) {
    m.close();
    throw;
  }
  // Temporaries of writers killed before their rename (packings/<hash>.json.tmp.<pid>).
  const std::size_t removed = remove_orphaned_temporaries(
      ((folder.empty() ? std::filesystem::path(".") : folder) / "packings").string());
  if (removed > 0) {
    m.notes.push_back("cache " + path + ": removed " + std::to_string(removed) +
                      " temporary file(s) left by killed processes");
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

const std::vector<std::string>& RunCache::notes() const { return impl_->notes; }

}  // namespace dem::calibrate
