// /proc-based process identity: PID + start time + boot id.
// SPDX-License-Identifier: MIT
#include "core/io/process_identity.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <sstream>

namespace dem {
namespace {

std::string read_boot_id() {
  std::ifstream in("/proc/sys/kernel/random/boot_id");
  std::string id;
  std::getline(in, id);
  return id;
}

// State (field 3) and start time (field 22) of /proc/<pid>/stat; false if unreadable. The
// command name (field 2) is in parentheses and may hold spaces or ')', so parsing starts after
// the last ')'.
bool read_stat(long long pid, char& state, long long& start_ticks) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(in, line)) return false;
  const std::size_t close = line.rfind(')');
  if (close == std::string::npos) return false;
  std::istringstream fields(line.substr(close + 1));
  std::string field;
  if (!(fields >> state)) return false;
  for (int k = 4; k < 22; ++k) {  // fields 4 .. 21
    if (!(fields >> field)) return false;
  }
  return static_cast<bool>(fields >> start_ticks);
}

}  // namespace

ProcessIdentity process_identity(long long pid) {
  ProcessIdentity p;
  char state = '?';
  long long start = 0;
  if (pid <= 0 || !read_stat(pid, state, start) || state == 'Z' || state == 'X') return p;
  p.pid = pid;
  p.start_ticks = start;
  p.boot_id = read_boot_id();
  return p;
}

ProcessIdentity this_process() {
  // Not cached: a forked child is another process.
  ProcessIdentity p = process_identity(static_cast<long long>(::getpid()));
  p.pid = static_cast<long long>(::getpid());  // even without /proc
  return p;
}

bool is_running(const ProcessIdentity& p) {
  if (p.pid <= 0) return false;
  if (!p.boot_id.empty()) {
    const std::string boot = read_boot_id();
    if (!boot.empty() && boot != p.boot_id) return false;  // recorded before a reboot
  }
  char state = '?';
  long long start = 0;
  if (read_stat(p.pid, state, start)) {
    if (state == 'Z' || state == 'X') return false;
    return p.start_ticks == 0 || start == p.start_ticks;  // another process under a reused PID
  }
  // No /proc entry: trust kill(pid, 0) (EPERM means it exists under another user).
  return ::kill(static_cast<pid_t>(p.pid), 0) == 0 || errno == EPERM;
}

}  // namespace dem
