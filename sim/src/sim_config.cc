#include "fdm/sim/sim_config.h"

#include <charconv>
#include <cmath>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "fdm/common/input_file.h"

namespace fdm::sim {
namespace {

using nlohmann::json;

constexpr int kMaxDepth = 16;

const ModelField* FindField(std::string_view key) {
  for (const ModelField& f : ModelFields()) {
    if (f.key == key) return &f;
  }
  return nullptr;
}

std::string KnownKeys() {
  std::string s;
  for (const ModelField& f : ModelFields()) {
    if (!s.empty()) s += ", ";
    s += f.key;
  }
  return s;
}

// Checks nesting depth and duplicate keys while parsing (nlohmann keeps the last duplicate).
struct Checker {
  std::string error;
  std::vector<std::vector<std::string>> keys;
  bool operator()(int depth, json::parse_event_t event, json& parsed) {
    if (!error.empty()) return false;
    if (depth > kMaxDepth) {
      error = fmt::format("nested deeper than {} levels", kMaxDepth);
      return false;
    }
    if (event == json::parse_event_t::object_start) keys.emplace_back();
    if (event == json::parse_event_t::object_end && !keys.empty()) keys.pop_back();
    if (event == json::parse_event_t::key && !keys.empty()) {
      const std::string k = parsed.get<std::string>();
      for (const std::string& seen : keys.back()) {
        if (seen == k) {
          error = fmt::format("key \"{}\" appears twice in one object", k);
          return false;
        }
      }
      keys.back().push_back(k);
    }
    return true;
  }
};

}  // namespace

Result<SimConfig> ParseSimConfig(std::string_view text, std::string_view name) {
  Checker checker;
  json doc = json::parse(
      text.begin(), text.end(),
      [&checker](int depth, json::parse_event_t e, json& j) { return checker(depth, e, j); },
      /*allow_exceptions=*/false);
  if (!checker.error.empty()) return Status::DataError(fmt::format("{}: {}", name, checker.error));
  if (doc.is_discarded()) {
    return Status::DataError(fmt::format("{}: not a JSON document", name));
  }
  if (!doc.is_object()) {
    return Status::DataError(fmt::format("{}: the configuration must be a JSON object", name));
  }
  SimConfig config;
  for (auto& [key, value] : doc.items()) {
    if (key == "link") {
      if (!value.is_object()) {
        return Status::DataError(fmt::format("{}: \"link\" must be an object", name));
      }
      config.link_json = value.dump();
    } else if (key == "machine") {
      if (!value.is_object()) {
        return Status::DataError(fmt::format("{}: \"machine\" must be an object", name));
      }
      for (auto& [k, v] : value.items()) {
        const ModelField* f = FindField(k);
        if (f == nullptr) {
          return Status::DataError(
              fmt::format("{}: machine.{} is not a setting (known: {})", name, k, KnownKeys()));
        }
        if (!v.is_number()) {
          return Status::DataError(fmt::format("{}: machine.{} must be a number", name, k));
        }
        f->ref(config.model) = v.get<double>();
      }
    } else {
      return Status::DataError(fmt::format(
          "{}: \"{}\" is not a section of the configuration (known: machine, link)", name, key));
    }
  }
  if (Status s = Validate(config.model); !s.ok()) {
    return Status::DataError(fmt::format("{}: {}", name, s.message()));
  }
  return config;
}

Result<SimConfig> ReadSimConfig(const std::string& path) {
  FDM_ASSIGN_OR_RETURN(InputFile file, InputFile::Read(path, kTableInputLimitBytes));
  return ParseSimConfig(file.bytes(), path);
}

Status ApplyModelSetting(std::string_view setting, MachineModel& model) {
  const size_t eq = setting.find('=');
  if (eq == std::string_view::npos) {
    return Status::InvalidArgument(
        fmt::format("--set {}: expected KEY=VALUE, e.g. x_max_speed_mm_s=200", setting));
  }
  const std::string_view key = setting.substr(0, eq), text = setting.substr(eq + 1);
  const ModelField* f = FindField(key);
  if (f == nullptr) {
    return Status::InvalidArgument(
        fmt::format("--set: {} is not a setting (known: {})", key, KnownKeys()));
  }
  double v = 0.0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size() || !std::isfinite(v)) {
    return Status::InvalidArgument(fmt::format("--set {}: '{}' is not a number", key, text));
  }
  MachineModel copy = model;
  f->ref(copy) = v;
  if (Status s = Validate(copy); !s.ok()) {
    return Status::InvalidArgument(fmt::format("--set: {}", s.message()));
  }
  model = copy;
  return Status::Ok();
}

}  // namespace fdm::sim
