#include "fdm/sim/gcode_reader.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "fdm/sim/material.h"

namespace fdm::sim {
namespace {

constexpr size_t kMaxLineBytes = 64 * 1024;
constexpr int kMaxWords = 64;
constexpr double kMaxValue = 1e6;
constexpr size_t kMaxRoadPoints = 20;  // keeps an encoded ROAD within a frame's 240 bytes

struct Word {
  char letter = 0;
  double value = 0.0;
  std::string_view text;
};

class Reader {
 public:
  Reader(std::string_view name, const GcodeOptions& o, const CommandSink& sink)
      : name_(name),
        options_(o),
        sink_(sink),
        filament_mm2_(M_PI / 4 * o.filament_diameter_mm * o.filament_diameter_mm) {}

  Status Line(std::string_view line, uint64_t n) {
    line_ = n;
    if (line.size() > kMaxLineBytes) {
      return Error(fmt::format("the line is {} bytes long, more than the {} allowed", line.size(),
                               kMaxLineBytes));
    }
    if (IsTextCode(line)) {
      ++summary_.skipped_codes;  // M117 and M118 carry free text for a display
      return Status::Ok();
    }
    std::array<Word, kMaxWords> words;
    int count = 0;
    size_t i = 0;
    while (i < line.size()) {
      const char c = line[i];
      if (c == ';') break;
      if (c == '*') break;  // checksum
      if (c == ' ' || c == '\t' || c == '\r') {
        ++i;
        continue;
      }
      if (c == '(') {
        const size_t close = line.find(')', i);
        if (close == std::string_view::npos) return Error("a comment in parentheses is not closed");
        i = close + 1;
        continue;
      }
      if (!std::isalpha(static_cast<unsigned char>(c))) {
        return Error(fmt::format("expected a word (a letter and a number), found '{}'",
                                 line.substr(i, std::min<size_t>(16, line.size() - i))));
      }
      // The number runs to the first character that cannot be part of one (G-code numbers have
      // no exponent, so "X1E5" is two words).
      size_t end = i + 1;
      while (end < line.size() && (std::isdigit(static_cast<unsigned char>(line[end])) ||
                                   line[end] == '.' || line[end] == '-' || line[end] == '+')) {
        ++end;
      }
      const bool separated = end == line.size() || line[end] == ' ' || line[end] == '\t' ||
                             line[end] == ';' || line[end] == '(' || line[end] == '*' ||
                             line[end] == '\r';
      if (end == i + 1 || !(separated || std::isalpha(static_cast<unsigned char>(line[end])))) {
        const size_t stop = std::min(line.find_first_of(" \t;(*\r", i), line.size());
        return Error(
            fmt::format("'{}' is not a number", line.substr(i, std::min<size_t>(32, stop - i))));
      }
      if (count == kMaxWords) return Error(fmt::format("more than {} words", kMaxWords));
      Word& w = words[count++];
      w.letter = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      w.text = line.substr(i, end - i);
      std::string_view num = line.substr(i + 1, end - i - 1);
      if (!num.empty() && num[0] == '+') num.remove_prefix(1);
      const char* first = num.data();
      const char* last = num.data() + num.size();
      auto [ptr, ec] = std::from_chars(first, last, w.value);
      if (num.empty() || ec != std::errc() || ptr != last || !std::isfinite(w.value) ||
          std::abs(w.value) > kMaxValue) {
        return Error(fmt::format("'{}' is not a number within +-{:g}", w.text, kMaxValue));
      }
      i = end;
    }
    if (count == 0) return Status::Ok();
    int first = 0;
    if (words[0].letter == 'N') first = 1;  // a line number
    if (first == count) return Status::Ok();
    return Code(std::span<const Word>(words.data() + first, count - first));
  }

  // The end of the file is the end of the program.
  Status Finish() {
    FDM_RETURN_IF_ERROR(FlushRoad());
    return Emit(hwlink::End{});
  }
  const GcodeSummary& summary() const { return summary_; }

