// The SQLite run cache: verified reads, damaged and stale entries, and concurrent writers.
// SPDX-License-Identifier: MIT
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "calibrate/fnv_hash.hpp"
#include "calibrate/run_cache.hpp"
#include "calibrate_fixtures.hpp"
#include "core/error.hpp"
#include "core/io/process_identity.hpp"

using dem::calibrate::CacheKey;
using dem::calibrate::RunCache;
using dem::calibrate::testing::ScratchFolder;

namespace {

CacheKey key(int k) { return {"test-key " + std::to_string(k), "test-family"}; }

// Runs one SQL statement on the cache file behind the cache's back (a damaged disk, an old
// program version).
void tamper(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open(path.c_str(), &db) == SQLITE_OK);
  sqlite3_busy_timeout(db, 10000);
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  INFO((message ? message : ""));
  sqlite3_free(message);
  sqlite3_close(db);
  REQUIRE(rc == SQLITE_OK);
}

}  // namespace

TEST_CASE("FNV-1a 64 matches its published test vectors", "[calibrate][cache]") {
  CHECK(dem::calibrate::fnv1a64_hex("") == "cbf29ce484222325");
  CHECK(dem::calibrate::fnv1a64_hex("a") == "af63dc4c8601ec8c");
  CHECK(dem::calibrate::fnv1a64_hex("foobar") == "85944171f73967e8");
  CHECK(dem::calibrate::exact(0.5) == "0x1p-1");
}

TEST_CASE("A stored value is returned unchanged and not recomputed", "[calibrate][cache]") {
  ScratchFolder dir;
  const std::string path = dir.file("sub/folder/runs.sqlite");  // folders are created
  int computed = 0;
  const std::string value = "{\"nu\": 0.20598012345678901}";
  {
    RunCache cache(path, 1);
    CHECK(cache.get_or_compute(key(1), [&] {
      ++computed;
      return value;
    }) == value);
    CHECK(cache.stats().misses == 1);
  }
  RunCache cache(path, 1);  // another connection, as in a later process
  CHECK(cache.get_or_compute(key(1), [&] {
    ++computed;
    return std::string("other");
  }) == value);
  CHECK(computed == 1);
  CHECK(cache.stats().hits == 1);
  CHECK(cache.find(key(1)).value() == value);
  CHECK_FALSE(cache.find(key(2)).has_value());
  CHECK(cache.size() == 1);
  CHECK(cache.family_values("test-family") == std::vector<std::string>{value});
  CHECK(cache.family_values("other-family").empty());
}

TEST_CASE("A damaged, foreign or old-format entry is detected, recomputed and replaced",
          "[calibrate][cache]") {
  ScratchFolder dir;
  const std::string path = dir.file("runs.sqlite");
  const std::string hash = dem::calibrate::fnv1a64_hex(key(1).text);
  auto fill = [&] {
    RunCache cache(path, 1);
    cache.erase(key(1));
    cache.get_or_compute(key(1), [] { return std::string("good"); });
  };
  auto reread = [&](int format) {
    RunCache cache(path, format);
    int computed = 0;
    const std::string v = cache.get_or_compute(key(1), [&] {
      ++computed;
      return std::string("fresh");
    });
    CHECK(computed == 1);
    CHECK(v == "fresh");
    CHECK(cache.stats().corrupted == 1);
    CHECK(cache.find(key(1)).value() == "fresh");  // replaced
  };
  SECTION("value bytes changed on disk") {
    fill();
    tamper(path, "UPDATE runs SET value = 'goad' WHERE hash = '" + hash + "'");
    reread(1);
  }
  SECTION("checksum damaged") {
    fill();
    tamper(path, "UPDATE runs SET checksum = '0000000000000000' WHERE hash = '" + hash + "'");
    reread(1);
  }
  SECTION("another key stored under the same hash (a collision) is never returned") {
    fill();
    tamper(path, "UPDATE runs SET key = 'another key' WHERE hash = '" + hash + "'");
    RunCache cache(path, 1);
    CHECK_FALSE(cache.find(key(1)).has_value());
    CHECK(cache.get_or_compute(key(1), [] { return std::string("mine"); }) == "mine");
  }
  SECTION("written by a program of another value format") {
    fill();
    reread(2);
  }
  SECTION("rejected by the reader's own validation") {
    fill();
    RunCache cache(path, 1);
    int computed = 0;
    auto is_valid = [](const std::string& v) { return v != "good"; };
    CHECK(cache.get_or_compute(
              key(1),
              [&] {
                ++computed;
                return std::string("better");
              },
              is_valid) == "better");
    CHECK(computed == 1);
    CHECK(cache.stats().corrupted == 1);
  }
}

