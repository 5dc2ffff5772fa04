#include "fdm/sim/link_settings.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

namespace fdm::sim {

using hwlink::Duration;
using Json = nlohmann::json;

namespace {

constexpr double kMaxDurationS = 86400.0;

std::string_view Trim(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

// A finite number that is the whole of `text`.
std::optional<double> ParseNumber(std::string_view text) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  auto [p, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || p != end || !std::isfinite(v)) return std::nullopt;
  return v;
}

Duration FromSeconds(double s) {
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}

// A number followed by its unit: the split point is the first letter.
std::pair<std::string_view, std::string_view> SplitUnit(std::string_view text) {
  size_t i = 0;
  while (i < text.size() && !std::isalpha(static_cast<unsigned char>(text[i]))) ++i;
  return {text.substr(0, i), text.substr(i)};
}

}  // namespace

std::string_view LineDirectionName(LineDirection d) {
  switch (d) {
    case LineDirection::kBoth:
      return "both";
    case LineDirection::kToMachine:
      return "to-machine";
    case LineDirection::kToHost:
      return "to-host";
  }
  return "both";
}

constexpr std::pair<FaultKind, std::string_view> kFaultNames[] = {
    {FaultKind::kDisconnect, "disconnect"},
    {FaultKind::kMute, "mute"},
    {FaultKind::kStall, "stall"},
    {FaultKind::kPowerLoss, "power-loss"},
    {FaultKind::kFilamentOut, "filament-out"},
    {FaultKind::kHeaterLiquefier, "heater-liquefier"},
    {FaultKind::kHeaterChamber, "heater-chamber"},
};

std::string_view FaultKindName(FaultKind kind) {
  for (const auto& [k, name] : kFaultNames) {
    if (k == kind) return name;
  }
  return "unknown";
}

Result<FaultKind> ParseFaultKind(std::string_view name) {
  std::string all;
  for (const auto& [k, n] : kFaultNames) {
    if (n == name) return k;
    all += all.empty() ? "" : ", ";
    all += n;
  }
  return Status::InvalidArgument(fmt::format("unknown fault '{}' (one of {})", name, all));
}

Status ValueSource::Error(std::string_view problem) const {
  std::string m = fmt::format("{}: {}", name, problem);
  return flag ? Status::InvalidArgument(std::move(m)) : Status::DataError(std::move(m));
}

Result<Duration> ParseDurationValue(const ValueSource& where, std::string_view text) {
  const auto [number, unit] = SplitUnit(Trim(text));
  const std::optional<double> v = ParseNumber(number);
  double scale = 0.0;
  if (unit == "ms") scale = 1e-3;
  if (unit == "s") scale = 1.0;
  if (unit == "min") scale = 60.0;
  if (!v || scale == 0.0) {
    return where.Error(
        fmt::format("expected a duration with its unit (250ms, 1.5s, 2min), found '{}'", text));
  }
  const double seconds = *v * scale;
  if (seconds < 0.0 || seconds > kMaxDurationS) {
    return where.Error(fmt::format("{} is outside 0s to 1 day", text));
  }
  return FromSeconds(seconds);
}

Result<double> ParseSpeedValue(const ValueSource& where, std::string_view text) {
  if (text == "max") return std::numeric_limits<double>::infinity();
  const std::optional<double> v = ParseNumber(Trim(text));
  if (!v || *v <= 0.0 || *v > 1e6) {
    return where.Error(fmt::format(
        "expected a speed factor in (0, 1000000] (simulated seconds per wall second) or "
        "'max', found '{}'",
        text));
  }
  return *v;
}

Result<uint64_t> ParseCountValue(const ValueSource& where, std::string_view text, uint64_t lo,
                                 uint64_t hi) {
  text = Trim(text);
  uint64_t v = 0;
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size() || text.empty() || v < lo || v > hi) {
    return where.Error(fmt::format("expected an integer from {} to {}, found '{}'", lo, hi, text));
  }
  return v;
}

Result<double> ParseRateValue(const ValueSource& where, std::string_view text, double hi) {
  const std::optional<double> v = ParseNumber(Trim(text));
  if (!v || *v < 0.0 || *v > hi) {
    return where.Error(fmt::format("expected a probability from 0 to {}, found '{}'", hi, text));
  }
  return *v;
}

