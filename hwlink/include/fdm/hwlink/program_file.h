// The machine program file (docs/PROGRAM.md): a header saying what the program is and where it
// came from, a layer index, the commands exactly as hwlink encodes them for DATA frames
// (commands.h), and a CRC-32 over everything before it.
//
// - Lengths in the header and the index are integer micrometres (resolution_nm = 1000); the
//   commands keep their own units (micrometres, 0.1 C, nanolitres per second).
// - The layer index lists, for every machine z step, the z, the command index and the byte
//   offset of its first Z_STEP, and the estimated time when it starts. Streaming can start or
//   resume at any step: send the preamble (the commands before the first step: homing and
//   heating), then the commands from the step's offset on.
// - The CRC is checked before anything else is read, so a damaged file is refused before a
//   byte of it is streamed; then every field, every index entry (it must point at a Z_STEP of
//   its z, in order) and every command is validated.
// - Identical input gives byte-identical files: there is no timestamp, and every field is
//   written in a fixed order.
//
// Thread-safety: value types and pure functions; ProgramWriter is for one thread.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fdm/common/result.h"
#include "fdm/hwlink/commands.h"

namespace fdm::hwlink {

inline constexpr char kProgramMagic[8] = {'F', 'D', 'M', 'P', 'R', 'O', 'G', '\n'};
inline constexpr uint16_t kProgramFormatVersion = 1;
// Program files above this size are refused when read.
inline constexpr uint64_t kProgramInputLimitBytes = uint64_t{16} << 30;  // 16 GiB

// How a source part was fingerprinted. The only algorithm is FNV-1a, 64 bits, over the bytes of
// the STL file as read (for a mesh given in memory: over its vertex and facet arrays).
enum class PartHash : uint8_t { kFnv1a64 = 1 };

// FNV-1a, 64 bits (offset basis 0xcbf29ce484222325, prime 0x100000001b3); continue a hash by
// passing the previous value as `h`.
uint64_t Fnv1a64(std::span<const uint8_t> bytes, uint64_t h = 0xcbf29ce484222325ull);

struct SourcePart {
  std::string name;  // the file name as given
  PartHash hash_kind = PartHash::kFnv1a64;
  uint64_t hash = 0;
  uint64_t bytes = 0;  // how many bytes were hashed
  friend bool operator==(const SourcePart&, const SourcePart&) = default;
};

struct ProgramTotals {
  uint32_t z_steps = 0;
  uint64_t roads = 0;
  uint64_t deposition_um = 0;  // length of all roads
  uint64_t travel_um = 0;      // length of all travel moves
  uint64_t volume_nl = 0;      // material laid, nanolitres (0.001 mm^3)
  uint64_t estimated_ms = 0;   // build-time estimate
  friend bool operator==(const ProgramTotals&, const ProgramTotals&) = default;
};

struct ProgramHeader {
  uint32_t resolution_nm = 1000;  // one unit of the header's and index's lengths
  std::string machine;            // e.g. "fdm1600 (Stratasys FDM 1600)"
  std::string profile;            // the calibration profile
  std::string calibration;        // the fit whose flow curves were used (its uid)
  std::string method;             // "local", "conventional" or "uniform"
  std::vector<SourcePart> parts;
  ProgramTotals totals;
  friend bool operator==(const ProgramHeader&, const ProgramHeader&) = default;
};

// One machine z step.
struct LayerEntry {
  uint32_t z_um = 0;
  uint64_t command = 0;      // index of its first Z_STEP among the program's commands
  uint64_t byte_offset = 0;  // offset of that command in the command bytes
  uint64_t start_ms = 0;     // estimated time from the start of the program
  friend bool operator==(const LayerEntry&, const LayerEntry&) = default;
};

struct ProgramFile {
  ProgramHeader header;
  std::vector<LayerEntry> layers;
  std::vector<uint8_t> commands;  // encoded, back to back
  uint64_t command_count = 0;

  // The bytes of the commands before the first z step (the whole program if it has none).
  std::span<const uint8_t> Preamble() const;
  // The bytes from z step `step` to the end. REQUIRES: step < layers.size().
  std::span<const uint8_t> From(size_t step) const;
};

// Collects a program's commands and its layer index as they are emitted.
class ProgramWriter {
 public:
  // Starts machine z step `z_um`: the next command added must be its Z_STEP.
  void BeginStep(uint32_t z_um, uint64_t start_ms);
  // Encodes and appends one command. The errors of EncodeCommand.
  Status Add(const Command& command);

  const std::vector<uint8_t>& bytes() const { return file_.commands; }
  uint64_t command_count() const { return file_.command_count; }
  // The program so far, with `header`.
  ProgramFile Finish(ProgramHeader header) &&;

 private:
  ProgramFile file_;
};

// The file's bytes. InvalidArgument when a string is longer than 65535 bytes or not UTF-8, or
// when there are more than 65535 parts.
Result<std::vector<uint8_t>> EncodeProgramFile(const ProgramFile& program);

// Checks the CRC, then parses and validates everything. DataError naming the field and its byte
// offset (or the CRC values) on any damage.
Result<ProgramFile> DecodeProgramFile(std::span<const uint8_t> bytes);

// Writes the file atomically (fdm/common/atomic_file.h). IoError naming the path.
Status WriteProgramFile(const std::string& path, const ProgramFile& program);
// Reads and decodes a file. NotFound for a missing or unreadable file, DataError for a damaged
// one; messages start with the path.
Result<ProgramFile> ReadProgramFile(const std::string& path);

}  // namespace fdm::hwlink
