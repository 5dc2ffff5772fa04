#include "fdm/hwlink/commands.h"

#include <fmt/format.h>

#include <array>
#include <iterator>
#include <limits>
#include <utility>

#include "fdm/hwlink/byte_order.h"

namespace fdm::hwlink {
namespace {

// Encoders, one per command; each appends its opcode and fields.
void Put(std::vector<uint8_t>& out, const Home& c) {
  out.push_back(static_cast<uint8_t>(Opcode::kHome));
  out.push_back(c.axes);
}
void Put(std::vector<uint8_t>& out, const SetTemperature& c) {
  out.push_back(static_cast<uint8_t>(Opcode::kSetTemperature));
  out.push_back(static_cast<uint8_t>(c.heater));
  PutLe(out, c.target_decidegrees, 2);
  out.push_back(c.wait ? 1 : 0);
}
void Put(std::vector<uint8_t>& out, const ZStep& c) {
  out.push_back(static_cast<uint8_t>(Opcode::kZStep));
  PutVarint(out, c.z_um);
  PutLe(out, c.thickness_um, 2);
}
void Put(std::vector<uint8_t>& out, const Road& c) {
  out.push_back(static_cast<uint8_t>(Opcode::kRoad));
  PutLe(out, c.width_um, 2);
  PutLe(out, c.flow_nl_s, 2);
  out.push_back(static_cast<uint8_t>(c.points.size()));
  // The first point is absolute, the others are deltas: short segments take two bytes each.
  PointUm prev{0, 0};
  for (const PointUm& p : c.points) {
    PutVarint(out, ZigZag(int64_t{p.x} - prev.x));
    PutVarint(out, ZigZag(int64_t{p.y} - prev.y));
    prev = p;
  }
}
void Put(std::vector<uint8_t>& out, const Travel& c) {
  out.push_back(static_cast<uint8_t>(Opcode::kTravel));
  PutLe(out, c.speed_dmm_s, 2);
  PutVarint(out, ZigZag(c.to.x));
  PutVarint(out, ZigZag(c.to.y));
}
void Put(std::vector<uint8_t>& out, const Dwell& c) {
  out.push_back(static_cast<uint8_t>(Opcode::kDwell));
  PutVarint(out, c.ms);
}
void Put(std::vector<uint8_t>& out, const End&) {
  out.push_back(static_cast<uint8_t>(Opcode::kEnd));
}

// Reads a signed varint that must fit an int32 after adding `base`.
bool ReadCoordinate(ByteReader& r, int64_t base, int32_t& v) {
  int64_t d = 0;
  if (!r.SignedVarint(d)) return false;
  if (d > INT64_C(1) << 33 || d < -(INT64_C(1) << 33)) return false;
  const int64_t sum = base + d;
  if (sum > std::numeric_limits<int32_t>::max() || sum < std::numeric_limits<int32_t>::min()) {
    return false;
  }
  v = static_cast<int32_t>(sum);
  return true;
}

bool Read(ByteReader& r, Home& c) { return r.U8(c.axes) && (c.axes & ~7) == 0; }
bool Read(ByteReader& r, SetTemperature& c) {
  uint8_t heater = 0, flags = 0;
  if (!r.U8(heater) || !r.U16(c.target_decidegrees) || !r.U8(flags)) return false;
  if (heater > 1 || flags > 1) return false;
  c.heater = static_cast<Heater>(heater);
  c.wait = flags == 1;
  return true;
}
bool Read(ByteReader& r, ZStep& c) {
  uint64_t z = 0;
  if (!r.Varint(z) || z > std::numeric_limits<uint32_t>::max()) return false;
  c.z_um = static_cast<uint32_t>(z);
  return r.U16(c.thickness_um);
}
bool Read(ByteReader& r, Road& c) {
  uint8_t n = 0;
  if (!r.U16(c.width_um) || !r.U16(c.flow_nl_s) || !r.U8(n) || n == 0) return false;
  c.points.resize(n);
  PointUm prev{0, 0};
  for (PointUm& p : c.points) {
    if (!ReadCoordinate(r, prev.x, p.x) || !ReadCoordinate(r, prev.y, p.y)) return false;
    prev = p;
  }
  return true;
}
bool Read(ByteReader& r, Travel& c) {
  return r.U16(c.speed_dmm_s) && ReadCoordinate(r, 0, c.to.x) && ReadCoordinate(r, 0, c.to.y);
}
bool Read(ByteReader& r, Dwell& c) {
  uint64_t ms = 0;
  if (!r.Varint(ms) || ms > std::numeric_limits<uint32_t>::max()) return false;
  c.ms = static_cast<uint32_t>(ms);
  return true;
}
bool Read(ByteReader&, End&) { return true; }

// Decodes the fields of the command type at variant index I.
template <size_t I>
bool ReadAs(ByteReader& r, Command& command) {
  std::variant_alternative_t<I, Command> c;
  if (!Read(r, c)) return false;
  command = std::move(c);
  return true;
}

// The decoder of each command, by its index in Command (opcode - 1).
using Reader = bool (*)(ByteReader&, Command&);
template <size_t... I>
constexpr std::array<Reader, sizeof...(I)> MakeReaders(std::index_sequence<I...>) {
  return {&ReadAs<I>...};
}
constexpr auto kReaders = MakeReaders(std::make_index_sequence<std::variant_size_v<Command>>{});
static_assert(static_cast<uint8_t>(Opcode::kHome) == 1 &&
              static_cast<uint8_t>(Opcode::kEnd) == kReaders.size());

// Millimetres with three decimals from micrometres.
std::string Mm(int64_t um) {
  const uint64_t magnitude = um < 0 ? 0 - static_cast<uint64_t>(um) : static_cast<uint64_t>(um);
  return fmt::format("{}{}.{:03}", um < 0 ? "-" : "", magnitude / 1000, magnitude % 1000);
}

// The name of each command, by its index in Command (opcode - 1).
constexpr std::string_view kCommandNames[] = {"HOME",   "SET_TEMPERATURE", "Z_STEP", "ROAD",
                                              "TRAVEL", "DWELL",           "END"};
static_assert(std::size(kCommandNames) == std::variant_size_v<Command>);

// The fields of each command as FormatCommand prints them after its name.
std::string Fields(const Home& c) {
  std::string axes;
  if (c.axes & kAxisX) axes += 'x';
  if (c.axes & kAxisY) axes += 'y';
  if (c.axes & kAxisZ) axes += 'z';
  return " " + (axes.empty() ? std::string("none") : axes);
}
std::string Fields(const SetTemperature& c) {
  return fmt::format(" {} {}.{}C{}", c.heater == Heater::kLiquefier ? "liquefier" : "chamber",
                     c.target_decidegrees / 10u, c.target_decidegrees % 10u, c.wait ? " wait" : "");
}
std::string Fields(const ZStep& c) {
  return " z=" + Mm(c.z_um) + "mm thickness=" + Mm(c.thickness_um) + "mm";
}
std::string Fields(const Road& c) {
  std::string s = " width=" + Mm(c.width_um) + "mm flow=" + Mm(c.flow_nl_s) + "mm3/s";
  for (const PointUm& p : c.points) s += " (" + Mm(p.x) + "," + Mm(p.y) + ")";
  return s;
}
std::string Fields(const Travel& c) {
  return fmt::format(" ({},{}) speed={}.{}mm/s", Mm(c.to.x), Mm(c.to.y), c.speed_dmm_s / 10u,
                     c.speed_dmm_s % 10u);
}
std::string Fields(const Dwell& c) { return " " + std::to_string(c.ms) + "ms"; }
std::string Fields(const End&) { return ""; }

}  // namespace

Status EncodeCommand(const Command& command, std::vector<uint8_t>& out) {
  if (const Road* road = std::get_if<Road>(&command)) {
    if (road->points.empty() || road->points.size() > 255) {
      return Status::InvalidArgument("a road needs 1 to 255 points, this one has " +
                                     std::to_string(road->points.size()));
    }
  }
  if (const Home* home = std::get_if<Home>(&command); home && (home->axes & ~7) != 0) {
    return Status::InvalidArgument("HOME axes must be a combination of x, y and z bits");
  }
  const size_t start = out.size();
  std::visit([&out](const auto& c) { Put(out, c); }, command);
  if (out.size() - start > kMaxCommandSize) {
    const size_t size = out.size() - start;
    out.resize(start);
    return Status::OutOfRange("command encodes to " + std::to_string(size) +
                              " bytes, more than the " + std::to_string(kMaxCommandSize) +
                              " a frame holds; split the road");
  }
  return Status::Ok();
}

Result<size_t> DecodeCommand(std::span<const uint8_t> bytes, Command& command) {
  ByteReader r(bytes);
  uint8_t op = 0;
  if (!r.U8(op)) return Status::DataError("empty command");
  if (op == 0 || op > kReaders.size()) {
    return Status::DataError(fmt::format("unknown opcode 0x{:02x}", op));
  }
  if (!kReaders[op - 1](r, command)) {
    return Status::DataError(
        fmt::format("malformed or truncated {} command", kCommandNames[op - 1]));
  }
  if (r.position() > kMaxCommandSize) {
    return Status::DataError("command of " + std::to_string(r.position()) +
                             " bytes, longer than a frame holds");
  }
  return r.position();
}

Result<std::vector<Command>> DecodeCommands(std::span<const uint8_t> payload) {
  std::vector<Command> commands;
  size_t pos = 0;
  while (pos < payload.size()) {
    Command c;
    Result<size_t> used = DecodeCommand(payload.subspan(pos), c);
    if (!used) {
      return used.error().WithContext("command " + std::to_string(commands.size()) + " at byte " +
                                      std::to_string(pos));
    }
    pos += *used;
    commands.push_back(std::move(c));
  }
  return commands;
}

std::string FormatCommand(const Command& command) {
  return std::string(CommandName(command)) +
         std::visit([](const auto& c) { return Fields(c); }, command);
}

std::string_view CommandName(const Command& command) { return kCommandNames[command.index()]; }

}  // namespace fdm::hwlink
