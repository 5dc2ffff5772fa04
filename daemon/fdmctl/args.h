// fdmctl's command-line parser: --flag, --flag value, --flag=value and positional arguments,
// against a table of FlagSpecs that is also the source of the --help text, so the help cannot
// drift from what is parsed: the defaults, required flags and environment fallbacks it shows are
// the ones Parse applies. Values stay text; each command converts them with the parsers of their
// type (ParseLength for lengths with units), so a unit error names the flag.
//
// Errors are InvalidArgument (exit 64) naming the flag: an unknown flag, a missing value, a value
// given to a flag that takes none, a required flag that is absent.
//
// Thread-safety: Args is a value; Parse reads the environment (through `env`) only while parsing.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/common/result.h"

namespace fdm::cli {

struct FlagSpec {
  std::string name;  // without the leading "--"
  bool takes_value;
  std::string help;        // one line for --help, without the default
  std::string value_name;  // e.g. "UNIT"
  // The value used when the flag is absent (and its environment variable unset); shown in --help.
  std::string default_value = {};
  bool required = false;  // Parse fails when the flag is absent and `env` gives no value
  std::string env = {};   // an environment variable that stands in for an absent flag
};

// Looks an environment variable up; an unset or empty variable is nullopt.
using EnvLookup = std::function<std::optional<std::string>(const std::string& name)>;
std::optional<std::string> SystemEnv(const std::string& name);

class Args {
 public:
  // Parses `argv` against `flags`. "-h"/"--help" sets help(), and then required flags are not
  // checked. InvalidArgument on misuse.
  static Result<Args> Parse(const std::vector<std::string>& argv,
                            const std::vector<FlagSpec>& flags, const EnvLookup& env = SystemEnv);

  bool help() const { return help_; }
  // True when the flag was given, or its environment variable stands in for it.
  bool Has(const std::string& flag) const { return values_.count(flag) > 0; }
  // The flag's last value; else its environment variable's; else its default; else nullopt.
  std::optional<std::string> Get(const std::string& flag) const;
  // Every value given for a repeatable flag, in order (the environment's, when none was given).
  std::vector<std::string> GetAll(const std::string& flag) const;
  // Where Get's value came from, for messages: "--db", "$FDM_CALIB_DB" or "the default of --db".
  std::string Source(const std::string& flag) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  bool help_ = false;
  std::map<std::string, std::vector<std::string>> values_;
  std::map<std::string, std::string> defaults_;
  std::map<std::string, std::string> from_env_;  // flag -> variable, for flags it stood in for
  std::vector<std::string> positional_;
};

// "Usage: fdmctl generate SHAPE --out FILE [OPTIONS]": `command` ("fdmctl generate SHAPE") and
// then every required flag, from the table.
std::string FormatUsage(std::string_view command, const std::vector<FlagSpec>& flags);

// The "Options:" block of a --help text: each flag with its value name, help, and whether it is
// required, its default and its environment variable.
std::string FormatFlags(const std::vector<FlagSpec>& flags);

// Exit codes shared by all subcommands (from sysexits.h).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;      // the work could not be done
inline constexpr int kExitUsage = 64;       // wrong command line
inline constexpr int kExitDataErr = 65;     // input data is malformed
inline constexpr int kExitNoInput = 66;     // an input file does not exist or cannot be read
inline constexpr int kExitIoErr = 74;       // an output could not be written
inline constexpr int kExitCancelled = 130;  // the work was cancelled (Ctrl-C), nothing written

// Parses `argv` against `flags` for `command` (its name in messages: "fdmctl link"). Returns
// the exit code the command is to return at once, after printing: the error on misuse
// (kExitUsage), or `help` and the flags for --help (kExitOk). Otherwise stores the arguments in
// `args` and returns nullopt.
std::optional<int> ParseOrExit(std::string_view command, const std::vector<std::string>& argv,
                               const std::vector<FlagSpec>& flags, std::string_view help,
                               Args& args);

// Runs a command on `argv`: ParseOrExit, then `body` on the arguments. A failure of `body` is
// printed on stderr as "COMMAND: message" and gives the status's exit code (ExitCodeFor).
int RunCommand(std::string_view command, const std::vector<std::string>& argv,
               const std::vector<FlagSpec>& flags, std::string_view help,
               const std::function<Status(const Args&)>& body);

// The value of a positive scale-factor flag (--scale 0.001): a finite number in (0, 1e6].
// InvalidArgument naming the flag otherwise.
Result<double> ParseFactor(const std::string& flag, const std::string& text);

// The exit code for a Status: the one table from status codes to exit codes (see args.cc).
int ExitCodeFor(const Status& status);

}  // namespace fdm::cli
