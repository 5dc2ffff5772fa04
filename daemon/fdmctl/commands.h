// fdmctl's subcommands. Each takes its arguments after the subcommand name and returns the
// process exit code (args.h); output goes to stdout, errors to stderr.
#pragma once

#include <string>
#include <vector>

namespace fdm::cli {

int RunInfo(const std::vector<std::string>& argv);
int RunGenerate(const std::vector<std::string>& argv);
int RunCalib(const std::vector<std::string>& argv);
int RunSlice(const std::vector<std::string>& argv);
int RunPlan(const std::vector<std::string>& argv);
int RunMachines(const std::vector<std::string>& argv);
int RunLink(const std::vector<std::string>& argv);
// Clients of fdmd's API (daemon_client.h): jobs, their progress, the machines' plates.
int RunSubmit(const std::vector<std::string>& argv);
int RunJobs(const std::vector<std::string>& argv);
int RunShow(const std::vector<std::string>& argv);
int RunStatus(const std::vector<std::string>& argv);
int RunPause(const std::vector<std::string>& argv);
int RunResume(const std::vector<std::string>& argv);
int RunCancel(const std::vector<std::string>& argv);
int RunDelete(const std::vector<std::string>& argv);
int RunPlateClear(const std::vector<std::string>& argv);
int RunDrive(const std::vector<std::string>& argv);

}  // namespace fdm::cli
