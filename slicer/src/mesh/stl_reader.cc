#include "fdm/mesh/stl_reader.h"

#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <span>

#include "fdm/common/input_file.h"
#include "fdm/common/utf8.h"

namespace fdm::mesh {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the binary STL reader assumes a little-endian host");

constexpr size_t kBinaryHeaderBytes = 80;
constexpr size_t kBinaryPreambleBytes = 84;  // header + uint32 facet count
constexpr size_t kBinaryFacetBytes = 50;     // 12 float32 + uint16 attribute
constexpr size_t kMaxWarningsPerKind = 5;

// Appends a warning, but keeps at most kMaxWarningsPerKind per counter so a file with a million
// bad normals does not produce a million lines; the counters keep the totals.
void Warn(StlReadInfo& info, uint64_t count_so_far, std::string message) {
  if (count_so_far <= kMaxWarningsPerKind) info.warnings.push_back(std::move(message));
}

// Checks a stated normal against the winding of the facet's corners and counts what it finds.
// `where` names the facet; it is called only when a warning is written.
template <typename Where>
void CheckStatedNormal(Vec3 stated, Vec3 a, Vec3 b, Vec3 c, StlReadInfo& info, Where where) {
  if (!IsFinite(stated)) {
    ++info.normals_invalid;
    if (info.normals_invalid <= kMaxWarningsPerKind) {
      Warn(info, info.normals_invalid,
           where() + ": stated normal is not a number; it is ignored and the winding is used");
    }
    return;
  }
  if (stated == Vec3{}) {
    ++info.normals_zero;
    return;
  }
  Vec3 winding = Cross(b - a, c - a);
  if (Dot(winding, stated) < 0.0) {
    ++info.normals_disagreeing;
    if (info.normals_disagreeing <= kMaxWarningsPerKind) {
      Warn(info, info.normals_disagreeing,
           where() + ": stated normal points against the winding; the winding is used");
    }
  }
}

// Control bytes other than white space in the first 4096 bytes: binary data. ^Z (0x1A) does not
// count: DOS tools end text files with it.
bool HasControlBytes(std::string_view bytes) {
  size_t n = std::min<size_t>(bytes.size(), 4096);
  for (size_t i = 0; i < n; ++i) {
    auto c = static_cast<unsigned char>(bytes[i]);
    if (c == 0x1a) continue;
    if (c < 0x09 || (c > 0x0d && c < 0x20) || c == 0x7f) return true;
  }
  return false;
}

// The text an ASCII parser reads: without a leading UTF-8 byte-order mark, and without the ^Z
// (and the white space around it) that DOS tools append, as other STL readers accept them.
std::string_view AsciiText(std::string_view bytes) {
  std::string_view text = SkipUtf8Bom(bytes);
  size_t end = text.size();
  bool control_z = false;
  while (end > 0 &&
         (text[end - 1] == '\x1a' || std::isspace(static_cast<unsigned char>(text[end - 1])))) {
    control_z = control_z || text[end - 1] == '\x1a';
    --end;
  }
  return control_z ? text.substr(0, end) : text;
}

bool StartsWithSolid(std::string_view bytes) {
  size_t i = 0;
  while (i < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[i]))) ++i;
  if (bytes.size() - i < 5) return false;
  for (size_t k = 0; k < 5; ++k) {
    if (std::tolower(static_cast<unsigned char>(bytes[i + k])) != "solid"[k]) return false;
  }
  return i + 5 == bytes.size() || std::isspace(static_cast<unsigned char>(bytes[i + 5]));
}

