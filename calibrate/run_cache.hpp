// Persistent store of DEM evaluations shared by every dempc process on the machine (SQLite).
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace dem::calibrate {

/// Identity of one cache entry.
struct CacheKey {
  /// Canonical string of everything that changes the value (inputs, options, code and format
  /// versions). Stored with the entry and compared on every read, so a hash collision or a
  /// truncated row is a miss, never a wrong answer.
  std::string text;
  /// Canonical string of the entry's family: the entries that differ only in the variables a
  /// search moves (for evaluations: everything but E* and K*). family_values() lists them, for
  /// inspection; no search reads them (a result must not depend on the cache's contents).
  std::string family;
};

/// Counts of one RunCache connection.
struct CacheStats {
  std::size_t hits = 0;       ///< values read from the store (including waited-for ones)
  std::size_t misses = 0;     ///< values computed by this connection and stored
  std::size_t waits = 0;      ///< hits that were computed by another process while we waited
  std::size_t corrupted = 0;  ///< entries found damaged or of another format, deleted, recomputed
};

/// A key-value store of evaluation results in one SQLite file.
///
/// Why SQLite: a calibration may run in several processes at once (two shells, a batch of
/// phases) that share one cache. SQLite gives atomic transactions (an entry is all there or not
/// there, even after a crash), WAL mode (readers never block the writer and see a consistent
/// snapshot) and busy_timeout (a writer waits for the lock instead of failing), all in one file
/// that Debian ships (libsqlite3-dev). One JSON file per entry with atomic rename would also be
/// atomic, but it has no transaction for "claim this key unless someone else has", which is what
/// keeps two processes from computing the same evaluation.
///
/// Each entry holds the key text, a value-format number and an FNV-1a checksum of both with the
/// value; an entry whose key text, format or checksum does not match is treated as absent,
/// deleted and recomputed. One connection per object; use one object per thread.
///
/// Every statement retries on SQLITE_BUSY for up to a minute, also where SQLite returns it
/// without waiting (the switch to WAL of a new file, a schema read during a peer's
/// conversion): the peer can be any SQLite client. Claims record the claimant's PID, start time
/// and boot id, so a killed claimant is recognised even as a zombie or under a reused PID.
class RunCache {
 public:
  /// Opens the store at `path`, creating its folders, the file and the tables as needed; sets
  /// WAL mode and a busy timeout. `value_format` is the format number of the values this program
  /// writes; entries of any other format are stale. A file that is an SQLite database but fails
  /// SQLite's quick_check (or cannot be read as one) is a damaged cache: it is moved aside to
  /// `path.damaged-<unix time>` and an empty cache is started (see notes()). Orphaned
  /// temporaries of killed writers in the cache folder and its packings/ are removed.
  /// @throws InputError naming the path if it cannot be opened, is not an SQLite file, is the
  /// database of another program (refused untouched), or has a schema of another version.
  RunCache(const std::string& path, int value_format);
  ~RunCache();
  RunCache(const RunCache&) = delete;
  RunCache& operator=(const RunCache&) = delete;

  /// $XDG_CACHE_HOME/dempc/runs.sqlite, else $HOME/.cache/dempc/runs.sqlite, else
  /// ./.dempc-cache/runs.sqlite.
  static std::string default_path();

  const std::string& path() const;
  /// The folder that holds the database; other cached files (packings) go next to it.
  std::string folder() const;

  /// The verified value stored under `key`, or nullopt. Damaged entries are deleted.
  std::optional<std::string> find(const CacheKey& key);

  /// The value under `key`: read from the store when present and accepted by `is_valid`,
  /// otherwise computed with `compute` and stored. The computation happens at most once across
  /// all connections to the file: a connection first claims the key in a transaction; others
  /// that want the same key wait for its result (a claim whose process has died, or older than
  /// an hour, is taken over). An exception from `compute` releases the claim and stores nothing.
  /// @param is_valid optional; a stored value it rejects counts as corrupted and is recomputed.
  std::string get_or_compute(const CacheKey& key, const std::function<std::string()>& compute,
                             const std::function<bool(const std::string&)>& is_valid = {});

  /// Verified values of every entry of the family `family` (see CacheKey::family).
  std::vector<std::string> family_values(const std::string& family);

  /// Removes the entry of `key`, if any.
  void erase(const CacheKey& key);

  /// Number of stored entries.
  std::size_t size();

  const CacheStats& stats() const;

  /// What opening the store repaired, one line each: a damaged file moved aside, temporaries of
  /// killed writers removed. For the caller to show as progress.
  const std::vector<std::string>& notes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dem::calibrate