Result<LineDirection> ParseDirectionValue(const ValueSource& where, std::string_view text) {
  for (LineDirection d :
       {LineDirection::kBoth, LineDirection::kToMachine, LineDirection::kToHost}) {
    if (text == LineDirectionName(d)) return d;
  }
  return where.Error(fmt::format("expected both, to-machine or to-host, found '{}'", text));
}

Status CheckMachineId(const ValueSource& where, std::string_view id) {
  if (id.empty() || id.size() > kMaxMachineIdBytes) {
    return where.Error(
        fmt::format("a machine id has 1 to {} bytes, this one {}", kMaxMachineIdBytes, id.size()));
  }
  for (char c : id) {
    if (c < 0x20 || c > 0x7E) {
      return where.Error("a machine id is printable ASCII (letters, digits, punctuation)");
    }
  }
  return Status::Ok();
}

Result<FaultSpec> ParseFaultFlag(const std::string& flag, std::string_view text) {
  const ValueSource where{flag, true};
  const size_t at = text.find('@');
  if (at == std::string_view::npos) {
    return where.Error(fmt::format(
        "expected KIND@WHEN[+DURATION] (disconnect@4000bytes+300ms, stall@1.5s), found '{}'",
        text));
  }
  Result<FaultKind> kind = ParseFaultKind(text.substr(0, at));
  if (!kind) return where.Error(kind.error().message());
  FaultSpec spec;
  spec.kind = *kind;
  std::string_view when = text.substr(at + 1);
  if (const size_t plus = when.find('+'); plus != std::string_view::npos) {
    FDM_ASSIGN_OR_RETURN(spec.lasts, ParseDurationValue(where, when.substr(plus + 1)));
    when = when.substr(0, plus);
  }
  if (when.ends_with("bytes")) {
    FDM_ASSIGN_OR_RETURN(spec.after_bytes, ParseCountValue(where, when.substr(0, when.size() - 5),
                                                           0, std::numeric_limits<int64_t>::max()));
  } else {
    FDM_ASSIGN_OR_RETURN(const Duration d, ParseDurationValue(where, when));
    spec.at_s = std::chrono::duration<double>(d).count();
  }
  return spec;
}

namespace {

// Reads the members of one JSON object, each at most once, and names every problem by its key.
class Members {
 public:
  Members(const Json& object, std::string prefix, std::string_view source)
      : object_(object), prefix_(std::move(prefix)), source_(source) {}

