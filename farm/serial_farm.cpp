// The farm of a build without MPI: one rank, which computes every item itself.
// SPDX-License-Identifier: MIT
#include <numeric>

#include "farm/rank_farm.hpp"
#include "farm/session_end.hpp"

namespace dem::farm {

Session::Session(int&, char**&) {}
Session::~Session() { detail::run_session_end_hooks(); }
int rank() { return 0; }
int size() { return 1; }
void end_with_error(int) {}

std::vector<std::string> map(std::size_t count, const ShareTask& share) {
  std::vector<std::size_t> items(count);
  std::iota(items.begin(), items.end(), std::size_t{0});
  return share(items);
}

std::string broadcast(const std::string& bytes) { return bytes; }

}  // namespace dem::farm
