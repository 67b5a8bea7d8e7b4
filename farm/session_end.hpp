// The hooks of farm::at_session_end, for the two Session implementations.
// SPDX-License-Identifier: MIT
#pragma once

namespace dem::farm::detail {

/// Runs and forgets the hooks given to at_session_end, the last given first.
void run_session_end_hooks();

}  // namespace dem::farm::detail