TEST_CASE("A failed computation stores nothing and frees the key", "[calibrate][cache]") {
  ScratchFolder dir;
  RunCache cache(dir.file("runs.sqlite"), 1);
  CHECK_THROWS_AS(
      cache.get_or_compute(key(1), []() -> std::string { throw dem::NumericalError("no"); }),
      dem::NumericalError);
  CHECK(cache.size() == 0);
  CHECK(cache.get_or_compute(key(1), [] { return std::string("ok"); }) == "ok");  // no deadlock
}

TEST_CASE("A claim left by a dead process is taken over", "[calibrate][cache]") {
  ScratchFolder dir;
  const std::string path = dir.file("runs.sqlite");
  { RunCache create(path, 1); }
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // its pid is now free: a claimant that died mid-computation
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  tamper(path, "INSERT INTO claims (hash, owner, host, pid, started) VALUES ('" +
                   dem::calibrate::fnv1a64_hex(key(1).text) + "', 'dead', '" + host + "', " +
                   std::to_string(child) + ", " +
                   std::to_string(std::chrono::duration<double>(
                                      std::chrono::system_clock::now().time_since_epoch())
                                      .count()) +
                   ")");
  RunCache cache(path, 1);
  CHECK(cache.get_or_compute(key(1), [] { return std::string("ok"); }) == "ok");
}

TEST_CASE("A file that is not a run cache is refused with its path", "[calibrate][cache][errors]") {
  ScratchFolder dir;
  const std::string path = dir.file("runs.sqlite");
  std::ofstream(path) << "this is not a database, just text that is long enough to be read\n";
  try {
    RunCache cache(path, 1);
    FAIL("opened a text file as a cache");
  } catch (const dem::InputError& e) {
    CHECK(std::string(e.what()).find(path) != std::string::npos);
  }
  CHECK_THROWS_AS(RunCache(path, 1), dem::InputError);
}

TEST_CASE("Two threads with their own connections compute each key once",
          "[calibrate][cache][concurrency]") {
  // Catch2 v2 assertions are not thread-safe and an exception escaping a thread terminates the
  // process, so the workers only record what they saw; the main thread asserts.
  ScratchFolder dir;
  const std::string path = dir.file("runs.sqlite");
  std::atomic<int> computed{0};
  constexpr int kThreads = 3;
  std::vector<std::string> wrong[kThreads];  // "key: value" of each value that did not match
  std::string error[kThreads];               // what() of an exception, if any
  auto worker = [&](int t, int offset) {
    try {
      RunCache cache(path, 1);
      for (int k = 0; k < 12; ++k) {
        const int id = (k + offset) % 12;  // the threads meet on every key
        const std::string v = cache.get_or_compute(key(id), [&] {
          ++computed;
          std::this_thread::sleep_for(std::chrono::milliseconds(5));
          return "value " + std::to_string(id);
        });
        if (v != "value " + std::to_string(id)) wrong[t].push_back(std::to_string(id) + ": " + v);
      }
    } catch (const std::exception& e) {
      error[t] = e.what();
    } catch (...) {
      error[t] = "unknown exception";
    }
  };
  std::thread a(worker, 0, 0), b(worker, 1, 0), c(worker, 2, 6);
  a.join();
  b.join();
  c.join();
  for (int t = 0; t < kThreads; ++t) {
    INFO("thread " << t);
    CHECK(error[t].empty());
    CHECK(wrong[t].empty());
  }
  CHECK(computed == 12);
  CHECK(RunCache(path, 1).size() == 12);
}

