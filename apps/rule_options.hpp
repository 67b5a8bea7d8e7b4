// --interface-rule and --pore-rule: the command-line overrides of a scene's RVE rules, for every
// command that has them.
// SPDX-License-Identifier: MIT
#pragma once
#include <CLI/CLI.hpp>
#include <string>

#include "core/rve/builder.hpp"

namespace dem::app {

/// The rule names given on the command line; empty: the scene's rule.
struct RuleOptions {
  std::string interface_rule;
  std::string pore_rule;
};

/// Adds --interface-rule and --pore-rule.
void add_rule_options(CLI::App* cmd, RuleOptions& options);

/// `rules` with the given overrides. @throws InputError naming the option for an unknown rule.
RveRules with_rule_options(const RuleOptions& options, RveRules rules);

}  // namespace dem::app
