#include "fdm/hwlink/crc32.h"

#include <gtest/gtest.h>

#include <string_view>
#include <vector>

namespace fdm::hwlink {
namespace {

std::span<const uint8_t> Bytes(std::string_view s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

TEST(Crc32, StandardCheckValue) { EXPECT_EQ(Crc32(Bytes("123456789")), 0xCBF43926u); }

TEST(Crc32, EmptyIsZero) { EXPECT_EQ(Crc32({}), 0u); }

TEST(Crc32, UpdatesChain) {
  const uint32_t part = Crc32Update(0, Bytes("1234"));
  EXPECT_EQ(Crc32Update(part, Bytes("56789")), kCrc32Check);
}

TEST(Crc32, DetectsEverySingleBitFlip) {
  std::vector<uint8_t> data(64);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>(i * 37 + 5);
  const uint32_t good = Crc32(data);
  for (size_t bit = 0; bit < data.size() * 8; ++bit) {
    data[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
    EXPECT_NE(Crc32(data), good) << "bit " << bit;
    data[bit / 8] ^= static_cast<uint8_t>(1u << (bit % 8));
  }
}

}  // namespace
}  // namespace fdm::hwlink
