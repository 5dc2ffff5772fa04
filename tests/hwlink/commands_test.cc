#include "fdm/hwlink/commands.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

namespace fdm::hwlink {
namespace {

std::vector<uint8_t> Encode(const Command& c) {
  std::vector<uint8_t> out;
  Status s = EncodeCommand(c, out);
  EXPECT_TRUE(s.ok()) << s.ToString();
  return out;
}

std::vector<Command> AllKinds() {
  return {Home{kAxisX | kAxisZ},
          SetTemperature{Heater::kChamber, 700, true},
          ZStep{254000, 127},
          Road{500, 2400, {{1000, 2000}, {1500, 1990}, {-3000000, 7}}},
          Travel{{-12345, 678901}, 1500},
          Dwell{250},
          End{}};
}

TEST(Commands, EveryKindRoundTrips) {
  for (const Command& c : AllKinds()) {
    std::vector<uint8_t> bytes = Encode(c);
    Command back;
    Result<size_t> used = DecodeCommand(bytes, back);
    ASSERT_TRUE(used) << used.error().ToString();
    EXPECT_EQ(*used, bytes.size());
    EXPECT_EQ(back, c) << FormatCommand(c);
  }
}

TEST(Commands, ShortRoadSegmentIsTenBytes) {
  // Absolute first point in zigzag varints: 1 + 2 + 2 + 1 + 2 + 2 for a point near the origin.
  EXPECT_EQ(Encode(Road{400, 1000, {{5000, 6000}}}).size(), 10u);
}

TEST(Commands, BackToBackCommandsDecodeInOrder) {
  std::vector<uint8_t> payload;
  for (const Command& c : AllKinds()) ASSERT_TRUE(EncodeCommand(c, payload).ok());
  Result<std::vector<Command>> back = DecodeCommands(payload);
  ASSERT_TRUE(back) << back.error().ToString();
  EXPECT_EQ(*back, AllKinds());
}

TEST(Commands, TruncationIsADataErrorNamingThePosition) {
  std::vector<uint8_t> payload = Encode(Home{});
  std::vector<uint8_t> road = Encode(Road{1, 2, {{3, 4}, {5, 6}}});
  payload.insert(payload.end(), road.begin(), road.end() - 1);
  Result<std::vector<Command>> back = DecodeCommands(payload);
  ASSERT_FALSE(back);
  EXPECT_EQ(back.error().code(), StatusCode::kDataError);
  EXPECT_NE(back.error().message().find("command 1 at byte 2"), std::string::npos)
      << back.error().message();
  EXPECT_NE(back.error().message().find("ROAD"), std::string::npos);
}

TEST(Commands, UnknownOpcodeIsRefused) {
  std::vector<uint8_t> bad = {0x42};
  Command c;
  Result<size_t> r = DecodeCommand(bad, c);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("0x42"), std::string::npos);
}

TEST(Commands, RoadsMustHavePointsAndFitAFrame) {
  std::vector<uint8_t> out;
  EXPECT_EQ(EncodeCommand(Road{1, 1, {}}, out).code(), StatusCode::kInvalidArgument);
  Road big{1, 1, {}};
  for (int i = 0; i < 60; ++i) big.points.push_back({i * 1000000, -i * 1000000});
  EXPECT_EQ(EncodeCommand(big, out).code(), StatusCode::kOutOfRange);
  EXPECT_TRUE(out.empty());
}

TEST(Commands, CoordinatesOutsideInt32AreRefused) {
  // ROAD width=1 flow=1, one point with x = 2^31 (zigzag 2^32 as a varint), y = 0.
  const std::vector<uint8_t> bytes = {0x04, 0x01, 0x00, 0x01, 0x00, 0x01,
                                      0x80, 0x80, 0x80, 0x80, 0x10, 0x00};
  Command c;
  EXPECT_FALSE(DecodeCommand(bytes, c));
  std::vector<uint8_t> ok = bytes;
  ok[10] = 0x0F;  // x = 2013265920, which fits an int32: decodes
  EXPECT_TRUE(DecodeCommand(std::span(ok.data(), ok.size()), c));
}

TEST(Commands, FormatIsReadable) {
  EXPECT_EQ(FormatCommand(Road{500, 2400, {{1000, -2000}}}),
            "ROAD width=0.500mm flow=2.400mm3/s (1.000,-2.000)");
  EXPECT_EQ(FormatCommand(SetTemperature{Heater::kLiquefier, 2705, true}),
            "SET_TEMPERATURE liquefier 270.5C wait");
  EXPECT_EQ(FormatCommand(ZStep{762, 127}), "Z_STEP z=0.762mm thickness=0.127mm");
  EXPECT_EQ(FormatCommand(Home{}), "HOME xyz");
  EXPECT_EQ(FormatCommand(Travel{{0, 5}, 1505}), "TRAVEL (0.000,0.005) speed=150.5mm/s");
  EXPECT_EQ(FormatCommand(Dwell{40}), "DWELL 40ms");
  EXPECT_EQ(FormatCommand(End{}), "END");
}

TEST(Commands, NamesFollowTheOpcodes) {
  const std::vector<std::pair<Command, std::string_view>> named = {
      {Home{}, "HOME"},     {SetTemperature{}, "SET_TEMPERATURE"},
      {ZStep{}, "Z_STEP"},  {Road{1, 1, {{0, 0}}}, "ROAD"},
      {Travel{}, "TRAVEL"}, {Dwell{}, "DWELL"},
      {End{}, "END"}};
  for (const auto& [command, name] : named) {
    EXPECT_EQ(CommandName(command), name);
    EXPECT_EQ(FormatCommand(command).substr(0, name.size()), name);
    std::vector<uint8_t> bytes;
    ASSERT_TRUE(EncodeCommand(command, bytes).ok());
    if (bytes.size() == 1) continue;  // END: the opcode is the whole command
    // The opcode alone: the error names the command it starts.
    Command c;
    Result<size_t> cut = DecodeCommand(std::span(bytes.data(), 1), c);
    ASSERT_FALSE(cut);
    EXPECT_EQ(cut.error().message(), "malformed or truncated " + std::string(name) + " command");
  }
}

}  // namespace
}  // namespace fdm::hwlink