namespace {

// Another SQLite client holds BEGIN IMMEDIATE on `path` for `hold`, while this thread opens the
// cache there and stores one key; returns the error that escaped, "" if none.
std::string open_while_peer_holds_write_lock(const std::string& path,
                                             std::chrono::milliseconds hold) {
  sqlite3* peer = nullptr;
  REQUIRE(sqlite3_open(path.c_str(), &peer) == SQLITE_OK);
  REQUIRE(sqlite3_exec(peer, "BEGIN IMMEDIATE", nullptr, nullptr, nullptr) == SQLITE_OK);
  std::thread release([peer, hold] {
    std::this_thread::sleep_for(hold);
    sqlite3_exec(peer, "COMMIT", nullptr, nullptr, nullptr);
  });
  std::string error;
  try {
    RunCache cache(path, 1);
    CHECK(cache.get_or_compute(key(1), [] { return std::string("one"); }) == "one");
  } catch (const std::exception& e) {
    error = e.what();
  }
  release.join();
  sqlite3_close(peer);
  return error;
}

}  // namespace

TEST_CASE("Opening a cache waits for a writer that blocks the switch to WAL",
          "[calibrate][cache][concurrency]") {
  // The switch to WAL takes a read lock and then upgrades it to a write lock; SQLite fails that
  // upgrade at once (no busy handler) while another connection holds the write lock, which is
  // what connections opening a new cache together run into. Hold the write lock of a
  // rollback-journal cache for a while.
  ScratchFolder dir;
  const std::string path = dir.file("runs.sqlite");
  { RunCache create(path, 1); }
  tamper(path, "PRAGMA journal_mode = DELETE");
  CHECK(open_while_peer_holds_write_lock(path, std::chrono::milliseconds(200)) == "");
}

TEST_CASE("Two processes writing one cache compute each key once",
          "[calibrate][cache][concurrency]") {
  // fork(): the children use only the cache (no OpenMP), each logs the keys it computed to its
  // own file; together they must have computed every key exactly once.
  ScratchFolder dir;
  const std::string path = dir.file("runs.sqlite");
  { RunCache create(path, 1); }
  constexpr int kKeys = 16;
  pid_t children[2];
  for (int c = 0; c < 2; ++c) {
    children[c] = ::fork();
    REQUIRE(children[c] >= 0);
    if (children[c] == 0) {
      int status = 0;
      try {
        RunCache cache(path, 1);
        std::ofstream log(dir.file("computed." + std::to_string(c)));
        for (int k = 0; k < kKeys; ++k) {
          const int id = c == 0 ? k : kKeys - 1 - k;
          const std::string v = cache.get_or_compute(key(id), [&] {
            log << id << "\n" << std::flush;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
            return "value " + std::to_string(id);
          });
          if (v != "value " + std::to_string(id)) status = 2;
        }
      } catch (...) {
        status = 1;
      }
      ::_exit(status);
    }
  }
  for (pid_t child : children) {
    int status = -1;
    ::waitpid(child, &status, 0);
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
  }
  std::vector<int> count(kKeys, 0);
  for (int c = 0; c < 2; ++c) {
    std::ifstream log(dir.file("computed." + std::to_string(c)));
    for (int id; log >> id;) ++count.at(id);
  }
  for (int id = 0; id < kKeys; ++id) {
    INFO("key " << id);
    CHECK(count[id] == 1);
  }
  CHECK(RunCache(path, 1).size() == kKeys);
}

namespace {

// Inserts a claim on key(1) for process `pid` (with start time `start_ticks`, 0 = unknown).
void claim_for(const std::string& path, long long pid, long long start_ticks) {
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  tamper(path,
         "INSERT INTO claims (hash, owner, host, pid, started, start_ticks, boot_id) VALUES ('" +
             dem::calibrate::fnv1a64_hex(key(1).text) + "', 'other', '" + host + "', " +
             std::to_string(pid) + ", " +
             std::to_string(
                 std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
                     .count()) +
             ", " + std::to_string(start_ticks) + ", '')");
}

}  // namespace

