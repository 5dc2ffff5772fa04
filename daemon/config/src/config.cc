#include "fdm/daemon/config.h"

#include <sys/un.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "fdm/common/input_file.h"
#include "fdm/common/utf8.h"
#include "fdm/daemon/json_type_name.h"
#include "json_positions.h"

namespace fdm::daemon {
namespace {

using nlohmann::json;

constexpr uint32_t kBaudRates[] = {9600,   19200,  38400,  57600,  115200,  230400,
                                   250000, 460800, 500000, 921600, 1000000, 2000000};

// The longest socket path bind() takes (sun_path, with its terminating NUL).
constexpr size_t kMaxSocketPathBytes = sizeof(sockaddr_un::sun_path) - 1;

std::string Describe(const json& v) {
  return v.is_string() || v.is_number() || v.is_boolean() ? v.dump() : std::string(JsonTypeName(v));
}

// Collects the mistakes of one file, each placed by its key path.
class Checker {
 public:
  Checker(const JsonPositions& positions, std::filesystem::path folder)
      : positions_(positions), folder_(std::move(folder)) {}

  void Mistake(const std::string& path, std::string message) {
    mistakes_.push_back({path, positions_.LineOf(path), std::move(message)});
  }

  // `v` must be an object whose keys are all in `known`; false (with a mistake) if it is not an
  // object.
  bool Object(const json& v, const std::string& path,
              std::initializer_list<std::string_view> known) {
    if (!v.is_object()) {
      Mistake(path, fmt::format("must be an object, found {}", JsonTypeName(v)));
      return false;
    }
    for (const auto& [key, value] : v.items()) {
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        Mistake(MemberPath(path, key),
                fmt::format("unknown key (known here: {})", fmt::join(known, ", ")));
      }
    }
    return true;
  }

  // The member `key` of object `v`, or null (with a mistake when `required`).
  const json* Member(const json& v, const std::string& path, std::string_view key, bool required) {
    auto it = v.find(key);
    if (it != v.end()) return &*it;
    if (required) Mistake(path, fmt::format("missing key '{}'", key));
    return nullptr;
  }

  std::optional<std::string> Text(const json& v, const std::string& path) {
    if (!v.is_string()) {
      Mistake(path, fmt::format("must be a string, found {}", JsonTypeName(v)));
      return std::nullopt;
    }
    const std::string& s = v.get_ref<const std::string&>();
    if (s.empty()) {
      Mistake(path, "must not be empty");
      return std::nullopt;
    }
    return s;
  }

  // A whole number in [lo, hi]; `unit` follows the number in messages.
  std::optional<int64_t> Integer(const json& v, const std::string& path, int64_t lo, int64_t hi,
                                 std::string_view unit) {
    if (!v.is_number()) {
      Mistake(path, fmt::format("must be a number, found {}", JsonTypeName(v)));
      return std::nullopt;
    }
    if (!v.is_number_integer()) {
      Mistake(path, fmt::format("{} is not a whole number{}", v.dump(),
                                unit.empty() ? "" : fmt::format(" of {}", unit)));
      return std::nullopt;
    }
    const bool in_range = v.is_number_unsigned() ? v.get<uint64_t>() <= static_cast<uint64_t>(hi) &&
                                                       static_cast<int64_t>(v.get<uint64_t>()) >= lo
                                                 : v.get<int64_t>() >= lo && v.get<int64_t>() <= hi;
    if (!in_range) {
      const std::string u = unit.empty() ? "" : fmt::format(" {}", unit);
      Mistake(path, fmt::format("{}{} is outside {} to {}{}", v.dump(), u, lo, hi, u));
      return std::nullopt;
    }
    return v.get<int64_t>();
  }

  std::optional<double> Number(const json& v, const std::string& path, double lo_exclusive,
                               double hi, std::string_view unit) {
    if (!v.is_number()) {
      Mistake(path, fmt::format("must be a number, found {}", JsonTypeName(v)));
      return std::nullopt;
    }
    const double x = v.get<double>();
    if (!(x > lo_exclusive && x <= hi)) {
      Mistake(path,
              fmt::format("{} {} is outside ({}, {}] {}", v.dump(), unit, lo_exclusive, hi, unit));
      return std::nullopt;
    }
    return x;
  }

  std::optional<std::chrono::milliseconds> Milliseconds(const json& v, const std::string& path,
                                                        int64_t lo, int64_t hi) {
    auto ms = Integer(v, path, lo, hi, "ms");
    if (!ms) return std::nullopt;
    return std::chrono::milliseconds(*ms);
  }

