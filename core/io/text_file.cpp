// Whole-file reads and atomic writes.
// SPDX-License-Identifier: MIT
#include "core/io/text_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

#include "core/error.hpp"
#include "core/io/process_identity.hpp"

namespace dem {
namespace {

// Closes a file descriptor on scope exit.
struct Descriptor {
  int fd;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

// The pid in a temporary's suffix: "<pid>" after ".tmp." or "<pid>-<stamp>-<n>" after ".tmp-";
// 0 if the suffix has another form.
long long temporary_owner(const std::string& name) {
  auto digits = [](const std::string& s, std::size_t from, std::size_t to) {
    if (from >= to || to > s.size()) return false;
    for (std::size_t k = from; k < to; ++k)
      if (s[k] < '0' || s[k] > '9') return false;
    return to - from <= 18;
  };
  std::size_t at = name.rfind(".tmp.");
  if (at != std::string::npos && at > 0 && digits(name, at + 5, name.size())) {
    return std::stoll(name.substr(at + 5));
  }
  at = name.rfind(".tmp-");
  if (at == std::string::npos || at == 0) return 0;
  const std::size_t first = name.find('-', at + 5);
  const std::size_t second = first == std::string::npos ? first : name.find('-', first + 1);
  if (second == std::string::npos || !digits(name, at + 5, first) ||
      !digits(name, first + 1, second) || !digits(name, second + 1, name.size())) {
    return 0;
  }
  return std::stoll(name.substr(at + 5, first - at - 5));
}

}  // namespace

InputFile::InputFile(const std::string& path, std::size_t max_bytes)
    : path_(path), max_bytes_(max_bytes) {
  if (path.empty()) throw InputError("a file path is empty: give the path of a file");
  // O_NONBLOCK: opening a FIFO without a writer must not hang before fstat() can refuse it.
  Descriptor file{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)};
  if (file.fd < 0) {
    throw InputError(path + ": cannot open for reading (" + std::strerror(errno) + ")");
  }
  struct stat info {};
  if (::fstat(file.fd, &info) != 0) {
    throw InputError(path + ": cannot read its status (" + std::strerror(errno) + ")");
  }
  if (!S_ISREG(info.st_mode)) {
    throw InputError(path + ": is " + kind_of(info.st_mode) + ", not a regular file");
  }
  size_ = static_cast<std::size_t>(info.st_size);
  if (size_ > max_bytes) {
    throw InputError(path + ": is " + std::to_string(size_) + " bytes, more than the limit of " +
                     std::to_string(max_bytes >> 20) + " MiB for an input file");
  }
  std::swap(fd_, file.fd);
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t InputFile::read(void* to, std::size_t bytes) {
  std::size_t done = 0;
  while (done < bytes) {
    const ssize_t n = ::read(fd_, static_cast<char*>(to) + done, bytes - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw InputError(path_ + ": read failed (" + std::strerror(errno) + ")");
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  return done;
}

void InputFile::read_rest(std::string& text) {
  // Read up to one byte past the limit, so a file that grows while we read is still bounded.
  char buffer[1 << 16];
  for (;;) {
    const std::size_t n = read(buffer, sizeof buffer);
    if (n == 0) break;
    text.append(buffer, n);
    if (text.size() > max_bytes_) {
      throw InputError(path_ + ": grew beyond the limit of " + std::to_string(max_bytes_ >> 20) +
                       " MiB for an input file while being read");
    }
  }
}

std::string read_text_file(const std::string& path, std::size_t max_bytes) {
  InputFile file(path, max_bytes);
  std::string text;
  text.reserve(file.size());
  file.read_rest(text);
  return text;
}

void report_file_size_limit_as_error() {
  static const bool is_set = [] {
    std::signal(SIGXFSZ, SIG_IGN);
    return true;
  }();
  (void)is_set;
}

void write_file_atomically(const std::string& path, const std::string& text) {
  report_file_size_limit_as_error();
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) {
    throw InputError(path + ": cannot write (" + std::strerror(errno) +
                     "; folder missing or not writable)");
  }
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size() &&
                       std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const int write_error = errno;
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed || std::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = !written ? write_error : errno;
    std::remove(temp.c_str());
    throw InputError(path + ": write failed (" + std::strerror(error) +
                     "; disk full, file too large or not writable)");
  }
  // What a writer of this file killed before its rename left behind goes with the next write.
  const std::filesystem::path target(path);
  remove_orphaned_temporaries(target.has_parent_path() ? target.parent_path().string() : ".",
                              target.filename().string() + ".tmp.");
}

std::size_t remove_orphaned_temporaries(const std::string& folder, const std::string& prefix) {
  namespace fs = std::filesystem;
  std::size_t removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(folder.empty() ? "." : folder, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const long long pid = temporary_owner(name);
    std::error_code type_error;
    if (pid <= 0 || !it->is_regular_file(type_error)) continue;
    // The name holds the PID only; a live process under a reused PID keeps the file (harmless).
    ProcessIdentity owner;
    owner.pid = pid;
    std::error_code remove_error;
    if (!is_running(owner) && fs::remove(it->path(), remove_error)) ++removed;
  }
  return removed;
}

}  // namespace dem