 private:
  // M117 or M118 (after an optional line number): messages whose text is not words.
  static bool IsTextCode(std::string_view line) {
    size_t i = line.find_first_not_of(" \t");
    if (i == std::string_view::npos) return false;
    if (line[i] == 'N' || line[i] == 'n') {
      i = line.find_first_of(" \t", i);
      if (i == std::string_view::npos) return false;
      i = line.find_first_not_of(" \t", i);
      if (i == std::string_view::npos) return false;
    }
    std::string_view rest = line.substr(i);
    for (std::string_view code : {"M117", "M118", "m117", "m118"}) {
      if (rest.substr(0, 4) == code &&
          (rest.size() == 4 || !std::isdigit(static_cast<unsigned char>(rest[4])))) {
        return true;
      }
    }
    return false;
  }

  Status Error(std::string what) const {
    return Status::DataError(fmt::format("{}:{}: {}", name_, line_, what));
  }

  static std::optional<double> Get(std::span<const Word> args, char letter) {
    for (const Word& w : args) {
      if (w.letter == letter) return w.value;
    }
    return std::nullopt;
  }

  Status Emit(const hwlink::Command& c) {
    if (summary_.commands >= options_.max_commands) {
      return Error(fmt::format("more than {} commands", options_.max_commands));
    }
    ++summary_.commands;
    return sink_(c, line_);
  }

  Status FlushRoad() {
    if (!road_) return Status::Ok();
    hwlink::Road r = std::move(*road_);
    road_.reset();
    ++summary_.roads;
    // Reported with the line the road started on.
    const uint64_t now = line_;
    line_ = road_line_;
    Status s = Emit(r);
    line_ = now;
    return s;
  }

  Status Code(std::span<const Word> words) {
    const Word& head = words[0];
    std::span<const Word> args = words.subspan(1);
    if (head.letter == 'T') {
      ++summary_.skipped_codes;
      return Status::Ok();
    }
    if (head.letter != 'G' && head.letter != 'M') {
      return Error(fmt::format("'{}' is not a G or M code", head.text));
    }
    if (head.value != std::floor(head.value)) {
      // G29.1 and the like: subcodes of codes that do not build.
      ++summary_.skipped_codes;
      return Status::Ok();
    }
    const int code = static_cast<int>(head.value);
    if (head.letter == 'G') {
      switch (code) {
        case 0:
        case 1:
          return Move(args);
        case 4: {
          FDM_RETURN_IF_ERROR(FlushRoad());
          const double ms = Get(args, 'P').value_or(0.0) + 1000.0 * Get(args, 'S').value_or(0.0);
          if (ms < 0) return Error("G4 with a negative time");
          return Emit(hwlink::Dwell{static_cast<uint32_t>(std::lround(std::min(ms, 4e9)))});
        }
        case 20:
          unit_mm_ = 25.4;
          return Status::Ok();
        case 21:
          unit_mm_ = 1.0;
          return Status::Ok();
        case 28: {
          FDM_RETURN_IF_ERROR(FlushRoad());
          uint8_t axes = 0;
          if (Get(args, 'X')) axes |= hwlink::kAxisX;
          if (Get(args, 'Y')) axes |= hwlink::kAxisY;
          if (Get(args, 'Z')) axes |= hwlink::kAxisZ;
          if (axes == 0) axes = hwlink::kAxisX | hwlink::kAxisY | hwlink::kAxisZ;
          if (axes & hwlink::kAxisX) x_ = 0;
          if (axes & hwlink::kAxisY) y_ = 0;
          if (axes & hwlink::kAxisZ) z_ = 0;
          return Emit(hwlink::Home{axes});
        }
        case 90:
          absolute_ = absolute_e_ = true;
          return Status::Ok();
        case 91:
          absolute_ = absolute_e_ = false;
          return Status::Ok();
        case 92: {
          const bool any = !args.empty();
          if (!any || Get(args, 'X')) x_ = Get(args, 'X').value_or(0.0) * unit_mm_;
          if (!any || Get(args, 'Y')) y_ = Get(args, 'Y').value_or(0.0) * unit_mm_;
          if (!any || Get(args, 'Z')) z_ = Get(args, 'Z').value_or(0.0) * unit_mm_;
          if (!any || Get(args, 'E')) e_ = Get(args, 'E').value_or(0.0) * unit_mm_;
          return Status::Ok();
        }
        default:
          ++summary_.skipped_codes;
          return Status::Ok();
      }
    }
    switch (code) {
      case 82:
        absolute_e_ = true;
        return Status::Ok();
      case 83:
        absolute_e_ = false;
        return Status::Ok();
      case 104:
      case 109:
        return Temperature(args, hwlink::Heater::kLiquefier, code == 109, head.text);
      case 140:
      case 190:
        return Temperature(args, hwlink::Heater::kChamber, code == 190, head.text);
      default:
        ++summary_.skipped_codes;
        return Status::Ok();
    }
  }

