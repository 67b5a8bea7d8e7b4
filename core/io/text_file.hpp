// Whole-file reads and atomic writes: what every saved file (results, tables, caches) goes through.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

namespace dem {

/// The whole content of a file. @throws InputError naming the path if it cannot be read.
std::string read_text_file(const std::string& path);

/// Writes text to `path` atomically: a temporary file in the same folder, flushed, then renamed
/// over the target, so a reader sees the old or the new file, never a partial one.
/// @throws InputError naming the path if the folder is not writable or the disk is full.
void write_file_atomically(const std::string& path, const std::string& text);

}  // namespace dem
