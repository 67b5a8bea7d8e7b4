// Files a user keeps are written atomically: a process killed mid-write leaves the old or the new
// file, never a truncated one; an unwritable path is a clear error.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "core/error.hpp"
#include "core/io/json_fields.hpp"

namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A document whose last line names its generation, so a truncated file is detectable.
std::string document(int generation) {
  std::string text(2 << 20, 'x');  // 2 MiB: writes take long enough to be interrupted
  return text + "\ngeneration " + std::to_string(generation) + "\n";
}

}  // namespace

TEST_CASE("SIGKILL during repeated atomic writes leaves a complete old or new file",
          "[core][io][kill]") {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("dempc_kill_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "table.json").string();
  dem::write_file_atomically(path, document(0));
  std::mt19937 rng(1234);
  std::uniform_int_distribution<int> delay_us(0, 20000);
  for (int trial = 0; trial < 20; ++trial) {
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      for (int g = 1;; ++g) dem::write_file_atomically(path, document(g));
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    const std::string text = read_all(path);
    INFO("trial " << trial << ", size " << text.size());
    REQUIRE(text.size() > (2u << 20));
    CHECK(text.compare(0, 1000, std::string(1000, 'x')) == 0);
    CHECK(text.find("\ngeneration ") == (2u << 20));
    CHECK(text.back() == '\n');
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("Writing into a missing or unwritable folder is a clear error", "[core][io][errors]") {
  CHECK_THROWS_AS(dem::write_file_atomically("/nonexistent-dempc-dir/x.json", "{}"),
                  dem::InputError);
  CHECK_THROWS_WITH(dem::write_file_atomically("/nonexistent-dempc-dir/x.json", "{}"),
                    Catch::Contains("/nonexistent-dempc-dir/x.json"));
}
