#include "fdm/hwlink/program_file.h"

#include <fmt/format.h>

#include <cstring>

#include "fdm/common/atomic_file.h"
#include "fdm/common/input_file.h"
#include "fdm/common/utf8.h"
#include "fdm/hwlink/byte_order.h"
#include "fdm/hwlink/crc32.h"

namespace fdm::hwlink {
namespace {

constexpr size_t kLayerEntryBytes = 4 + 8 + 8 + 8;
constexpr size_t kMinimumFileBytes = 8 + 2 + 2 + 4 + 4 + 8 + 8 + 4;

Status PutString(std::vector<uint8_t>& out, std::string_view s, std::string_view field) {
  if (s.size() > 0xFFFF) {
    return Status::InvalidArgument(
        fmt::format("program {}: {} bytes, more than 65535", field, s.size()));
  }
  if (!IsValidUtf8(s)) {
    return Status::InvalidArgument(fmt::format("program {}: not valid UTF-8", field));
  }
  PutLe(out, s.size(), 2);
  out.insert(out.end(), s.begin(), s.end());
  return Status::Ok();
}

Status PutHeader(std::vector<uint8_t>& out, const ProgramHeader& h) {
  PutLe(out, h.resolution_nm, 4);
  FDM_RETURN_IF_ERROR(PutString(out, h.machine, "machine"));
  FDM_RETURN_IF_ERROR(PutString(out, h.profile, "profile"));
  FDM_RETURN_IF_ERROR(PutString(out, h.calibration, "calibration"));
  FDM_RETURN_IF_ERROR(PutString(out, h.method, "method"));
  if (h.parts.size() > 0xFFFF) {
    return Status::InvalidArgument(fmt::format("{} source parts, more than 65535", h.parts.size()));
  }
  PutLe(out, h.parts.size(), 2);
  for (const SourcePart& p : h.parts) {
    FDM_RETURN_IF_ERROR(PutString(out, p.name, "part name"));
    out.push_back(static_cast<uint8_t>(p.hash_kind));
    PutLe(out, p.hash, 8);
    PutLe(out, p.bytes, 8);
  }
  const ProgramTotals& t = h.totals;
  PutLe(out, t.z_steps, 4);
  PutLe(out, t.roads, 8);
  PutLe(out, t.deposition_um, 8);
  PutLe(out, t.travel_um, 8);
  PutLe(out, t.volume_nl, 8);
  PutLe(out, t.estimated_ms, 8);
  return Status::Ok();
}

// Reads fields from the file's bytes; every failure names the field and where it starts.
class FieldReader {
 public:
  FieldReader(std::span<const uint8_t> bytes, size_t base) : r_(bytes), base_(base) {}

  Status Int(uint64_t& v, size_t n, std::string_view field) {
    const size_t at = base_ + r_.position();
    if (!r_.Le(n, v)) return Truncated(field, at);
    return Status::Ok();
  }
  template <typename T>
  Status Narrow(T& v, std::string_view field) {
    uint64_t w = 0;
    FDM_RETURN_IF_ERROR(Int(w, sizeof(T), field));
    v = static_cast<T>(w);
    return Status::Ok();
  }
  Status String(std::string& s, std::string_view field) {
    const size_t at = base_ + r_.position();
    uint16_t n = 0;
    std::string_view text;
    if (!r_.U16(n) || !r_.Text(n, text)) return Truncated(field, at);
    if (!IsValidUtf8(text)) {
      return Status::DataError(
          fmt::format("program file: {} at byte {} is not valid UTF-8", field, at));
    }
    s.assign(text);
    return Status::Ok();
  }
  size_t position() const { return base_ + r_.position(); }
  size_t remaining() const { return r_.remaining(); }