std::string HeaderText(std::string_view header) {
  std::string text;
  for (char c : header) {
    if (c == '\0') break;
    text += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

float LoadFloat(const char* p) {
  float f;
  std::memcpy(&f, p, sizeof f);
  return f;
}

Vec3 LoadVec3(const char* p, double scale) {
  return Vec3{LoadFloat(p) * scale, LoadFloat(p + 4) * scale, LoadFloat(p + 8) * scale};
}

uint32_t DeclaredFacets(std::string_view preamble) {
  uint32_t count = 0;
  std::memcpy(&count, preamble.data() + kBinaryHeaderBytes, sizeof count);
  return count;
}

uint64_t BinaryBytesFor(uint32_t count) {
  return kBinaryPreambleBytes + uint64_t{count} * kBinaryFacetBytes;
}

Status BinarySizeMismatch(std::string_view name, uint32_t count, uint64_t size) {
  const uint64_t room =
      size > kBinaryPreambleBytes ? (size - kBinaryPreambleBytes) / kBinaryFacetBytes : 0;
  return Status::DataError(std::string(name) + ": binary STL header declares " +
                           std::to_string(count) + " facets, which need " +
                           std::to_string(BinaryBytesFor(count)) + " bytes, but the file has " +
                           std::to_string(size) + " bytes (room for " + std::to_string(room) +
                           " whole facets): the file is truncated or its facet count is wrong");
}

// Decodes the facets of a binary STL whose preamble was checked, in as many pieces as the caller
// has them.
class BinaryDecoder {
 public:
  BinaryDecoder(std::string_view preamble, std::string_view name, double scale, StlReadInfo& info,
                FacetSink& sink)
      : name_(name), scale_(scale), info_(info), sink_(sink) {
    info.format = StlFormat::kBinary;
    std::string header = HeaderText(preamble.substr(0, kBinaryHeaderBytes));
    if (!header.empty()) info.solid_names.push_back(header);
    sink.Reserve(DeclaredFacets(preamble));
  }

  // Decodes the `count` whole facets at `p`, the next ones of the file.
  Status Decode(const char* p, size_t count) {
    for (size_t k = 0; k < count; ++k, ++index_, p += kBinaryFacetBytes) {
      Vec3 normal = LoadVec3(p, 1.0);
      Vec3 a = LoadVec3(p + 12, scale_);
      Vec3 b = LoadVec3(p + 24, scale_);
      Vec3 c = LoadVec3(p + 36, scale_);
      if (!IsFinite(a) || !IsFinite(b) || !IsFinite(c)) {
        return Status::DataError(std::string(name_) + ": facet " + std::to_string(index_ + 1) +
                                 " (byte " + std::to_string(BinaryBytesFor(index_)) +
                                 ") has a vertex coordinate that is not a finite number");
      }
      CheckStatedNormal(normal, a, b, c, info_, [&] {
        return std::string(name_) + ": facet " + std::to_string(index_ + 1);
      });
      sink_.AddFacet(a, b, c);
    }
    return Status::Ok();
  }

 private:
  std::string_view name_;
  double scale_;
  StlReadInfo& info_;
  FacetSink& sink_;
  uint32_t index_ = 0;
};

Status ReadBinary(std::string_view bytes, std::string_view name, double scale, StlReadInfo& info,
                  FacetSink& sink) {
  const uint32_t count = DeclaredFacets(bytes);
  if (BinaryBytesFor(count) != bytes.size()) return BinarySizeMismatch(name, count, bytes.size());
  return BinaryDecoder(bytes, name, scale, info, sink)
      .Decode(bytes.data() + kBinaryPreambleBytes, count);
}

// A hand-written tokenizer for ASCII STL: whitespace-separated words, with line numbers.
class AsciiParser {
 public:
  AsciiParser(std::string_view bytes, std::string_view name, double scale, StlReadInfo& info,
              FacetSink& sink)
      : s_(bytes), name_(name), scale_(scale), info_(info), sink_(sink) {}

  Status Parse() {
    SkipSpace();
    if (AtEnd()) return Error("file holds only white space");
    while (!AtEnd()) {
      FDM_RETURN_IF_ERROR(ParseSolid());
      SkipSpace();
    }
    return Status::Ok();
  }

 private:
  bool AtEnd() const { return pos_ >= s_.size(); }

  void SkipSpace() {
    while (pos_ < s_.size()) {
      char c = s_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (!std::isspace(static_cast<unsigned char>(c))) {
        return;
      }
      ++pos_;
    }
  }

  std::string_view NextWord() {
    SkipSpace();
    size_t start = pos_;
    while (pos_ < s_.size() && !std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
    return s_.substr(start, pos_ - start);
  }

  // The rest of the current line, trimmed (solid names may have several words).
  std::string RestOfLine() {
    size_t start = pos_;
    while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
    std::string_view rest = s_.substr(start, pos_ - start);
    while (!rest.empty() && std::isspace(static_cast<unsigned char>(rest.front())))
      rest.remove_prefix(1);
    while (!rest.empty() && std::isspace(static_cast<unsigned char>(rest.back())))
      rest.remove_suffix(1);
    return std::string(rest);
  }

  static bool Is(std::string_view word, std::string_view keyword) {
    if (word.size() != keyword.size()) return false;
    for (size_t i = 0; i < word.size(); ++i) {
      if (std::tolower(static_cast<unsigned char>(word[i])) != keyword[i]) return false;
    }
    return true;
  }

  static std::string Quote(std::string_view word) {
    if (word.empty()) return "end of file";
    std::string q = "'";
    for (char c : word.substr(0, 40)) {
      q += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
    }
    if (word.size() > 40) q += "...";
    return q + "'";
  }

  Status Error(const std::string& what) const {
    return Status::DataError(std::string(name_) + ":" + std::to_string(line_) + ": " + what);
  }

  Status Expect(std::string_view keyword, std::string_view context) {
    std::string_view w = NextWord();
    if (Is(w, keyword)) return Status::Ok();
    return Error("expected '" + std::string(keyword) + "' " + std::string(context) + ", found " +
                 Quote(w));
  }

  Status ParseNumber(double& out, std::string_view what) {
    std::string_view w = NextWord();
    std::string_view digits = w;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), out);
    if (w.empty() || ec != std::errc() || end != digits.data() + digits.size()) {
      return Error("expected a number for " + std::string(what) + ", found " + Quote(w));
    }
    return Status::Ok();
  }

  Status ParseVec3(Vec3& out, std::string_view what) {
    FDM_RETURN_IF_ERROR(ParseNumber(out.x, what));
    FDM_RETURN_IF_ERROR(ParseNumber(out.y, what));
    return ParseNumber(out.z, what);
  }

  Status ParseSolid() {
    std::string_view w = NextWord();
    if (!Is(w, "solid")) return Error("expected 'solid', found " + Quote(w));
    std::string solid_name = RestOfLine();
    info_.solid_names.push_back(solid_name);
    for (;;) {
      std::string_view word = NextWord();
      if (word.empty()) {
        info_.warnings.push_back(std::string(name_) + ":" + std::to_string(line_) +
                                 ": file ends without 'endsolid'; the facets read are kept");
        return Status::Ok();
      }
      if (Is(word, "endsolid")) {
        std::string end_name = RestOfLine();
        if (!end_name.empty() && end_name != solid_name) {
          info_.warnings.push_back(std::string(name_) + ":" + std::to_string(line_) +
                                   ": 'endsolid " + end_name + "' closes solid '" + solid_name +
                                   "'");
        }
        return Status::Ok();
      }
      if (!Is(word, "facet")) {
        return Error("expected 'facet' or 'endsolid', found " + Quote(word));
      }
      FDM_RETURN_IF_ERROR(ParseFacet());
    }
  }

  Status ParseFacet() {
    const int facet_line = line_;
    const uint64_t index = ++facets_;
    auto where = [&] {
      return std::string(name_) + ":" + std::to_string(facet_line) + ": facet " +
             std::to_string(index);
    };
    FDM_RETURN_IF_ERROR(Expect("normal", "after 'facet'"));
    Vec3 normal;
    FDM_RETURN_IF_ERROR(ParseVec3(normal, "the facet normal"));
    FDM_RETURN_IF_ERROR(Expect("outer", "after the facet normal"));
    FDM_RETURN_IF_ERROR(Expect("loop", "after 'outer'"));
    Vec3 v[3];
    int n = 0;
    for (;;) {
      std::string_view word = NextWord();
      if (Is(word, "endloop")) break;
      if (!Is(word, "vertex")) {
        if (n == 3) return Error("expected 'endloop' after the third vertex, found " + Quote(word));
        return Error("expected 'vertex' or 'endloop', found " + Quote(word));
      }
      Vec3 p;
      FDM_RETURN_IF_ERROR(ParseVec3(p, "a vertex coordinate"));
      if (!IsFinite(p)) return Error("vertex coordinate is not a finite number");
      if (n < 3) v[n] = p * scale_;
      ++n;
    }
    if (n != 3) {
      return Status::DataError(where() + " has " + std::to_string(n) +
                               " vertices; STL facets have exactly 3");
    }
    FDM_RETURN_IF_ERROR(Expect("endfacet", "after 'endloop'"));
    CheckStatedNormal(normal, v[0], v[1], v[2], info_, where);
    sink_.AddFacet(v[0], v[1], v[2]);
    return Status::Ok();
  }

  std::string_view s_;
  std::string_view name_;
  double scale_;
  StlReadInfo& info_;
  FacetSink& sink_;
  uint64_t facets_ = 0;
  size_t pos_ = 0;
  int line_ = 1;
};

// How much of an input decides its format: HasControlBytes looks at this many bytes.
constexpr size_t kDetectionBytes = 4096;

// Text that starts with "solid" (after a byte-order mark), without control bytes.
bool LooksLikeAsciiStl(std::string_view head) {
  return StartsWithSolid(SkipUtf8Bom(head)) && !HasControlBytes(head);
}

using ByteObserver = std::function<void(std::string_view)>;

// Reads into `dst` from `in`, showing `observe` (when set) what was read.
Result<size_t> ReadObserved(InputStream& in, std::span<char> dst, const ByteObserver& observe) {
  Result<size_t> n = in.Read(dst);
  if (n && *n > 0 && observe) observe(std::string_view(dst.data(), *n));
  return n;
}

// Reads from `in` until `bytes` holds `want` bytes or the input ends.
Status ReadUpTo(InputStream& in, std::string& bytes, uint64_t want, const ByteObserver& observe) {
  constexpr size_t kPiece = size_t{1} << 20;
  while (bytes.size() < want) {
    const size_t old = bytes.size();
    bytes.resize(old + static_cast<size_t>(std::min<uint64_t>(kPiece, want - old)));
    Result<size_t> n =
        ReadObserved(in, std::span<char>(bytes.data() + old, bytes.size() - old), observe);
    bytes.resize(old + (n ? *n : 0));
    FDM_RETURN_IF_ERROR(n);
    if (*n == 0) break;
  }
  return Status::Ok();
}

// Feeds the `count` facets of a binary STL to `decoder` as they are read: `buffer` holds what
// was read so far (the preamble first). Then the input must end: a regular file that changed is
// refused by InputStream, a stream with more bytes than declared here.
Status StreamBinaryFacets(InputStream& in, std::string buffer, uint32_t count,
                          BinaryDecoder& decoder, const ByteObserver& observe) {
  constexpr size_t kPieceFacets = 20000;  // about 1 MiB
  const uint64_t expected = BinaryBytesFor(count);
  size_t begin = kBinaryPreambleBytes;  // the first byte in `buffer` not decoded yet
  uint64_t decoded = 0;
  buffer.reserve(kBinaryPreambleBytes + kPieceFacets * kBinaryFacetBytes + 1);
  for (;;) {
    const size_t whole =
        std::min<uint64_t>((buffer.size() - begin) / kBinaryFacetBytes, count - decoded);
    FDM_RETURN_IF_ERROR(decoder.Decode(buffer.data() + begin, whole));
    decoded += whole;
    begin += whole * kBinaryFacetBytes;
    buffer.erase(0, begin);
    begin = 0;
    const uint64_t read = in.offset() - buffer.size();  // bytes decoded, with the preamble
    if (decoded == count && !buffer.empty()) break;     // more than the header declares
    const size_t room = static_cast<size_t>(
        std::min<uint64_t>(kPieceFacets * kBinaryFacetBytes, expected - read - buffer.size() + 1));
    const size_t old = buffer.size();
    buffer.resize(old + room);
    Result<size_t> n = ReadObserved(in, std::span<char>(buffer.data() + old, room), observe);
    buffer.resize(old + (n ? *n : 0));
    FDM_RETURN_IF_ERROR(n);
    if (*n == 0) {
      if (decoded == count) return Status::Ok();
      return BinarySizeMismatch(in.path(), count, in.offset());
    }
  }
  return Status::DataError(in.path() + ": binary STL header declares " + std::to_string(count) +
                           " facets (" + std::to_string(expected) +
                           " bytes), but the input goes on past them: it is not an STL file, "
                           "or its facet count is wrong");
}

// Collects facets into a soup.
class SoupSink : public FacetSink {
 public:
  explicit SoupSink(TriangleSoup& soup) : soup_(soup) {}
  void Reserve(uint64_t facets) override { soup_.corners.reserve(facets * 3); }
  void AddFacet(const Vec3& a, const Vec3& b, const Vec3& c) override { soup_.AddFacet(a, b, c); }

 private:
  TriangleSoup& soup_;
};

}  // namespace

