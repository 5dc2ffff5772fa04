// CRC-32/ISO-HDLC (the CRC of zlib, Ethernet and PNG): polynomial 0x04C11DB7 reflected
// (0xEDB88320), initial value and final XOR 0xFFFFFFFF. Check value: Crc32("123456789") ==
// 0xCBF43926. Pure and thread-safe.
#pragma once

#include <cstdint>
#include <span>

namespace fdm::hwlink {

inline constexpr uint32_t kCrc32Check = 0xCBF43926;

// Continues a CRC over `bytes`; start with `crc = 0` for a fresh computation.
uint32_t Crc32Update(uint32_t crc, std::span<const uint8_t> bytes);

// The CRC of `bytes`.
inline uint32_t Crc32(std::span<const uint8_t> bytes) { return Crc32Update(0, bytes); }

}  // namespace fdm::hwlink