 private:
  static Status Truncated(std::string_view field, size_t at) {
    return Status::DataError(
        fmt::format("program file: {} at byte {} runs past its section", field, at));
  }
  ByteReader r_;
  size_t base_;
};

Status ReadHeader(FieldReader& r, ProgramHeader& h) {
  FDM_RETURN_IF_ERROR(r.Narrow(h.resolution_nm, "resolution"));
  if (h.resolution_nm != 1000) {
    return Status::DataError(
        fmt::format("program file: resolution {} nm; this program reads 1000 nm (micrometres)",
                    h.resolution_nm));
  }
  FDM_RETURN_IF_ERROR(r.String(h.machine, "machine"));
  FDM_RETURN_IF_ERROR(r.String(h.profile, "profile"));
  FDM_RETURN_IF_ERROR(r.String(h.calibration, "calibration"));
  FDM_RETURN_IF_ERROR(r.String(h.method, "method"));
  uint16_t parts = 0;
  FDM_RETURN_IF_ERROR(r.Narrow(parts, "part count"));
  for (uint16_t i = 0; i < parts; ++i) {
    SourcePart p;
    FDM_RETURN_IF_ERROR(r.String(p.name, "part name"));
    const size_t at = r.position();
    uint8_t kind = 0;
    FDM_RETURN_IF_ERROR(r.Narrow(kind, "part hash kind"));
    if (kind != static_cast<uint8_t>(PartHash::kFnv1a64)) {
      return Status::DataError(
          fmt::format("program file: part {} hash kind {} at byte {} is unknown", i, kind, at));
    }
    p.hash_kind = PartHash::kFnv1a64;
    FDM_RETURN_IF_ERROR(r.Narrow(p.hash, "part hash"));
    FDM_RETURN_IF_ERROR(r.Narrow(p.bytes, "part size"));
    h.parts.push_back(std::move(p));
  }
  ProgramTotals& t = h.totals;
  FDM_RETURN_IF_ERROR(r.Narrow(t.z_steps, "z steps"));
  FDM_RETURN_IF_ERROR(r.Narrow(t.roads, "roads"));
  FDM_RETURN_IF_ERROR(r.Narrow(t.deposition_um, "deposition length"));
  FDM_RETURN_IF_ERROR(r.Narrow(t.travel_um, "travel length"));
  FDM_RETURN_IF_ERROR(r.Narrow(t.volume_nl, "volume"));
  FDM_RETURN_IF_ERROR(r.Narrow(t.estimated_ms, "estimated time"));
  return Status::Ok();
}

// Every command decodes, there are `count` of them, and every layer entry points at a Z_STEP of
// its z, in order.
Status ValidateCommands(const ProgramFile& p, size_t commands_at) {
  std::span<const uint8_t> bytes(p.commands);
  size_t pos = 0, next_layer = 0;
  uint64_t index = 0;
  while (pos < bytes.size()) {
    Command c;
    Result<size_t> used = DecodeCommand(bytes.subspan(pos), c);
    if (!used) {
      return used.error().WithContext(
          fmt::format("program file: command {} at byte {}", index, commands_at + pos));
    }
    if (next_layer < p.layers.size() && p.layers[next_layer].byte_offset == pos) {
      const LayerEntry& e = p.layers[next_layer];
      const ZStep* z = std::get_if<ZStep>(&c);
      if (e.command != index || !z || z->z_um != e.z_um) {
        return Status::DataError(
            fmt::format("program file: layer entry {} (z {} um) does not point at its Z_STEP",
                        next_layer, e.z_um));
      }
      ++next_layer;
    }
    pos += *used;
    ++index;
  }
  if (index != p.command_count) {
    return Status::DataError(
        fmt::format("program file: the header counts {} commands, the command bytes hold {}",
                    p.command_count, index));
  }
  if (next_layer != p.layers.size()) {
    return Status::DataError(
        fmt::format("program file: layer entry {} points at byte {}, where no command starts",
                    next_layer, p.layers[next_layer].byte_offset));
  }
  return Status::Ok();
}

}  // namespace

uint64_t Fnv1a64(std::span<const uint8_t> bytes, uint64_t h) {
  for (uint8_t b : bytes) {
    h ^= b;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::span<const uint8_t> ProgramFile::Preamble() const {
  const size_t end = layers.empty() ? commands.size() : layers.front().byte_offset;
  return std::span<const uint8_t>(commands).first(end);
}

std::span<const uint8_t> ProgramFile::From(size_t step) const {
  return std::span<const uint8_t>(commands).subspan(layers.at(step).byte_offset);
}

void ProgramWriter::BeginStep(uint32_t z_um, uint64_t start_ms) {
  file_.layers.push_back({z_um, file_.command_count, file_.commands.size(), start_ms});
}

Status ProgramWriter::Add(const Command& command) {
  FDM_RETURN_IF_ERROR(EncodeCommand(command, file_.commands));
  ++file_.command_count;
  return Status::Ok();
}

ProgramFile ProgramWriter::Finish(ProgramHeader header) && {
  file_.header = std::move(header);
  return std::move(file_);
}

Result<std::vector<uint8_t>> EncodeProgramFile(const ProgramFile& program) {
  std::vector<uint8_t> header;
  FDM_RETURN_IF_ERROR(PutHeader(header, program.header));
  std::vector<uint8_t> out(kProgramMagic, kProgramMagic + sizeof kProgramMagic);
  PutLe(out, kProgramFormatVersion, 2);
  PutLe(out, 0, 2);  // flags
  PutLe(out, header.size(), 4);
  out.insert(out.end(), header.begin(), header.end());
  PutLe(out, program.layers.size(), 4);
  for (const LayerEntry& e : program.layers) {
    PutLe(out, e.z_um, 4);
    PutLe(out, e.command, 8);
    PutLe(out, e.byte_offset, 8);
    PutLe(out, e.start_ms, 8);
  }
  PutLe(out, program.command_count, 8);
  PutLe(out, program.commands.size(), 8);
  out.insert(out.end(), program.commands.begin(), program.commands.end());
  PutLe(out, Crc32(out), 4);
  return out;
}

Result<ProgramFile> DecodeProgramFile(std::span<const uint8_t> bytes) {
  if (bytes.size() < kMinimumFileBytes ||
      std::memcmp(bytes.data(), kProgramMagic, sizeof kProgramMagic) != 0) {
    return Status::DataError("not a program file (it does not start with \"FDMPROG\\n\")");
  }
  const uint32_t stored = static_cast<uint32_t>(bytes[bytes.size() - 4]) |
                          static_cast<uint32_t>(bytes[bytes.size() - 3]) << 8 |
                          static_cast<uint32_t>(bytes[bytes.size() - 2]) << 16 |
                          static_cast<uint32_t>(bytes[bytes.size() - 1]) << 24;
  const uint32_t computed = Crc32(bytes.first(bytes.size() - 4));
  if (stored != computed) {
    return Status::DataError(fmt::format(
        "program file is damaged: its CRC-32 is 0x{:08x}, its bytes give 0x{:08x}; nothing of it "
        "is used",
        stored, computed));
  }
  const std::span<const uint8_t> body = bytes.first(bytes.size() - 4);
  FieldReader top(body.subspan(8), 8);
  uint16_t version = 0, flags = 0;
  uint32_t header_bytes = 0;
  FDM_RETURN_IF_ERROR(top.Narrow(version, "format version"));
  if (version != kProgramFormatVersion) {
    return Status::DataError(
        fmt::format("program file format version {}; this program reads version {}", version,
                    kProgramFormatVersion));
  }
  FDM_RETURN_IF_ERROR(top.Narrow(flags, "flags"));
  if (flags != 0) return Status::DataError(fmt::format("program file flags {} are unknown", flags));
  FDM_RETURN_IF_ERROR(top.Narrow(header_bytes, "header length"));
  if (header_bytes > top.remaining()) {
    return Status::DataError(fmt::format(
        "program file: the header length {} runs past the end of the file", header_bytes));
  }
  ProgramFile p;
  const size_t header_at = top.position();
  FieldReader header(body.subspan(header_at, header_bytes), header_at);
  FDM_RETURN_IF_ERROR(ReadHeader(header, p.header));
  if (header.remaining() != 0) {
    return Status::DataError(
        fmt::format("program file: {} bytes left over after the header", header.remaining()));
  }
  FieldReader rest(body.subspan(header_at + header_bytes), header_at + header_bytes);
  uint32_t layers = 0;
  FDM_RETURN_IF_ERROR(rest.Narrow(layers, "layer count"));
  if (uint64_t{layers} * kLayerEntryBytes > rest.remaining()) {
    return Status::DataError(fmt::format(
        "program file: {} layer entries do not fit the {} bytes left", layers, rest.remaining()));
  }
  p.layers.resize(layers);
  for (LayerEntry& e : p.layers) {
    FDM_RETURN_IF_ERROR(rest.Narrow(e.z_um, "layer z"));
    FDM_RETURN_IF_ERROR(rest.Narrow(e.command, "layer command index"));
    FDM_RETURN_IF_ERROR(rest.Narrow(e.byte_offset, "layer byte offset"));
    FDM_RETURN_IF_ERROR(rest.Narrow(e.start_ms, "layer start time"));
  }
  uint64_t command_bytes = 0;
  FDM_RETURN_IF_ERROR(rest.Narrow(p.command_count, "command count"));
  FDM_RETURN_IF_ERROR(rest.Narrow(command_bytes, "command length"));
  if (command_bytes != rest.remaining()) {
    return Status::DataError(
        fmt::format("program file: the command length says {} bytes, {} follow", command_bytes,
                    rest.remaining()));
  }
  const size_t commands_at = rest.position();
  p.commands.assign(body.begin() + static_cast<std::ptrdiff_t>(commands_at), body.end());
  for (size_t i = 1; i < p.layers.size(); ++i) {
    if (p.layers[i].byte_offset <= p.layers[i - 1].byte_offset) {
      return Status::DataError(
          fmt::format("program file: layer entry {} does not follow entry {}", i, i - 1));
    }
  }
  FDM_RETURN_IF_ERROR(ValidateCommands(p, commands_at));
  if (p.header.totals.z_steps != p.layers.size()) {
    return Status::DataError(
        fmt::format("program file: the totals count {} z steps, the index lists {}",
                    p.header.totals.z_steps, p.layers.size()));
  }
  return p;
}

Status WriteProgramFile(const std::string& path, const ProgramFile& program) {
  FDM_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, EncodeProgramFile(program));
  return WriteFileAtomically(
      path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Result<ProgramFile> ReadProgramFile(const std::string& path) {
  FDM_ASSIGN_OR_RETURN(InputFile file, InputFile::Read(path, kProgramInputLimitBytes));
  const std::string_view b = file.bytes();
  Result<ProgramFile> p = DecodeProgramFile(
      std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(b.data()), b.size()));
  if (!p) return p.error().WithContext(path);
  return p;
}

}  // namespace fdm::hwlink