  Status Temperature(std::span<const Word> args, hwlink::Heater heater, bool wait,
                     std::string_view code) {
    std::optional<double> t = Get(args, 'S');
    if (!t) t = Get(args, 'R');
    if (!t) {
      ++summary_.skipped_codes;  // M104 without a temperature: nothing to set
      return Status::Ok();
    }
    if (*t < 0 || *t > 500) {
      return Error(fmt::format("{} temperature {:g} C is outside 0 to 500 C", code, *t));
    }
    FDM_RETURN_IF_ERROR(FlushRoad());
    return Emit(
        hwlink::SetTemperature{heater, static_cast<uint16_t>(std::lround(*t * 10.0)), wait});
  }

  Status Move(std::span<const Word> args) {
    if (auto f = Get(args, 'F')) {
      if (!(*f > 0)) return Error(fmt::format("feed rate F{:g} is not positive", *f));
      feed_mm_s_ = *f * unit_mm_ / 60.0;
    }
    double nx = x_, ny = y_, nz = z_, ne = e_;
    auto axis = [&](char letter, double& now, bool absolute) {
      if (auto v = Get(args, letter)) now = (absolute ? 0.0 : now) + *v * unit_mm_;
    };
    axis('X', nx, absolute_);
    axis('Y', ny, absolute_);
    axis('Z', nz, absolute_);
    axis('E', ne, absolute_e_);
    const double de = ne - e_;
    const double length = std::hypot(nx - x_, ny - y_);
    const bool xy = length > 1e-9;
    Status s = Status::Ok();
    if (xy && de > 0.0) {
      s = Road(nx, ny, nz, de * filament_mm2_, length);
    } else if (xy) {
      s = Travel(nx, ny);
    }
    x_ = nx;
    y_ = ny;
    z_ = nz;
    e_ = ne;
    return s;
  }

  Status Point(double& v, std::string_view axis, int32_t& out) {
    const double um = std::round(v * 1000.0);
    if (um < INT32_MIN || um > INT32_MAX) {
      return Error(fmt::format("{} {:.3f} mm is beyond the machine's coordinates", axis, v));
    }
    out = static_cast<int32_t>(um);
    return Status::Ok();
  }

  Status Travel(double nx, double ny) {
    FDM_RETURN_IF_ERROR(FlushRoad());
    hwlink::Travel t;
    FDM_RETURN_IF_ERROR(Point(nx, "x", t.to.x));
    FDM_RETURN_IF_ERROR(Point(ny, "y", t.to.y));
    // Before any F, as fast as the command allows: the axes' limits decide.
    t.speed_dmm_s =
        feed_mm_s_ > 0.0
            ? static_cast<uint16_t>(std::clamp(std::lround(feed_mm_s_ * 10.0), 1L, 65535L))
            : uint16_t{65535};
    ++summary_.travels;
    return Emit(t);
  }