std::string_view StlFormatName(StlFormat format) {
  return format == StlFormat::kAscii ? "ascii" : "binary";
}

Result<StlReadInfo> ReadStlBytes(std::string_view bytes, std::string_view name,
                                 const StlReadOptions& options, FacetSink& sink) {
  StlReadInfo info;
  info.units = options.units;
  info.file_bytes = bytes.size();
  const double scale = MillimetresPer(options.units) * options.scale;
  if (bytes.empty()) return Status::DataError(std::string(name) + ": file is empty (0 bytes)");

  bool count_matches = false;
  if (bytes.size() >= kBinaryPreambleBytes) {
    uint32_t count = 0;
    std::memcpy(&count, bytes.data() + kBinaryHeaderBytes, sizeof count);
    count_matches = kBinaryPreambleBytes + uint64_t{count} * kBinaryFacetBytes == bytes.size();
  }
  const bool text_solid = LooksLikeAsciiStl(bytes);
  if (text_solid && !count_matches) {
    info.format = StlFormat::kAscii;
    FDM_RETURN_IF_ERROR(AsciiParser(AsciiText(bytes), name, scale, info, sink).Parse());
    return info;
  }
  if (bytes.size() < kBinaryPreambleBytes) {
    return Status::DataError(std::string(name) +
                             ": not an STL file: " + std::to_string(bytes.size()) +
                             " bytes is too short for a binary STL (84-byte header) and the "
                             "file does not start with 'solid'");
  }
  if (text_solid && count_matches) {
    // Text whose bytes 80..83 happen to match its size: parse it as ASCII into a scratch soup
    // first, so a failure can still fall back to binary without feeding the sink twice.
    StlFile ascii;
    StlReadInfo ascii_info = info;
    ascii_info.format = StlFormat::kAscii;
    SoupSink scratch(ascii.soup);
    if (AsciiParser(AsciiText(bytes), name, scale, ascii_info, scratch).Parse().ok()) {
      sink.Reserve(ascii.soup.facet_count());
      for (size_t i = 0; i < ascii.soup.corners.size(); i += 3) {
        sink.AddFacet(ascii.soup.corners[i], ascii.soup.corners[i + 1], ascii.soup.corners[i + 2]);
      }
      return ascii_info;
    }
  }
  FDM_RETURN_IF_ERROR(ReadBinary(bytes, name, scale, info, sink));
  return info;
}

