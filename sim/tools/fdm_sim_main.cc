// fdm-sim: the simulated FDM 1600. Subcommands are dispatched from one table; each lives in its
// own file (commands.h).
#include <fmt/format.h>

#include <string>
#include <string_view>
#include <vector>

#include "args.h"
#include "commands.h"

namespace {

struct Subcommand {
  std::string_view name;
  std::string_view args;  // for the usage line
  std::string_view summary;
  int (*run)(const std::vector<std::string>& argv);
};

// One line per subcommand.
const Subcommand kSubcommands[] = {
    {"replay", "PROGRAM|GCODE", "run a program file or a G-code file offline and report the build",
     fdm::sim::tools::RunReplay},
    {"verify", "--stl PART.stl PROGRAM|GCODE",
     "replay, then measure the deposit against the part: volume, deviation, cusps",
     fdm::sim::tools::RunVerify},
    {"serve", "[--link PATH] [--control PATH]", "serve the machine on a pty over the link protocol",
     fdm::sim::tools::RunServe},
};

std::string Usage() {
  std::string s =
      "Usage: fdm-sim COMMAND [OPTIONS] [ARGS]\n"
      "\n"
      "The simulated FDM 1600: executes machine programs in simulated time (acceleration-\n"
      "limited motion, first-order heaters, a material whose roads come out at their own\n"
      "width), deposits them into a column model and reports what was built.\n"
      "\n"
      "Commands:\n";
  for (const Subcommand& c : kSubcommands) {
    fmt::format_to(std::back_inserter(s), "  {:<8} {:<30} {}\n", c.name, c.args, c.summary);
  }
  s += "\n"
       "Run 'fdm-sim COMMAND --help' for a command's options.\n"
       "Exit codes: 0 success, 1 failure, 64 wrong usage (a flag or its value), 65 malformed\n"
       "input data (or a program the machine faults on), 66 an input that is missing or\n"
       "unreadable, 74 an output that could not be written.\n";
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    fmt::print(stderr, "{}", Usage());
    return fdm::cli::kExitUsage;
  }
  const std::string command = args.front();
  args.erase(args.begin());
  if (command == "-h" || command == "--help" || command == "help") {
    fmt::print("{}", Usage());
    return fdm::cli::kExitOk;
  }
  if (command == "--version") {
    fmt::print("fdm-sim {}\n", FDM_VERSION);
    return fdm::cli::kExitOk;
  }
  for (const Subcommand& c : kSubcommands) {
    if (c.name == command) return c.run(args);
  }
  fmt::print(stderr, "fdm-sim: unknown command '{}'\n\n{}", command, Usage());
  return fdm::cli::kExitUsage;
}
