// printf-style formatting into a std::string.
// SPDX-License-Identifier: MIT
#include "calibrate/text_format.hpp"

#include <cstdarg>
#include <cstdio>

namespace dem::calibrate {

std::string fmt(const char* format, ...) {
  char text[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof text, format, args);
  va_end(args);
  return text;
}

}  // namespace dem::calibrate
