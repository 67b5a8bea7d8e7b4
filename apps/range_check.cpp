// Command-line range checks and the nearest-subcommand suggestion.
// SPDX-License-Identifier: MIT
#include "apps/range_check.hpp"

#include <algorithm>
#include <sstream>
#include <vector>

namespace dem::app {
namespace {

// Levenshtein distance: insertions, deletions and substitutions cost 1 each.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

CLI::Validator in_range(const ValueRange& range) {
  return CLI::Validator(
      [range](std::string& text) -> std::string {
        double x = 0.0;
        std::istringstream in(text);
        in >> x;
        if (in.fail() || !in.eof() || !range.contains(x)) {
          return "must be a number " + range.text() + ", got " + text;
        }
        return {};
      },
      "NUMBER " + range.text());
}

std::string closest_subcommand(CLI::App& app, const std::string& word) {
  std::string best;
  std::size_t best_distance = word.size() / 2 + 2;  // farther than this is no suggestion
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    const std::size_t d = edit_distance(word, sub->get_name());
    if (d < best_distance) {
      best_distance = d;
      best = sub->get_name();
    }
  }
  return best;
}

}  // namespace dem::app
