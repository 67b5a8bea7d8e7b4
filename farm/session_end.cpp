// What must end with the job's session (farm::at_session_end).
// SPDX-License-Identifier: MIT
#include "farm/session_end.hpp"

#include <utility>
#include <vector>

#include "farm/rank_farm.hpp"

namespace dem::farm {
namespace {

std::vector<std::function<void()>>& hooks() {
  static std::vector<std::function<void()>> registered;
  return registered;
}

}  // namespace

void at_session_end(std::function<void()> hook) { hooks().push_back(std::move(hook)); }

void detail::run_session_end_hooks() {
  std::vector<std::function<void()>>& h = hooks();
  while (!h.empty()) {
    const std::function<void()> hook = std::move(h.back());
    h.pop_back();
    hook();
  }
}

}  // namespace dem::farm
