// Which process wrote something: a PID that survives reuse and counts zombies as dead.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

namespace dem {

/// A process named so that a later reader can tell whether it still runs: the PID plus its
/// start time (field 22 of /proc/<pid>/stat, clock ticks since boot) and the boot id
/// (/proc/sys/kernel/random/boot_id). A PID alone is reused by the kernel; the start time of
/// the new process differs, and after a reboot the boot id does.
struct ProcessIdentity {
  long long pid = 0;
  long long start_ticks = 0;  ///< 0 when /proc could not be read
  std::string boot_id;        ///< empty when /proc could not be read
};

/// This process (read from /proc at each call, so a forked child gets its own).
ProcessIdentity this_process();

/// The identity of the running process `pid`, or pid 0 if it does not run (or is a zombie).
ProcessIdentity process_identity(long long pid);

/// True while `p` runs on this machine: the PID exists, is not a zombie (state Z: dead, waiting
/// for its parent to reap it, and kill(pid, 0) still succeeds on it), and its start time and
/// boot id match when they were recorded. An identity recorded without start time or boot id
/// falls back to the PID check alone.
bool is_running(const ProcessIdentity& p);

}  // namespace dem
