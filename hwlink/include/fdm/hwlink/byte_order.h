// Little-endian integers and LEB128 varints for the link's payloads, and a bounds-checked
// reader. Pure functions on caller-owned buffers; thread-safe as values are.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace fdm::hwlink {

// Appends `v` little-endian, in `bytes` bytes (1..8).
inline void PutLe(std::vector<uint8_t>& out, uint64_t v, size_t bytes) {
  for (size_t i = 0; i < bytes; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
}

// Appends `v` as an unsigned LEB128 varint (7 bits a byte, high bit = more follows).
inline void PutVarint(std::vector<uint8_t>& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<uint8_t>(v));
}

// Maps signed to unsigned so that small magnitudes stay short (0,-1,1,-2 -> 0,1,2,3).
constexpr uint64_t ZigZag(int64_t v) {
  return (static_cast<uint64_t>(v) << 1) ^ static_cast<uint64_t>(v >> 63);
}
constexpr int64_t UnZigZag(uint64_t v) {
  return static_cast<int64_t>(v >> 1) ^ -static_cast<int64_t>(v & 1);
}

// Reads from a byte span; every read fails (returns false) rather than run past the end.
class ByteReader {
 public:
  explicit ByteReader(std::span<const uint8_t> bytes) : bytes_(bytes) {}

  // Reads `n` (1..8) bytes little-endian into `v`.
  bool Le(size_t n, uint64_t& v) {
    if (remaining() < n) return false;
    v = 0;
    for (size_t i = 0; i < n; ++i) v |= static_cast<uint64_t>(bytes_[pos_ + i]) << (8 * i);
    pos_ += n;
    return true;
  }
  bool U8(uint8_t& v) { return Narrow(1, v); }
  bool U16(uint16_t& v) { return Narrow(2, v); }
  bool U32(uint32_t& v) { return Narrow(4, v); }
  bool U64(uint64_t& v) { return Le(8, v); }
  bool I16(int16_t& v) {
    uint16_t u = 0;
    if (!U16(u)) return false;
    v = static_cast<int16_t>(u);
    return true;
  }
  // Reads an unsigned LEB128 varint of at most 10 bytes.
  bool Varint(uint64_t& v) {
    v = 0;
    for (int shift = 0; shift < 70; shift += 7) {
      uint8_t b = 0;
      if (!U8(b)) return false;
      if (shift == 63 && b > 1) return false;  // more than 64 bits
      v |= static_cast<uint64_t>(b & 0x7F) << shift;
      if ((b & 0x80) == 0) return true;
    }
    return false;
  }
  bool SignedVarint(int64_t& v) {
    uint64_t u = 0;
    if (!Varint(u)) return false;
    v = UnZigZag(u);
    return true;
  }
  // Reads `n` bytes as text.
  bool Text(size_t n, std::string_view& s) {
    if (remaining() < n) return false;
    s = std::string_view(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return true;
  }

  size_t position() const { return pos_; }
  size_t remaining() const { return bytes_.size() - pos_; }

 private:
  template <typename T>
  bool Narrow(size_t n, T& v) {
    uint64_t w = 0;
    if (!Le(n, w)) return false;
    v = static_cast<T>(w);
    return true;
  }

  std::span<const uint8_t> bytes_;
  size_t pos_ = 0;
};

}  // namespace fdm::hwlink
