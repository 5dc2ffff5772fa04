#include "args.h"

namespace fdm::cli {

Result<Args> Args::Parse(const std::vector<std::string>& argv, const std::vector<FlagSpec>& flags) {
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
    const FlagSpec* spec = nullptr;
    for (const FlagSpec& f : flags) {
      if (f.name == name) spec = &f;
    }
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
  return args;
}

std::optional<std::string> Args::Get(const std::string& flag) const {
  auto it = values_.find(flag);
  if (it == values_.end()) return std::nullopt;
  return it->second.back();
}

std::vector<std::string> Args::GetAll(const std::string& flag) const {
  auto it = values_.find(flag);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

std::string FormatFlags(const std::vector<FlagSpec>& flags) {
  std::string out = "Options:\n";
  for (const FlagSpec& f : flags) {
    std::string left = "  --" + f.name + (f.takes_value ? " " + f.value_name : "");
    if (left.size() < 24)
      left.resize(24, ' ');
    else
      left += "  ";
    out += left + f.help + "\n";
  }
  out += "  -h, --help              show this help\n";
  return out;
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
    case StatusCode::kFailedPrecondition:
    case StatusCode::kUnavailable:
    case StatusCode::kInternal:
      return kExitFailure;
  }
  return kExitFailure;
}

}  // namespace fdm::cli
