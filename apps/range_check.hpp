// Command-line checks built from the shared ranges of core/io/value_range.hpp, so an option
// refuses exactly what the file readers refuse, in the same words.
// SPDX-License-Identifier: MIT
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "core/io/value_range.hpp"

namespace dem::app {

/// A CLI11 check: the value must be a number inside `range` ("must be a number in (-1, 0.5)").
CLI::Validator in_range(const ValueRange& range);

/// The subcommand of `app` nearest to `word` by edit distance (`word` itself when it is one), or
/// "" when none is close.
std::string closest_subcommand(CLI::App& app, const std::string& word);

}  // namespace dem::app
