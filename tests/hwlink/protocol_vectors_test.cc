// The hex test vectors of docs/PROTOCOL.md: each message encodes to exactly these bytes, and the
// bytes decode back to the message. The CRCs were checked against zlib's crc32.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "fdm/hwlink/commands.h"
#include "fdm/hwlink/frame_codec.h"
#include "fdm/hwlink/messages.h"

namespace fdm::hwlink {
namespace {

std::vector<uint8_t> FromHex(const std::string& hex) {
  std::vector<uint8_t> out;
  for (size_t i = 0; i + 1 < hex.size(); i += 3) {
    out.push_back(static_cast<uint8_t>(std::stoul(hex.substr(i, 2), nullptr, 16)));
  }
  return out;
}

std::vector<uint8_t> Frame(FrameType type, uint16_t seq, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> out;
  AppendFrame(out, type, seq, payload);
  return out;
}

// Decodes one frame from `bytes`; it must be the whole input.
FrameView DecodeOne(FrameDecoder& d, const std::vector<uint8_t>& bytes) {
  d.Feed(bytes);
  std::optional<FrameView> v = d.Next();
  EXPECT_TRUE(v.has_value());
  EXPECT_EQ(v ? v->wire_size : 0, bytes.size());
  return v.value_or(FrameView{});
}

// `message` encodes, in a frame of `type` numbered `seq`, to exactly the bytes `hex`, and those
// bytes decode back to it.
template <typename Message>
void ExpectVector(FrameType type, uint16_t seq, const Message& message, const char* hex) {
  EXPECT_EQ(Frame(type, seq, EncodePayload(message)), FromHex(hex));
  FrameDecoder d;
  Message back;
  ASSERT_TRUE(DecodePayload(DecodeOne(d, FromHex(hex)).payload, back));
  EXPECT_EQ(back, message);
}

std::vector<uint8_t> ProgramPayload() {
  std::vector<uint8_t> p;
  for (const Command& c :
       std::vector<Command>{Home{}, SetTemperature{Heater::kLiquefier, 2700, true}, ZStep{254, 127},
                            Road{500, 2400, {{1000, 2000}, {3000, 2000}}},
                            Travel{{-5000, 126000}, 1500}, Dwell{250}, End{}}) {
    EXPECT_TRUE(EncodeCommand(c, p).ok());
  }
  return p;
}

const char* kHello =
    "7e 13 01 00 00 46 44 4d 4c 01 00 04 03 02 01 00 00 00 00 00 00 00 00 00 0d ed 38 0c";
const char* kHelloReply =
    "7e 2e 81 00 00 46 44 4d 4c 01 00 01 04 03 02 01 40 00 f0 00 e8 03 00 00 00 00 00 00 00 "
    "00 00 00 00 00 00 00 00 00 00 00 00 07 46 44 4d 31 36 30 30 00 00 ce cd 64 62";
const char* kData =
    "7e 25 02 00 00 01 07 02 00 8c 0a 01 03 fe 01 7f 00 04 f4 01 60 09 02 d0 0f a0 1f a0 1f 00 "
    "05 dc 05 8f 4e e0 b0 0f 06 fa 01 07 93 9f 32 55";
const char* kAck = "7e 05 82 07 00 03 00 3c 00 01 7a bb f1 65";
const char* kNak = "7e 05 83 07 00 03 00 3c 00 01 e4 bb 5b a9";
const char* kNakWithSack = "7e 0a 83 07 00 03 00 3c 00 01 01 09 00 0c 00 a8 04 60 74";
const char* kPing = "7e 00 04 7d 5e 00 b8 23 f1 97";
const char* kPong = "7e 07 85 7d 5e 00 07 00 03 00 3c 00 01 51 16 80 a2";
const char* kUrgent = "7e 09 03 00 00 03 03 00 00 00 00 00 00 00 bc a5 7d 5d 48";
const char* kUrgentAck =
    "7e 21 84 00 00 03 00 00 03 00 00 00 00 00 00 00 03 00 00 00 00 00 00 00 40 00 87 0a bc 02 "
    "01 00 00 00 00 00 00 00 8a d1 d7 d8";
const char* kFault = "7e 0a 86 01 00 01 03 00 00 00 00 00 00 00 54 ef d7 ef 22";
const char* kDataEscaped = "7e 02 02 7d 5d 00 06 7d 5e 34 d0 78 fe";

TEST(ProtocolVectors, Hello) {
  ExpectVector(FrameType::kHello, 0, Hello{1, 0, 0x01020304, 0}, kHello);
}

TEST(ProtocolVectors, HelloReply) {
  HelloReply m;
  m.minor = 0;
  m.nonce = 0x01020304;
  m.capacity = 64;
  m.max_payload = 240;
  m.machine_id = "FDM1600";
  ExpectVector(FrameType::kHelloReply, 0, m, kHelloReply);
}

TEST(ProtocolVectors, DataWithEveryCommand) {
  EXPECT_EQ(Frame(FrameType::kData, 0, ProgramPayload()), FromHex(kData));
  FrameDecoder d;
  FrameView v = DecodeOne(d, FromHex(kData));
  Result<std::vector<Command>> cmds = DecodeCommands(v.payload);
  ASSERT_TRUE(cmds);
  ASSERT_EQ(cmds->size(), 7u);
  EXPECT_EQ((*cmds)[3], Command(Road{500, 2400, {{1000, 2000}, {3000, 2000}}}));
  EXPECT_EQ((*cmds)[4], Command(Travel{{-5000, 126000}, 1500}));
}

TEST(ProtocolVectors, AckNakPingPong) {
  CreditReport c{7, 3, 60, MachineState::kRunning, {}};
  EXPECT_EQ(Frame(FrameType::kAck, 7, EncodeAckPayload(c)), FromHex(kAck));
  EXPECT_EQ(Frame(FrameType::kNak, 7, EncodeAckPayload(c)), FromHex(kNak));
  EXPECT_EQ(Frame(FrameType::kPing, 0x7E, {}), FromHex(kPing));
  EXPECT_EQ(Frame(FrameType::kPong, 0x7E, EncodePongPayload(c)), FromHex(kPong));
  FrameDecoder d;
  FrameView v = DecodeOne(d, FromHex(kPong));
  EXPECT_EQ(v.seq, 0x7E);  // escaped on the wire
  CreditReport back;
  ASSERT_TRUE(DecodePongPayload(v.payload, back));
  EXPECT_EQ(back, c);
}

TEST(ProtocolVectors, NakWithASelectiveAcknowledgement) {
  CreditReport c{7, 3, 60, MachineState::kRunning, {{9, 12}}};
  EXPECT_EQ(Frame(FrameType::kNak, 7, EncodeAckPayload(c)), FromHex(kNakWithSack));
  FrameDecoder d;
  FrameView v = DecodeOne(d, FromHex(kNakWithSack));
  CreditReport back;
  ASSERT_TRUE(DecodeAckPayload(v.payload, v.seq, back));
  EXPECT_EQ(back, c);
}

// Protocol 1.2: a PING asking for the reports from 5 on, a PONG with the plate occupied and
// reports 0 to 5 held, and report 5, a road measured.
TEST(ProtocolVectors, PingPongAndReportOfProtocol12) {
  ExpectVector(FrameType::kPing, 1, PingRequest{5}, "7e 04 04 01 00 05 00 00 00 17 d6 a5 e9");
  const CreditReport c{7, 3, 60, MachineState::kRunning, {}};
  const PongStatus status{PlateState::kOccupied, 0, 6};
  const char* pong =
      "7e 11 85 01 00 07 00 03 00 3c 00 01 00 02 00 00 00 00 06 00 00 00 ee ae 9c 64";
  EXPECT_EQ(Frame(FrameType::kPong, 1, EncodePongPayload(c, status)), FromHex(pong));
  FrameDecoder d;
  CreditReport back;
  std::optional<PongStatus> status_back;
  ASSERT_TRUE(DecodePongPayload(DecodeOne(d, FromHex(pong)).payload, back, &status_back));
  EXPECT_EQ(back, c);
  EXPECT_EQ(status_back, std::optional<PongStatus>(status));
  ExpectVector(FrameType::kReport, 5,
               MachineReport{5, static_cast<uint8_t>(ReportKind::kRoadMeasured),
                             MeasuredRoad{120, 254, 127, 500, 2400, 512}},
               "7e 19 87 05 00 05 00 00 00 01 78 00 00 00 00 00 00 00 fe 00 00 00 7f 00 f4 01 60 "
               "09 00 02 ba ec de b3");
}

TEST(ProtocolVectors, UrgentAndFault) {
  EXPECT_EQ(Frame(FrameType::kUrgent, 0, EncodePayload(UrgentRequest{UrgentOp::kAbort, 3})),
            FromHex(kUrgent));
  UrgentAck a;
  a.op = UrgentOp::kAbort;
  a.exec_next = a.recv_next = 3;
  a.free = 64;
  a.liquefier_decidegrees = 2695;
  a.chamber_decidegrees = 700;
  a.retired_from = 1;
  EXPECT_EQ(Frame(FrameType::kUrgentAck, 0, EncodePayload(a)), FromHex(kUrgentAck));
  ExpectVector(FrameType::kFault, 1, FaultReport{FaultCode::kOverTemperature, 3, "T"}, kFault);
}

TEST(ProtocolVectors, EscapedSeqAndPayload) {
  std::vector<uint8_t> dwell;
  ASSERT_TRUE(EncodeCommand(Dwell{126}, dwell).ok());  // 06 7e
  EXPECT_EQ(Frame(FrameType::kData, 0x007D, dwell), FromHex(kDataEscaped));
  FrameDecoder d;
  FrameView v = DecodeOne(d, FromHex(kDataEscaped));
  EXPECT_EQ(v.seq, 0x007D);
  EXPECT_EQ(std::vector<uint8_t>(v.payload.begin(), v.payload.end()), dwell);
}

}  // namespace
}  // namespace fdm::hwlink