  Status Road(double nx, double ny, double nz, double volume_mm3, double length_mm) {
    if (!(feed_mm_s_ > 0.0)) return Error("an extruding move before any feed rate F");
    if (nz < 0.0) return Error(fmt::format("a road at z {:.3f} mm, below the platform", nz));
    const int64_t z_um = std::lround(nz * 1000.0);
    if (z_um != layer_z_um_) {
      if (z_um < layer_z_um_) {
        return Error(
            fmt::format("a road at z {:.3f} mm, below the previous layer's {:.3f} mm: "
                        "the simulator builds upward",
                        nz, layer_z_um_ * 1e-3));
      }
      const int64_t h_um = z_um - std::max<int64_t>(layer_z_um_, 0);
      if (h_um > 65535 || z_um > UINT32_MAX) {
        return Error(fmt::format("a layer {:.3f} mm thick at z {:.3f} mm", h_um * 1e-3, nz));
      }
      FDM_RETURN_IF_ERROR(FlushRoad());
      layer_z_um_ = z_um;
      thickness_mm_ = h_um * 1e-3;
      ++summary_.z_steps;
      FDM_RETURN_IF_ERROR(
          Emit(hwlink::ZStep{static_cast<uint32_t>(z_um), static_cast<uint16_t>(h_um)}));
    }
    if (thickness_mm_ <= 0.0) return Error("a road on the platform, at z 0");
    const double area = volume_mm3 / length_mm;
    const double width = area / thickness_mm_ + kStadiumSides * thickness_mm_;
    const double flow = area * feed_mm_s_;
    const int64_t w_um = std::lround(width * 1000.0), q_nl = std::lround(flow * 1000.0);
    if (w_um > 65535 || w_um < 1) {
      return Error(
          fmt::format("a road {:.3f} mm wide, outside the ROAD command's 0.001 to "
                      "65.535 mm",
                      width));
    }
    if (q_nl > 65535 || q_nl < 1) {
      return Error(
          fmt::format("a road's flow of {:.3f} mm3/s (F {:.1f} mm/s, {:.4f} mm2) is "
                      "outside the ROAD command's 0.001 to 65.535 mm3/s",
                      flow, feed_mm_s_, area));
    }
    summary_.extruded_mm3 += volume_mm3;
    hwlink::PointUm p;
    FDM_RETURN_IF_ERROR(Point(nx, "x", p.x));
    FDM_RETURN_IF_ERROR(Point(ny, "y", p.y));
    if (road_ && (road_->width_um != w_um || road_->flow_nl_s != q_nl ||
                  road_->points.size() >= kMaxRoadPoints)) {
      FDM_RETURN_IF_ERROR(FlushRoad());
    }
    if (!road_) {
      road_ = hwlink::Road{static_cast<uint16_t>(w_um), static_cast<uint16_t>(q_nl), {}};
      road_line_ = line_;
    }
    road_->points.push_back(p);
    return Status::Ok();
  }

  std::string_view name_;
  const GcodeOptions& options_;
  const CommandSink& sink_;
  double filament_mm2_;
  uint64_t line_ = 0;
  double unit_mm_ = 1.0;
  bool absolute_ = true, absolute_e_ = true;
  double x_ = 0, y_ = 0, z_ = 0, e_ = 0;
  double feed_mm_s_ = 0.0;
  int64_t layer_z_um_ = -1;  // z of the last layer's roads; -1 before the first
  double thickness_mm_ = 0.0;
  std::optional<hwlink::Road> road_;
  uint64_t road_line_ = 0;
  GcodeSummary summary_;
};

}  // namespace

Result<GcodeSummary> ReadGcode(std::string_view text, std::string_view name,
                               const GcodeOptions& options, const CommandSink& sink) {
  if (!(options.filament_diameter_mm >= 0.1 && options.filament_diameter_mm <= 10.0)) {
    return Status::InvalidArgument(fmt::format("filament diameter {} mm is outside 0.1 to 10 mm",
                                               options.filament_diameter_mm));
  }
  Reader reader(name, options, sink);
  uint64_t n = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    FDM_RETURN_IF_ERROR(reader.Line(text.substr(pos, end - pos), ++n));
    pos = end + 1;
  }
  FDM_RETURN_IF_ERROR(reader.Finish());
  GcodeSummary s = reader.summary();
  s.lines = n;
  return s;
}

}  // namespace fdm::sim
