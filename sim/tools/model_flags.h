// The flags every fdm-sim subcommand shares for the machine: --config FILE (sim_config.h) and
// --set KEY=VALUE (repeatable, a `machine` key of the file), which override the file.
//
// Thread-safety: pure.
#pragma once

#include <vector>

#include "args.h"
#include "fdm/common/result.h"
#include "fdm/sim/sim_config.h"

namespace fdm::sim::tools {

// The flags to append to a subcommand's table.
std::vector<cli::FlagSpec> ModelFlags();

// The configuration the flags give: the file's (DataError, NotFound), then each --set
// (InvalidArgument naming it).
Result<SimConfig> ConfigFromFlags(const cli::Args& args);

}  // namespace fdm::sim::tools