Result<StlReadInfo> ReadStlFile(const std::string& path, const StlReadOptions& options,
                                FacetSink& sink) {
  FDM_ASSIGN_OR_RETURN(InputStream in, InputStream::Open(path, kMeshInputLimitBytes));
  const bool sized = in.regular_file();  // a pipe or a device has no size
  const uint64_t size = in.size_at_open();
  std::string bytes;
  if (sized) bytes.reserve(static_cast<size_t>(std::min<uint64_t>(size, kDetectionBytes)));
  FDM_RETURN_IF_ERROR(ReadUpTo(in, bytes, kDetectionBytes, options.observe_bytes));
  const bool whole = bytes.size() < kDetectionBytes;  // the input ended within its first bytes
  if (!whole && !LooksLikeAsciiStl(bytes)) {
    // Binary: its facets are decoded as they are read, a piece at a time, so the file is never
    // in memory whole. A pipe or device has no size to check the count against: exactly the
    // declared facets are read, and an input that goes on past them (/dev/zero) is refused.
    const uint32_t count = DeclaredFacets(bytes);
    const uint64_t expected = BinaryBytesFor(count);
    if (sized && size != expected) return BinarySizeMismatch(path, count, size);
    if (expected > kMeshInputLimitBytes) {
      return Status::OutOfRange(path + ": binary STL header declares " + std::to_string(count) +
                                " facets (" + std::to_string(expected) +
                                " bytes), more than the limit of " +
                                DescribeByteCount(kMeshInputLimitBytes) + " for a mesh");
    }
    StlReadInfo info;
    info.units = options.units;
    info.file_bytes = expected;
    BinaryDecoder decoder(bytes, path, MillimetresPer(options.units) * options.scale, info, sink);
    FDM_RETURN_IF_ERROR(
        StreamBinaryFacets(in, std::move(bytes), count, decoder, options.observe_bytes));
    return info;
  }
  // Text (or a short input): the parser wants it whole.
  if (!whole) {
    if (sized) bytes.reserve(static_cast<size_t>(size) + 1);
    FDM_RETURN_IF_ERROR(ReadUpTo(in, bytes, kMeshInputLimitBytes + 1, options.observe_bytes));
  }
  return ReadStlBytes(bytes, path, options, sink);
}

Result<StlFile> ReadStlBytes(std::string_view bytes, std::string_view name,
                             const StlReadOptions& options) {
  StlFile file;
  SoupSink sink(file.soup);
  FDM_ASSIGN_OR_RETURN(file.info, ReadStlBytes(bytes, name, options, sink));
  return file;
}

Result<StlFile> ReadStlFile(const std::string& path, const StlReadOptions& options) {
  StlFile file;
  SoupSink sink(file.soup);
  FDM_ASSIGN_OR_RETURN(file.info, ReadStlFile(path, options, sink));
  return file;
}

}  // namespace fdm::mesh
