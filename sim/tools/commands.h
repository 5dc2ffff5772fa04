// The subcommands of fdm-sim. Each takes the arguments after its name and returns the exit code
// (fdmctl's table: daemon/fdmctl/args.h). fdm_sim_main.cc lists them in its table.
#pragma once

#include <string>
#include <vector>

namespace fdm::sim::tools {

int RunReplay(const std::vector<std::string>& argv);
int RunVerify(const std::vector<std::string>& argv);
int RunServe(const std::vector<std::string>& argv);

}  // namespace fdm::sim::tools
