// A small command-line parser for fdmctl's subcommands: --flag, --flag value, --flag=value and
// positional arguments. Unknown flags and missing values are usage errors naming the flag.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "fdm/common/result.h"

namespace fdm::cli {

struct FlagSpec {
  std::string name;  // without the leading "--"
  bool takes_value;
  std::string help;        // one line for --help
  std::string value_name;  // e.g. "UNIT"
};

class Args {
 public:
  // Parses `argv` against `flags`. "-h"/"--help" sets help(). InvalidArgument on misuse.
  static Result<Args> Parse(const std::vector<std::string>& argv,
                            const std::vector<FlagSpec>& flags);

  bool help() const { return help_; }
  bool Has(const std::string& flag) const { return values_.count(flag) > 0; }
  // The flag's last value, if given.
  std::optional<std::string> Get(const std::string& flag) const;
  // Every value given for a repeatable flag, in order.
  std::vector<std::string> GetAll(const std::string& flag) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  bool help_ = false;
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::string> positional_;
};

// The "Options:" block of a --help text.
std::string FormatFlags(const std::vector<FlagSpec>& flags);

// Exit codes shared by all subcommands (from sysexits.h).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;   // the work could not be done
inline constexpr int kExitUsage = 64;    // wrong command line
inline constexpr int kExitDataErr = 65;  // input data is malformed
inline constexpr int kExitNoInput = 66;  // an input file does not exist or cannot be read
inline constexpr int kExitIoErr = 74;    // an output could not be written

// The exit code for a failed Status.
int ExitCodeFor(const Status& status);

}  // namespace fdm::cli
