#include "args.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <utility>

namespace fdm::cli {
namespace {

const FlagSpec* FindFlag(const std::vector<FlagSpec>& flags, const std::string& name) {
  for (const FlagSpec& f : flags) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

std::string Placeholder(const FlagSpec& f) {
  return "--" + f.name + (f.takes_value ? " " + f.value_name : "");
}

}  // namespace

std::optional<std::string> SystemEnv(const std::string& name) {
  const char* value = std::getenv(name.c_str());
  if (!value || !*value) return std::nullopt;
  return std::string(value);
}

Result<Args> Args::Parse(const std::vector<std::string>& argv, const std::vector<FlagSpec>& flags,
                         const EnvLookup& env) {
  Args args;
  bool only_positional = false;
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (only_positional || a.size() < 2 || a[0] != '-') {
      args.positional_.push_back(a);
      continue;
    }
    if (a == "--") {
      only_positional = true;
      continue;
    }
    if (a == "-h" || a == "--help") {
      args.help_ = true;
      continue;
    }
    if (a.rfind("--", 0) != 0) return Status::InvalidArgument("unknown option '" + a + "'");
    std::string name = a.substr(2);
    std::optional<std::string> inline_value;
    if (size_t eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name.resize(eq);
    }
    const FlagSpec* spec = FindFlag(flags, name);
    if (!spec) return Status::InvalidArgument("unknown option '--" + name + "'");
    if (!spec->takes_value) {
      if (inline_value) return Status::InvalidArgument("option '--" + name + "' takes no value");
      args.values_[name].push_back("");
      continue;
    }
    if (inline_value) {
      args.values_[name].push_back(*inline_value);
    } else if (i + 1 < argv.size()) {
      args.values_[name].push_back(argv[++i]);
    } else {
      return Status::InvalidArgument("option '--" + name + "' needs a value (" + spec->value_name +
                                     ")");
    }
  }
  for (const FlagSpec& f : flags) {
    if (args.values_.count(f.name)) continue;
    if (!f.env.empty()) {
      if (std::optional<std::string> v = env(f.env)) {
        args.values_[f.name].push_back(f.takes_value ? *v : "");
        args.from_env_[f.name] = f.env;
        continue;
      }
    }
    if (!f.default_value.empty()) args.defaults_[f.name] = f.default_value;
    if (f.required && !args.help_) {
      return Status::InvalidArgument(
          "option " + Placeholder(f) + " is required" +
          (f.env.empty() ? "" : " (or set the environment variable " + f.env + ")"));
    }
  }
  return args;
}

std::optional<std::string> Args::Get(const std::string& flag) const {
  if (auto it = values_.find(flag); it != values_.end()) return it->second.back();
  if (auto it = defaults_.find(flag); it != defaults_.end()) return it->second;
  return std::nullopt;
}

std::vector<std::string> Args::GetAll(const std::string& flag) const {
  auto it = values_.find(flag);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

std::string Args::Source(const std::string& flag) const {
  if (auto it = from_env_.find(flag); it != from_env_.end()) return "$" + it->second;
  if (!values_.count(flag) && defaults_.count(flag)) return "the default of --" + flag;
  return "--" + flag;
}

std::string FormatUsage(std::string_view command, const std::vector<FlagSpec>& flags) {
  std::string out = fmt::format("Usage: {}", command);
  for (const FlagSpec& f : flags) {
    if (f.required) out += " " + Placeholder(f);
  }
  return out + " [OPTIONS]\n";
}

std::string FormatFlags(const std::vector<FlagSpec>& flags) {
  std::string out = "Options:\n";
  for (const FlagSpec& f : flags) {
    std::string left = "  " + Placeholder(f);
    left.resize(std::max<size_t>(left.size() + 2, 24), ' ');
    std::string help = f.help;
    if (f.required) help += " (required)";
    if (!f.default_value.empty()) help += " (default " + f.default_value + ")";
    if (!f.env.empty()) help += " (else $" + f.env + ")";
    fmt::format_to(std::back_inserter(out), "{}{}\n", left, help);
  }
  out += "  -h, --help            show this help\n";
  return out;
}

std::optional<int> ParseOrExit(std::string_view command, const std::vector<std::string>& argv,
                               const std::vector<FlagSpec>& flags, std::string_view help,
                               Args& args) {
  Result<Args> parsed = Args::Parse(argv, flags);
  if (!parsed) {
    fmt::print(stderr, "{}: {}\n", command, parsed.error().message());
    return kExitUsage;
  }
  if (parsed->help()) {
    fmt::print("{}{}", help, FormatFlags(flags));
    return kExitOk;
  }
  args = std::move(*parsed);
  return std::nullopt;
}

int RunCommand(std::string_view command, const std::vector<std::string>& argv,
               const std::vector<FlagSpec>& flags, std::string_view help,
               const std::function<Status(const Args&)>& body) {
  Args args;
  if (std::optional<int> exit = ParseOrExit(command, argv, flags, help, args)) return *exit;
  const Status st = body(args);
  if (st.ok()) return kExitOk;
  fmt::print(stderr, "{}: {}\n", command, st.message());
  return ExitCodeFor(st);
}

Result<double> ParseFactor(const std::string& flag, const std::string& text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value) || !(value > 0.0) || value > 1e6) {
    return Status::InvalidArgument("--" + flag + ": '" + text +
                                   "' is not a scale factor (a number above 0, at most 1e6)");
  }
  return value;
}

int ExitCodeFor(const Status& status) {
  // The one table from status codes to exit codes. Code that reports a wrong flag or flag value
  // returns InvalidArgument; code that reports malformed or out-of-range input data returns
  // DataError or OutOfRange.
  switch (status.code()) {
    case StatusCode::kOk:
      return kExitOk;
    case StatusCode::kInvalidArgument:
      return kExitUsage;
    case StatusCode::kDataError:
    case StatusCode::kOutOfRange:
      return kExitDataErr;
    case StatusCode::kNotFound:
      return kExitNoInput;
    case StatusCode::kIoError:
      return kExitIoErr;
    case StatusCode::kCancelled:
      return kExitCancelled;
    case StatusCode::kFailedPrecondition:
    case StatusCode::kUnavailable:
    case StatusCode::kInternal:
      return kExitFailure;
  }
  return kExitFailure;
}

}  // namespace fdm::cli
