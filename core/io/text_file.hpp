// Whole-file reads and atomic writes: what every saved file (results, tables, caches) goes through.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <string>

namespace dem {

/// Largest file read_text_file() reads [bytes]: 256 MiB. The largest bundled input (a 20 000-sphere
/// packing) is 2 MB; parsing JSON takes about ten times the text in memory, so this keeps any
/// accepted input within a few GB.
constexpr std::size_t kMaxTextFileBytes = std::size_t{256} << 20;

/// A regular file opened for reading with the refusals of read_text_file(), to be read in pieces
/// (straight into the arrays the bytes belong in, without a copy of the whole file).
class InputFile {
 public:
  /// @throws InputError as read_text_file() for the path, its kind and its size.
  InputFile(const std::string& path, std::size_t max_bytes = kMaxTextFileBytes);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  /// Size when opened [bytes].
  std::size_t size() const { return size_; }
  /// Reads up to `bytes` bytes into `to`; fewer only at the end of the file.
  /// @throws InputError naming the path if the read fails.
  std::size_t read(void* to, std::size_t bytes);
  /// Appends the rest of the file to `text`.
  /// @throws InputError as read_text_file(), also if the file grows beyond `max_bytes` in all.
  void read_rest(std::string& text);

 private:
  std::string path_;
  int fd_ = -1;
  std::size_t size_ = 0, max_bytes_ = 0;
};

/// The whole content of the regular file `path` (a symlink is followed), text or binary.
/// @throws InputError naming the path if it is empty, does not exist, is a directory, a device
/// (/dev/zero, /dev/full), a FIFO or a socket, is larger than `max_bytes`, or cannot be read.
std::string read_text_file(const std::string& path, std::size_t max_bytes = kMaxTextFileBytes);

/// Writes text to `path` atomically: a temporary file `path.tmp.<pid>` in the same folder,
/// flushed, then renamed over the target, so a reader sees the old or the new file, never a
/// partial one. A file-size limit (RLIMIT_FSIZE) is reported like a full disk rather than
/// killing the process with SIGXFSZ. Temporaries of this path left by killed writers are removed
/// after the rename (remove_orphaned_temporaries).
/// @throws InputError naming the path if the folder is not writable or the disk is full.
void write_file_atomically(const std::string& path, const std::string& text);

/// Removes the temporaries that writers killed before their rename left in `folder`: regular
/// files named `<name>.tmp.<pid>` (write_file_atomically, save_packing) or
/// `<name>.tmp-<pid>-<stamp>-<n>` (surrogate models) whose process no longer runs (see
/// is_running(); a zombie counts as dead). Only names starting with `prefix` are considered.
/// Files of running processes, and names of any other form, are left alone. Errors are ignored:
/// this is housekeeping. Returns the number of files removed.
std::size_t remove_orphaned_temporaries(const std::string& folder, const std::string& prefix = "");

/// From now on a write beyond RLIMIT_FSIZE fails with EFBIG (and is reported as a write error)
/// instead of killing the process with SIGXFSZ. Called by the writers of this library.
void report_file_size_limit_as_error();

}  // namespace dem
