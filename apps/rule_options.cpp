// Command-line overrides of the RVE rules.
// SPDX-License-Identifier: MIT
#include "apps/rule_options.hpp"

namespace dem::app {
namespace {

// "a | b | c" from every value of a rule enum.
template <typename Rule, std::size_t N>
std::string alternatives(const Rule (&all)[N]) {
  std::string text;
  for (Rule rule : all) text += (text.empty() ? "" : " | ") + to_string(rule);
  return text;
}

}  // namespace

void add_rule_options(CLI::App* cmd, RuleOptions& options) {
  cmd->add_option("--interface-rule", options.interface_rule, alternatives(kAllInterfaceRules));
  cmd->add_option("--pore-rule", options.pore_rule, alternatives(kAllPoreRules));
}

RveRules with_rule_options(const RuleOptions& options, RveRules rules) {
  if (!options.interface_rule.empty()) {
    rules.interface = interface_rule_from_string(options.interface_rule, "--interface-rule");
  }
  if (!options.pore_rule.empty()) {
    rules.pore = pore_rule_from_string(options.pore_rule, "--pore-rule");
  }
  return rules;
}

}  // namespace dem::app