  // A file path: relative ones are resolved against the configuration file's folder.
  std::optional<std::string> FilePath(const json& v, const std::string& path) {
    auto text = Text(v, path);
    if (!text) return std::nullopt;
    if (text->find('\0') != std::string::npos) {
      Mistake(path, "a path must not contain a NUL character");
      return std::nullopt;
    }
    std::filesystem::path p(*text);
    if (p.is_relative()) p = folder_ / p;
    return p.lexically_normal().string();
  }

  std::vector<ConfigMistake> Take() {
    std::stable_sort(
        mistakes_.begin(), mistakes_.end(),
        [](const ConfigMistake& a, const ConfigMistake& b) { return a.line < b.line; });
    return std::move(mistakes_);
  }

 private:
  const JsonPositions& positions_;
  std::filesystem::path folder_;
  std::vector<ConfigMistake> mistakes_;
};

bool ValidMachineName(std::string_view name) {
  if (name.empty() || name.size() > 64 || name.front() == '.') return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
}

void CheckApi(Checker& c, const json& v, ApiConfig& api) {
  const std::string path = "api";
  if (!c.Object(v, path, {"socket", "tcp_port", "token_file"})) return;
  if (const json* s = c.Member(v, path, "socket", true)) {
    if (auto p = c.FilePath(*s, "api.socket")) {
      if (p->size() > kMaxSocketPathBytes) {
        c.Mistake("api.socket", fmt::format("'{}' is {} bytes; a Unix socket path holds at most {}",
                                            *p, p->size(), kMaxSocketPathBytes));
      }
      api.socket = *p;
    }
  }
  if (const json* port = c.Member(v, path, "tcp_port", false)) {
    if (auto n = c.Integer(*port, "api.tcp_port", 1, 65535, "")) {
      api.tcp_port = static_cast<uint16_t>(*n);
    }
  }
  const json* token = c.Member(v, path, "token_file", false);
  if (token) {
    if (auto p = c.FilePath(*token, "api.token_file")) api.token_file = *p;
    if (!v.contains("tcp_port")) {
      c.Mistake("api.token_file", "is only used with api.tcp_port, which is not set");
    }
  } else if (v.contains("tcp_port")) {
    c.Mistake("api.tcp_port",
              "needs api.token_file: TCP access (loopback only) requires a bearer token");
  }
}

// "HH:MM" in 24-hour local time.
std::optional<std::chrono::minutes> TimeOfDay(std::string_view s) {
  if (s.size() != 5 || s[2] != ':') return std::nullopt;
  auto digit = [&](size_t i) { return s[i] >= '0' && s[i] <= '9' ? s[i] - '0' : -1; };
  const int h1 = digit(0), h2 = digit(1), m1 = digit(3), m2 = digit(4);
  if (h1 < 0 || h2 < 0 || m1 < 0 || m2 < 0) return std::nullopt;
  const int hours = h1 * 10 + h2, minutes = m1 * 10 + m2;
  if (hours > 23 || minutes > 59) return std::nullopt;
  return std::chrono::minutes(hours * 60 + minutes);
}

void CheckQueue(Checker& c, const json& v, QueuePolicy& queue) {
  const std::string path = "queue";
  if (!c.Object(v, path,
                {"require_plate_clear", "plate_sensor_confirms_clear", "default_not_before_local",
                 "max_parts_mib"})) {
    return;
  }
  for (auto [key, out] :
       {std::pair{"require_plate_clear", &queue.require_plate_clear},
        std::pair{"plate_sensor_confirms_clear", &queue.plate_sensor_confirms_clear}}) {
    if (const json* flag = c.Member(v, path, key, false)) {
      if (flag->is_boolean()) {
        *out = flag->get<bool>();
      } else {
        c.Mistake(fmt::format("queue.{}", key),
                  fmt::format("must be true or false, found {}", Describe(*flag)));
      }
    }
  }
  if (const json* start = c.Member(v, path, "default_not_before_local", false)) {
    if (!start->is_null()) {
      auto text = c.Text(*start, "queue.default_not_before_local");
      if (text) {
        queue.default_not_before = TimeOfDay(*text);
        if (!queue.default_not_before) {
          c.Mistake("queue.default_not_before_local",
                    fmt::format("'{}' is not a time of day as HH:MM (00:00 to 23:59)", *text));
        }
      }
    }
  }
  if (const json* size = c.Member(v, path, "max_parts_mib", false)) {
    if (auto mib = c.Integer(*size, "queue.max_parts_mib", 1, kMostMaxPartsMib, "MiB")) {
      queue.max_parts_bytes = static_cast<uint64_t>(*mib) << 20;
    }
  }
}

void CheckLink(Checker& c, const json& v, const std::string& path, LinkSettings& link) {
  if (!c.Object(v, path,
                {"window_frames", "heartbeat_ms", "link_timeout_ms", "retransmit_initial_ms",
                 "reconnect_max_ms"})) {
    return;
  }
  if (const json* w = c.Member(v, path, "window_frames", false)) {
    if (auto n = c.Integer(*w, MemberPath(path, "window_frames"), 1, 64, "frames")) {
      link.window_frames = static_cast<uint16_t>(*n);
    }
  }
  auto ms = [&](std::string_view key, int64_t lo, int64_t hi, std::chrono::milliseconds& out) {
    if (const json* m = c.Member(v, path, key, false)) {
      if (auto d = c.Milliseconds(*m, MemberPath(path, key), lo, hi)) out = *d;
    }
  };
  ms("heartbeat_ms", 10, 10'000, link.heartbeat);
  ms("link_timeout_ms", 100, 600'000, link.link_timeout);
  ms("retransmit_initial_ms", 1, 60'000, link.retransmit_initial);
  ms("reconnect_max_ms", 100, 3'600'000, link.reconnect_max);
  if (link.link_timeout <= 2 * link.heartbeat) {
    c.Mistake(MemberPath(path, "link_timeout_ms"),
              fmt::format("{} ms must be more than twice heartbeat_ms ({} ms), or a quiet but "
                          "healthy link would count as lost",
                          link.link_timeout.count(), link.heartbeat.count()));
  }
}

void CheckEnvelope(Checker& c, const json& v, const std::string& path, MachineConfig& m) {
  if (!v.is_array() || v.size() != 3) {
    c.Mistake(path, fmt::format("must be [x, y, z] in mm, found {}",
                                v.is_array() ? fmt::format("{} values", v.size())
                                             : std::string(JsonTypeName(v))));
    return;
  }
  for (size_t i = 0; i < 3; ++i) {
    if (auto x = c.Number(v[i], ElementPath(path, i), 0.0, 5000.0, "mm")) m.envelope_mm[i] = *x;
  }
}

void CheckMachine(Checker& c, const json& v, const std::string& path, MachineConfig& m) {
  if (!c.Object(v, path, {"name", "device", "baud", "link", "profile", "envelope_mm"})) return;
  if (const json* name = c.Member(v, path, "name", true)) {
    if (auto s = c.Text(*name, MemberPath(path, "name"))) {
      if (ValidMachineName(*s)) {
        m.name = *s;
      } else {
        c.Mistake(MemberPath(path, "name"),
                  fmt::format("'{}' is not a machine name: 1 to 64 of A-Z a-z 0-9 _ - . and not "
                              "starting with '.'",
                              *s));
      }
    }
  }
  if (const json* device = c.Member(v, path, "device", true)) {
    if (auto s = c.Text(*device, MemberPath(path, "device"))) {
      constexpr std::string_view kUsb = "usb-serial:";
      if (s->starts_with(kUsb)) {
        if (s->size() == kUsb.size()) {
          c.Mistake(MemberPath(path, "device"), "usb-serial: needs the adapter's serial number");
        }
        m.device = *s;
      } else if (!s->starts_with("/")) {
        c.Mistake(MemberPath(path, "device"),
                  fmt::format("'{}' must be an absolute device path (/dev/ttyUSB0, "
                              "/dev/serial/by-id/...) or usb-serial:SERIAL",
                              *s));
      } else {
        m.device = std::filesystem::path(*s).lexically_normal().string();
      }
    }
  }
  if (const json* baud = c.Member(v, path, "baud", false)) {
    const std::string bpath = MemberPath(path, "baud");
    if (!baud->is_number_unsigned()) {
      c.Mistake(bpath, fmt::format("must be a whole number of baud, found {}", Describe(*baud)));
    } else {
      const uint64_t rate = baud->get<uint64_t>();
      auto rates = SupportedBaudRates();
      if (std::find(rates.begin(), rates.end(), rate) == rates.end()) {
        c.Mistake(bpath, fmt::format("{} is not a supported rate (supported: {})", rate,
                                     fmt::join(rates, ", ")));
      } else {
        m.baud = static_cast<uint32_t>(rate);
      }
    }
  }
  if (const json* link = c.Member(v, path, "link", false)) {
    CheckLink(c, *link, MemberPath(path, "link"), m.link);
  }
  if (const json* profile = c.Member(v, path, "profile", true)) {
    if (auto s = c.Text(*profile, MemberPath(path, "profile"))) {
      if (s->size() > 64) {
        c.Mistake(MemberPath(path, "profile"), "a profile name has at most 64 bytes");
      }
      m.profile = *s;
    }
  }
  if (const json* envelope = c.Member(v, path, "envelope_mm", true)) {
    CheckEnvelope(c, *envelope, MemberPath(path, "envelope_mm"), m);
  }
}

void CheckMachines(Checker& c, const json& v, Config& config) {
  if (!v.is_array()) {
    c.Mistake("machines", fmt::format("must be an array of machines, found {}", JsonTypeName(v)));
    return;
  }
  if (v.empty()) c.Mistake("machines", "lists no machine; fdmd needs at least one");
  if (v.size() > kMaxMachines) {
    c.Mistake("machines", fmt::format("lists {} machines; at most {}", v.size(), kMaxMachines));
    return;
  }
  std::map<std::string, std::string> names;  // name -> path of its first machine
  for (size_t i = 0; i < v.size(); ++i) {
    const std::string path = ElementPath("machines", i);
    MachineConfig m;
    CheckMachine(c, v[i], path, m);
    if (!m.name.empty()) {
      auto [it, added] = names.emplace(m.name, path);
      if (!added) {
        c.Mistake(MemberPath(path, "name"),
                  fmt::format("'{}' is already the name of {}", m.name, it->second));
      }
    }
    config.machines.push_back(std::move(m));
  }
}

// The parse error's place in the text and nlohmann-json's reason without its prefix.
ConfigMistake SyntaxMistake(std::string_view text, const json::parse_error& e) {
  const size_t end = std::min<size_t>(e.byte == 0 ? 0 : e.byte - 1, text.size());
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + end, '\n'));
  std::string what = e.what();
  if (auto colon = what.find(": "); colon != std::string::npos) what.erase(0, colon + 2);
  return {"", line, "not valid JSON: " + what};
}

}  // namespace

const MachineConfig* Config::FindMachine(std::string_view name) const {
  for (const MachineConfig& m : machines) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

std::string ConfigMistake::Format(std::string_view file) const {
  std::string out(file);
  if (line > 0) out += fmt::format(":{}", line);
  out += ": ";
  if (!key_path.empty()) out += key_path + ": ";
  out += message;
  return out;
}

std::span<const uint32_t> SupportedBaudRates() { return kBaudRates; }

ConfigCheck ParseConfig(std::string_view text, const std::string& file) {
  ConfigCheck check;
  if (!IsValidUtf8(text)) {
    check.mistakes.push_back({"", 0, "is not valid UTF-8 text"});
    return check;
  }
  json doc;
  try {
    doc = json::parse(text, nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    check.mistakes.push_back(SyntaxMistake(text, e));
    return check;
  }
  const JsonPositions positions = FindJsonPositions(text);
  Checker c(positions, std::filesystem::path(file).parent_path());
  for (const RepeatedKey& r : positions.repeated) {
    c.Mistake(r.key_path, fmt::format("key given twice (first on line {})", r.first_line));
  }

  Config config;
  config.file = file;
  if (c.Object(doc, "", {"state_directory", "calibration_db", "api", "machines", "queue"})) {
    if (const json* dir = c.Member(doc, "", "state_directory", true)) {
      if (auto p = c.FilePath(*dir, "state_directory")) config.state_directory = *p;
    }
    if (const json* db = c.Member(doc, "", "calibration_db", false)) {
      if (auto p = c.FilePath(*db, "calibration_db")) config.calibration_db = *p;
    }
    if (const json* api = c.Member(doc, "", "api", true)) CheckApi(c, *api, config.api);
    if (const json* queue = c.Member(doc, "", "queue", false)) CheckQueue(c, *queue, config.queue);
    if (const json* machines = c.Member(doc, "", "machines", true)) {
      CheckMachines(c, *machines, config);
    }
  }
  check.mistakes = c.Take();
  if (check.mistakes.empty()) check.config = std::move(config);
  return check;
}

Result<Config> LoadConfig(const std::string& path) {
  std::error_code ec;
  const std::string absolute = std::filesystem::absolute(path, ec).lexically_normal().string();
  if (ec) return Status::NotFound(fmt::format("{}: {}", path, ec.message()));
  FDM_ASSIGN_OR_RETURN(InputFile input, InputFile::Read(absolute, kConfigInputLimitBytes));
  ConfigCheck check = ParseConfig(input.bytes(), absolute);
  if (check.config) return std::move(*check.config);
  std::string message;
  for (const ConfigMistake& m : check.mistakes) {
    if (!message.empty()) message += '\n';
    message += m.Format(path);
  }
  return Status::DataError(std::move(message));
}

}  // namespace fdm::daemon
