// fdmctl: the command-line client of fdmd. Offline subcommands (info, generate) need no daemon.
#include <fmt/format.h>

#include <string>
#include <vector>

#include "args.h"
#include "commands.h"

namespace {

constexpr const char* kUsage =
    "Usage: fdmctl COMMAND [OPTIONS] [ARGS]\n"
    "\n"
    "Drives fdmd, the FDM machine-control daemon, and works on parts offline.\n"
    "\n"
    "Commands:\n"
    "  info PART.stl...     read STL parts and report their topology (shells, holes, volume)\n"
    "  generate SHAPE       write a generated test part as STL (sphere, block, torus, ...)\n"
    "  calib COMMAND        the calibration database: runs, measurements, flow curves\n"
    "  slice PART.stl...    slice a build: local, conventional or uniform; SSL, CLI, SVG out\n"
    "  plan PART.stl...     plan a build: roads, machine programs, G-code, build-time estimate\n"
    "  machines --scan      list the USB serial adapters machines attach through\n"
    "  link decode FILE     decode a recorded machine-link session\n"
    "  submit PART.stl...   submit a job to fdmd: upload its parts, then follow it if asked\n"
    "  jobs                 list fdmd's jobs: state, machine, start time, progress\n"
    "  show JOB             a job's parts, state changes and checkpoints\n"
    "  status [JOB]         fdmd and its machines, or a job; --follow shows progress live\n"
    "  pause JOB            pause a printing job at the end of its z step\n"
    "  resume JOB           continue a paused job, or rebuild an interrupted one\n"
    "  cancel JOB           cancel a job; a build in progress is aborted on the machine\n"
    "  delete JOB           delete a done, failed or cancelled job\n"
    "  plate-clear MACHINE  confirm a machine's build plate is clear for the next job\n"
    "\n"
    "Commands that talk to fdmd take --socket PATH (else $FDMD_SOCKET, else\n"
    "/run/fdmd/api.sock) and --json; besides the exit codes below, they exit 69 when fdmd is\n"
    "not running or is unavailable, 77 when the socket may not be opened, 130 when following\n"
    "is stopped by Ctrl-C (docs/FDMCTL.md).\n"
    "  drive MACHINE OP     drive a machine through fdmd: home, jog, temp, extrude, program, stop\n"
    "\n"
    "Run 'fdmctl COMMAND --help' for a command's options.\n"
    "Exit codes: 0 success, 1 failure, 64 wrong usage (a flag or its value), 65 malformed or\n"
    "too large input data, 66 an input that is missing or unreadable, 74 an output that could\n"
    "not be written.\n";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    fmt::print(stderr, "{}", kUsage);
    return fdm::cli::kExitUsage;
  }
  const std::string command = args.front();
  args.erase(args.begin());
  if (command == "-h" || command == "--help" || command == "help") {
    fmt::print("{}", kUsage);
    return fdm::cli::kExitOk;
  }
  if (command == "--version") {
    fmt::print("fdmctl {}\n", FDM_VERSION);
    return fdm::cli::kExitOk;
  }
  if (command == "info") return fdm::cli::RunInfo(args);
  if (command == "generate") return fdm::cli::RunGenerate(args);
  if (command == "calib") return fdm::cli::RunCalib(args);
  if (command == "slice") return fdm::cli::RunSlice(args);
  if (command == "plan") return fdm::cli::RunPlan(args);
  if (command == "machines") return fdm::cli::RunMachines(args);
  if (command == "link") return fdm::cli::RunLink(args);
  if (command == "submit") return fdm::cli::RunSubmit(args);
  if (command == "jobs") return fdm::cli::RunJobs(args);
  if (command == "show") return fdm::cli::RunShow(args);
  if (command == "status") return fdm::cli::RunStatus(args);
  if (command == "pause") return fdm::cli::RunPause(args);
  if (command == "resume") return fdm::cli::RunResume(args);
  if (command == "cancel") return fdm::cli::RunCancel(args);
  if (command == "delete") return fdm::cli::RunDelete(args);
  if (command == "plate-clear") return fdm::cli::RunPlateClear(args);
  if (command == "drive") return fdm::cli::RunDrive(args);
  fmt::print(stderr, "fdmctl: unknown command '{}'\n\n{}", command, kUsage);
  return fdm::cli::kExitUsage;
}