  ValueSource Where(std::string_view key) const {
    return {fmt::format("{}: {}{}", source_, prefix_, key), false};
  }
  const Json* Find(std::string_view key) const {
    auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }
  // The value's text: a string as it is, a number as JSON writes it.
  static std::string Text(const Json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

  Status CheckKnown(std::initializer_list<std::string_view> keys) const {
    for (auto it = object_.begin(); it != object_.end(); ++it) {
      bool known = false;
      for (std::string_view k : keys) known = known || it.key() == k;
      if (!known) {
        std::string list;
        for (std::string_view k : keys) list += fmt::format("{}{}", list.empty() ? "" : ", ", k);
        return Where(it.key()).Error(fmt::format("unknown key (the keys are {})", list));
      }
    }
    return Status::Ok();
  }

  Result<std::optional<uint64_t>> Count(std::string_view key, uint64_t lo, uint64_t hi) const {
    const Json* v = Find(key);
    if (!v) return std::optional<uint64_t>();
    if (!v->is_number_integer())
      return Where(key).Error(fmt::format("expected an integer, found {}", v->dump()));
    FDM_ASSIGN_OR_RETURN(uint64_t n, ParseCountValue(Where(key), Text(*v), lo, hi));
    return std::optional<uint64_t>(n);
  }
  Result<std::optional<double>> Number(std::string_view key) const {
    const Json* v = Find(key);
    if (!v) return std::optional<double>();
    if (!v->is_number())
      return Where(key).Error(fmt::format("expected a number, found {}", v->dump()));
    return std::optional<double>(v->get<double>());
  }
  Result<std::optional<bool>> Bool(std::string_view key) const {
    const Json* v = Find(key);
    if (!v) return std::optional<bool>();
    if (!v->is_boolean())
      return Where(key).Error(fmt::format("expected true or false, found {}", v->dump()));
    return std::optional<bool>(v->get<bool>());
  }
  Result<std::optional<std::string>> String(std::string_view key) const {
    const Json* v = Find(key);
    if (!v) return std::optional<std::string>();
    if (!v->is_string())
      return Where(key).Error(fmt::format("expected a string, found {}", v->dump()));
    return std::optional<std::string>(v->get<std::string>());
  }
  // A probability in [0, hi].
  Result<std::optional<double>> Rate(std::string_view key, double hi) const {
    FDM_ASSIGN_OR_RETURN(std::optional<double> v, Number(key));
    if (!v) return v;
    FDM_ASSIGN_OR_RETURN(double r, ParseRateValue(Where(key), Text(*Find(key)), hi));
    return std::optional<double>(r);
  }
  // A duration in milliseconds (the key ends in _ms).
  Result<std::optional<Duration>> Millis(std::string_view key) const {
    FDM_ASSIGN_OR_RETURN(std::optional<double> ms, Number(key));
    if (!ms) return std::optional<Duration>();
    FDM_ASSIGN_OR_RETURN(Duration d, ParseDurationValue(Where(key), fmt::format("{}ms", *ms)));
    return std::optional<Duration>(d);
  }

 private:
  const Json& object_;
  std::string prefix_;
  std::string_view source_;
};

Result<FaultSpec> ParseFaultObject(const Json& j, std::string prefix, std::string_view source) {
  Members m(j, std::move(prefix), source);
  FDM_RETURN_IF_ERROR(m.CheckKnown({"kind", "at_s", "after_bytes", "lasts_ms", "after_mm3"}));
  FDM_ASSIGN_OR_RETURN(std::optional<std::string> kind, m.String("kind"));
  if (!kind) return m.Where("kind").Error("every fault needs a kind");
  Result<FaultKind> k = ParseFaultKind(*kind);
  if (!k) return m.Where("kind").Error(k.error().message());
  FaultSpec spec;
  spec.kind = *k;
  FDM_ASSIGN_OR_RETURN(spec.at_s, m.Number("at_s"));
  if (spec.at_s && (*spec.at_s < 0.0 || *spec.at_s > kMaxDurationS)) {
    return m.Where("at_s").Error(fmt::format("{} is outside 0 to 86400 s", *spec.at_s));
  }
  FDM_ASSIGN_OR_RETURN(spec.after_bytes,
                       m.Count("after_bytes", 0, std::numeric_limits<int64_t>::max()));
  if (spec.at_s && spec.after_bytes) {
    return m.Where("after_bytes").Error("give at_s or after_bytes, not both");
  }
  FDM_ASSIGN_OR_RETURN(spec.lasts, m.Millis("lasts_ms"));
  FDM_ASSIGN_OR_RETURN(std::optional<double> mm3, m.Number("after_mm3"));
  if (mm3) {
    if (*mm3 < 0.0) return m.Where("after_mm3").Error("a volume cannot be negative");
    spec.after_mm3 = *mm3;
  }
  return spec;
}

}  // namespace

Result<FaultSpec> ParseFaultJson(std::string_view json, std::string_view source) {
  Json j = Json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    return Status::DataError(fmt::format("{}: a fault is a JSON object", source));
  }
  return ParseFaultObject(j, "", source);
}

