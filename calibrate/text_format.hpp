// printf-style formatting into a std::string, for messages and progress lines.
// SPDX-License-Identifier: MIT
#pragma once
#include <string>

namespace dem::calibrate {

/// The text printf would print (truncated at 1023 characters).
std::string fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace dem::calibrate
