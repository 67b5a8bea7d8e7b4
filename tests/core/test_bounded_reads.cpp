// Input files are read only when they are regular files of bounded size; temporaries of killed
// writers are recognised by their owner's PID; a zombie is not a running process.
// SPDX-License-Identifier: MIT
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/error.hpp"
#include "core/io/packing_io.hpp"
#include "core/io/process_identity.hpp"
#include "core/io/text_file.hpp"

namespace fs = std::filesystem;
using Catch::Contains;

namespace {

struct Folder {
  fs::path path = fs::temp_directory_path() / ("dempc_bounded_" + std::to_string(::getpid()));
  Folder() { fs::create_directories(path); }
  ~Folder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

// A child that has exited and is not reaped yet: a zombie until reap() is called.
struct Zombie {
  pid_t pid = ::fork();
  Zombie() {
    if (pid == 0) ::_exit(0);
    // Wait until the kernel reports it as a zombie (state Z in /proc/<pid>/stat).
    for (int k = 0; k < 500; ++k) {
      std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
      std::string line;
      std::getline(stat, line);
      if (line.find(") Z ") != std::string::npos) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  ~Zombie() { ::waitpid(pid, nullptr, 0); }
};

}  // namespace

TEST_CASE("Reading refuses what is not a regular file, naming the path", "[core][io][errors]") {
  Folder dir;
  CHECK_THROWS_WITH(dem::read_text_file(""), Contains("path is empty"));
  CHECK_THROWS_WITH(dem::read_text_file(dir.path.string()),
                    Contains(dir.path.string()) && Contains("a directory"));
  CHECK_THROWS_WITH(dem::read_text_file("/dev/zero"),
                    Contains("/dev/zero") && Contains("character device"));
  fs::create_symlink("/dev/full", dir.file("table.json"));
  CHECK_THROWS_WITH(dem::read_text_file(dir.file("table.json")),
                    Contains(dir.file("table.json")) && Contains("not a regular file"));
  REQUIRE(::mkfifo(dir.file("fifo").c_str(), 0600) == 0);
  CHECK_THROWS_WITH(dem::read_text_file(dir.file("fifo")),  // no writer: must not hang
                    Contains(dir.file("fifo")) && Contains("a FIFO"));
  CHECK_THROWS_WITH(dem::read_text_file(dir.file("absent.json")),
                    Contains(dir.file("absent.json")) && Contains("No such file"));
}

TEST_CASE("Reading refuses a file beyond the stated size limit", "[core][io][errors]") {
  Folder dir;
  const std::string big = dir.file("big.json");
  { std::ofstream(big) << "{}"; }
  fs::resize_file(big, dem::kMaxTextFileBytes + 1);  // sparse: no disk used
  CHECK_THROWS_WITH(dem::read_text_file(big), Contains(big) && Contains("256 MiB"));
  fs::resize_file(big, 2);
  CHECK(dem::read_text_file(big) == "{}");
}

TEST_CASE("A zombie is not running, nor is a reused PID with another start time",
          "[core][io][process]") {
  const dem::ProcessIdentity self = dem::this_process();
  CHECK(self.pid == ::getpid());
  CHECK(self.start_ticks > 0);
  CHECK_FALSE(self.boot_id.empty());
  CHECK(dem::is_running(self));
  dem::ProcessIdentity reused = self;
  reused.start_ticks += 1;  // same PID, another process
  CHECK_FALSE(dem::is_running(reused));
  dem::ProcessIdentity rebooted = self;
  rebooted.boot_id = "00000000-0000-0000-0000-000000000000";
  CHECK_FALSE(dem::is_running(rebooted));
  {
    Zombie zombie;
    REQUIRE(::kill(zombie.pid, 0) == 0);  // what made zombies look alive
    CHECK_FALSE(dem::is_running({zombie.pid, 0, ""}));
    CHECK(dem::process_identity(zombie.pid).pid == 0);
  }
}

TEST_CASE("Only temporaries of processes that no longer run are removed", "[core][io][kill]") {
  Folder dir;
  pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const std::string me = std::to_string(::getpid()), gone = std::to_string(dead);
  for (const std::string& name :
       {"t.json.tmp." + gone, "t.json.tmp." + me, "m.json.tmp-" + gone + "-123-0",
        "m.json.tmp-" + me + "-123-0", std::string("notes.tmp.txt"), std::string("t.json"),
        ".tmp." + gone}) {
    std::ofstream(dir.file(name)) << "x";
  }
  CHECK(dem::remove_orphaned_temporaries(dir.path.string(), "other") == 0);
  CHECK(dem::remove_orphaned_temporaries(dir.path.string()) == 2);
  CHECK_FALSE(fs::exists(dir.file("t.json.tmp." + gone)));
  CHECK_FALSE(fs::exists(dir.file("m.json.tmp-" + gone + "-123-0")));
  for (const std::string& kept :
       {"t.json.tmp." + me, "m.json.tmp-" + me + "-123-0", std::string("notes.tmp.txt"),
        std::string("t.json"), ".tmp." + gone}) {
    CHECK(fs::exists(dir.file(kept)));
  }
  Zombie zombie;
  std::ofstream(dir.file("z.json.tmp." + std::to_string(zombie.pid))) << "x";
  CHECK(dem::remove_orphaned_temporaries(dir.path.string(), "z.json") == 1);
}

TEST_CASE("An atomic write removes what killed writers of the same file left", "[core][io][kill]") {
  Folder dir;
  pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const std::string gone = std::to_string(dead), me = std::to_string(::getpid());
  for (const std::string& name : {"out.json.tmp." + gone, "other.json.tmp." + gone})
    std::ofstream(dir.file(name)) << "{";
  dem::write_file_atomically(dir.file("out.json"), "{}\n");
  CHECK(dem::read_text_file(dir.file("out.json")) == "{}\n");
  CHECK_FALSE(fs::exists(dir.file("out.json.tmp." + gone)));
  CHECK(fs::exists(dir.file("other.json.tmp." + gone)));  // another file's: not this writer's
  CHECK_FALSE(fs::exists(dir.file("out.json.tmp." + me)));
}

TEST_CASE("A file-size limit makes a write fail with the path instead of killing the process",
          "[core][io][disk]") {
  Folder dir;
  const std::string path = dir.file("out.json");
  const pid_t child = ::fork();
  if (child == 0) {
    // RLIMIT_FSIZE of 4 KiB, in the child only.
    const rlimit limit{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    try {
      dem::write_file_atomically(path, std::string(1 << 20, 'x'));
      ::_exit(10);  // written: wrong
    } catch (const dem::InputError& e) {
      const std::string what = e.what();
      ::_exit(what.find(path) != std::string::npos && what.find("too large") != std::string::npos
                  ? 0
                  : 11);
    }
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  REQUIRE(WIFEXITED(status));  // not killed by SIGXFSZ
  CHECK(WEXITSTATUS(status) == 0);
  CHECK_FALSE(fs::exists(path));
  CHECK(fs::is_empty(dir.path));  // nor a temporary left
}

TEST_CASE("A packing path that is empty, a directory or a device is refused by name",
          "[core][io][errors]") {
  Folder dir;
  CHECK_THROWS_WITH(dem::load_packing(""), Contains("path is empty"));
  CHECK_THROWS_WITH(dem::load_packing(dir.path.string()),
                    Contains(dir.path.string()) && Contains("a directory"));
  CHECK_THROWS_WITH(dem::load_packing("/dev/zero"), Contains("/dev/zero"));
}