TEST_CASE("A claim of a killed child not yet reaped (a zombie) is taken over at once",
          "[calibrate][cache][kill]") {
  ScratchFolder dir;
  const std::string path = dir.file("runs.sqlite");
  { RunCache create(path, 1); }
  const pid_t child = ::fork();
  if (child == 0) ::pause();
  ::kill(child, SIGKILL);
  for (int k = 0; k < 500; ++k) {  // until the kernel shows it as a zombie
    std::ifstream stat("/proc/" + std::to_string(child) + "/stat");
    std::string line;
    std::getline(stat, line);
    if (line.find(") Z ") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  REQUIRE(::kill(child, 0) == 0);  // kill(pid, 0) calls the zombie alive
  claim_for(path, child, 0);
  RunCache cache(path, 1);
  const auto start = std::chrono::steady_clock::now();
  CHECK(cache.get_or_compute(key(1), [] { return std::string("ok"); }) == "ok");
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(5));
  CHECK(cache.stats().waits == 0);
  ::waitpid(child, nullptr, 0);
}

TEST_CASE("A claim under a PID now used by another process is taken over",
          "[calibrate][cache][kill]") {
  // Our own PID with another start time: the claimant died and its PID was reused (by us).
  ScratchFolder dir;
  const std::string path = dir.file("runs.sqlite");
  { RunCache create(path, 1); }
  claim_for(path, ::getpid(), dem::this_process().start_ticks + 1);
  RunCache cache(path, 1);
  CHECK(cache.get_or_compute(key(1), [] { return std::string("ok"); }) == "ok");
  CHECK(cache.stats().misses == 1);
}

TEST_CASE("Opening a fresh cache waits for a peer holding BEGIN IMMEDIATE on the new file",
          "[calibrate][cache][concurrency]") {
  // The deterministic form of "database is locked" under 4 concurrent runs: another SQLite
  // client (not dempc) created the file and holds its write lock for 0.5 s.
  ScratchFolder dir;
  const std::string path = dir.file("runs.sqlite");
  CHECK(open_while_peer_holds_write_lock(path, std::chrono::milliseconds(500)) == "");
}

TEST_CASE("Another program's SQLite database is refused and left untouched",
          "[calibrate][cache][errors]") {
  ScratchFolder dir;
  const std::string path = dir.file("places.sqlite");
  tamper(path, "CREATE TABLE bookmarks (url TEXT); INSERT INTO bookmarks VALUES ('x')");
  std::ifstream in(path, std::ios::binary);
  const std::string before((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK_THROWS_WITH(RunCache(path, 1), Catch::Contains(path) &&
                                           Catch::Contains("another program") &&
                                           Catch::Contains("bookmarks"));
  std::ifstream again(path, std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(again)),
                          std::istreambuf_iterator<char>());
  CHECK(after == before);
  CHECK_FALSE(std::filesystem::exists(path + "-wal"));
  CHECK_THROWS_WITH(RunCache("/dev/zero", 1), Catch::Contains("/dev/zero"));
}

TEST_CASE("A damaged cache file is moved aside and an empty cache started",
          "[calibrate][cache][corruption]") {
  ScratchFolder dir;
  const std::string path = dir.file("runs.sqlite");
  {
    RunCache cache(path, 1);
    for (int k = 0; k < 200; ++k)
      cache.get_or_compute(key(k), [k] { return std::string(500, 'a' + k % 26); });
  }
  {
    // Overwrite a page in the middle of the file (its b-tree pages) with garbage.
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(path) / 2));
    const std::string garbage(4096, '\x5a');
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  RunCache cache(path, 1);
  REQUIRE(cache.notes().size() == 1);
  CHECK_THAT(cache.notes()[0], Catch::Contains("damaged") && Catch::Contains(path + ".damaged-"));
  CHECK(cache.size() == 0);
  CHECK(cache.get_or_compute(key(1), [] { return std::string("again"); }) == "again");
}
