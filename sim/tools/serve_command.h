// fdm-sim serve, for fdm-sim's table of subcommands: takes the arguments after "serve" and
// returns the process exit code.
#pragma once

#include <string>
#include <vector>

namespace fdm::sim {

int RunServe(const std::vector<std::string>& argv);

}  // namespace fdm::sim