Status ApplyLinkJson(std::string_view json, std::string_view source, LinkSettings& s) {
  Json j = Json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) {
    return Status::DataError(fmt::format("{}: link: the object is not valid JSON", source));
  }
  if (!j.is_object()) {
    return Status::DataError(
        fmt::format("{}: link: expected an object, found {}", source, j.type_name()));
  }
  Members m(j, "link.", source);
  FDM_RETURN_IF_ERROR(m.CheckKnown(
      {"machine_id", "baud_bits_per_s", "command_queue_commands", "receive_buffer_bytes",
       "link_timeout_ms", "speed_factor", "underrun_after_ms", "bit_error_rate_per_bit",
       "drop_rate_per_byte", "noise_direction", "seed", "faults", "plate_sensor", "road_gauge"}));
  FDM_ASSIGN_OR_RETURN(std::optional<std::string> id, m.String("machine_id"));
  if (id) {
    FDM_RETURN_IF_ERROR(CheckMachineId(m.Where("machine_id"), *id));
    s.machine.machine_id = *id;
  }
  FDM_ASSIGN_OR_RETURN(std::optional<uint64_t> baud,
                       m.Count("baud_bits_per_s", kMinBaud, kMaxBaud));
  if (baud) s.baud = static_cast<uint32_t>(*baud);
  FDM_ASSIGN_OR_RETURN(std::optional<uint64_t> queue,
                       m.Count("command_queue_commands", 1, kMaxQueueCommands));
  if (queue) s.machine.capacity = static_cast<uint16_t>(*queue);
  FDM_ASSIGN_OR_RETURN(
      std::optional<uint64_t> rx,
      m.Count("receive_buffer_bytes", kMinReceiveBufferBytes, hwlink::kMaxPayload));
  if (rx) s.machine.max_payload = static_cast<uint8_t>(*rx);
  FDM_ASSIGN_OR_RETURN(std::optional<Duration> timeout, m.Millis("link_timeout_ms"));
  if (timeout) {
    if (*timeout <= Duration{0}) return m.Where("link_timeout_ms").Error("must be positive");
    s.machine.link_timeout = *timeout;
  }
  if (const Json* v = m.Find("speed_factor")) {
    if (!v->is_number() && !(v->is_string() && *v == "max")) {
      return m.Where("speed_factor")
          .Error(fmt::format("expected a number or \"max\", found {}", v->dump()));
    }
    FDM_ASSIGN_OR_RETURN(s.speed, ParseSpeedValue(m.Where("speed_factor"), Members::Text(*v)));
  }
  FDM_ASSIGN_OR_RETURN(std::optional<Duration> underrun, m.Millis("underrun_after_ms"));
  if (underrun) s.underrun_after = *underrun;
  FDM_ASSIGN_OR_RETURN(std::optional<double> ber,
                       m.Rate("bit_error_rate_per_bit", kMaxBitErrorRate));
  if (ber) s.noise.bit_error_rate = *ber;
  FDM_ASSIGN_OR_RETURN(std::optional<double> drop, m.Rate("drop_rate_per_byte", kMaxDropRate));
  if (drop) s.noise.drop_rate = *drop;
  FDM_ASSIGN_OR_RETURN(std::optional<std::string> dir, m.String("noise_direction"));
  if (dir) {
    FDM_ASSIGN_OR_RETURN(s.noise.direction, ParseDirectionValue(m.Where("noise_direction"), *dir));
  }
  FDM_ASSIGN_OR_RETURN(std::optional<uint64_t> seed,
                       m.Count("seed", 0, std::numeric_limits<uint64_t>::max()));
  if (seed) s.seed = *seed;
  FDM_ASSIGN_OR_RETURN(std::optional<bool> plate, m.Bool("plate_sensor"));
  if (plate) s.plate_sensor = *plate;
  FDM_ASSIGN_OR_RETURN(std::optional<bool> gauge, m.Bool("road_gauge"));
  if (gauge) s.road_gauge = *gauge;
  if (const Json* faults = m.Find("faults")) {
    if (!faults->is_array()) {
      return m.Where("faults").Error(fmt::format("expected an array, found {}", faults->dump()));
    }
    if (faults->size() > kMaxFaults) {
      return m.Where("faults").Error(
          fmt::format("at most {} faults, found {}", kMaxFaults, faults->size()));
    }
    for (size_t i = 0; i < faults->size(); ++i) {
      const Json& f = (*faults)[i];
      const std::string prefix = fmt::format("link.faults[{}].", i);
      if (!f.is_object()) {
        return Status::DataError(fmt::format("{}: {}: expected an object", source, prefix));
      }
      FDM_ASSIGN_OR_RETURN(FaultSpec spec, ParseFaultObject(f, prefix, source));
      s.faults.push_back(spec);
    }
  }
  return Status::Ok();
}

}  // namespace fdm::sim
