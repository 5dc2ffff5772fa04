#include "fdm/hwlink/recorder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "fdm/hwlink/host_session.h"
#include "fdm/hwlink/machine_session.h"
#include "fdm/hwlink/stream_decoder.h"

namespace fdm::hwlink {
namespace {

using namespace std::chrono_literals;

// Runs a short session between a host and a machine, recording both directions. Returns the
// size of a memory recording after each record (the offsets where whole records end).
std::vector<size_t> RecordSession(Recorder& rec) {
  std::vector<size_t> ends;
  HostConfig hc;
  hc.nonce = 0x01020304;
  HostSession host(hc);
  MachineConfig mc;
  mc.machine_id = "FDM1600-sim";
  mc.capacity = 16;
  MachineSession machine(mc);
  TimePoint now{std::chrono::seconds(10)};
  EXPECT_TRUE(host.Submit(Home{}));
  EXPECT_TRUE(host.Submit(SetTemperature{Heater::kLiquefier, 2700, true}));
  EXPECT_TRUE(host.Submit(ZStep{127, 127}));
  EXPECT_TRUE(host.Submit(Road{500, 2400, {{1000, 2000}, {3000, 2000}}}));
  EXPECT_TRUE(host.Submit(End{}));
  auto record = [&](Direction d, const std::vector<uint8_t>& bytes) {
    rec.Record(d, bytes, now);
    if (!bytes.empty()) ends.push_back(rec.contents().size());
  };
  for (int i = 0; i < 4; ++i) {
    std::vector<uint8_t> h, m;
    host.TakeOutbox(now, h);
    record(Direction::kHostToMachine, h);
    machine.OnBytes(h, now);
    now += std::chrono::microseconds(1500);
    while (machine.CanExecute()) machine.PopExecuted(now);
    machine.TakeOutbox(now, m);
    record(Direction::kMachineToHost, m);
    host.OnBytes(m, now);
    now += std::chrono::microseconds(1500);
  }
  EXPECT_EQ(machine.exec_next(), 5u);
  return ends;
}

// A longer session for cutting: 60 commands through a 16-slot machine, several frames in some
// records (a PING with DATA, an ACK with a PONG). Returns the offsets where records end.
std::vector<size_t> RecordLongSession(Recorder& rec) {
  HostConfig hc;
  hc.heartbeat_interval = std::chrono::milliseconds(2);
  HostSession host(hc);
  MachineConfig mc;
  mc.capacity = 16;
  MachineSession machine(mc);
  for (int i = 0; i < 60; ++i) EXPECT_TRUE(host.Submit(Road{400, 1800, {{i * 100, 7}}}));
  std::vector<size_t> ends;
  TimePoint now{};
  for (int round = 0; round < 40 && machine.exec_next() < 60; ++round) {
    std::vector<uint8_t> h, m;
    host.TakeOutbox(now, h);
    rec.Record(Direction::kHostToMachine, h, now);
    if (!h.empty()) ends.push_back(rec.contents().size());
    machine.OnBytes(h, now);
    for (int k = 0; k < 6 && machine.CanExecute(); ++k) machine.PopExecuted(now);
    now += std::chrono::microseconds(700);
    machine.TakeOutbox(now, m);
    rec.Record(Direction::kMachineToHost, m, now);
    if (!m.empty()) ends.push_back(rec.contents().size());
    host.OnBytes(m, now);
    now += std::chrono::microseconds(700);
    if (host.NextDeadline() <= now) host.OnTimer(now);
    if (machine.NextDeadline() <= now) machine.OnTimer(now);
  }
  EXPECT_EQ(machine.exec_next(), 60u);
  return ends;
}

// What RecordingDecoder made of a recording held in memory, fed in blocks of `block` bytes.
struct Decoded {
  std::string out;
  Status end;
};
Decoded Decode(std::string_view file, DecodeOptions options = {}, size_t block = 4096) {
  Decoded d;
  RecordingDecoder decoder(options, d.out);
  for (size_t pos = 0; pos < file.size(); pos += block) {
    const std::string_view b = file.substr(pos, block);
    if (!decoder.Feed({reinterpret_cast<const uint8_t*>(b.data()), b.size()})) break;
  }
  d.end = decoder.Finish();
  return d;
}

// The text of a decode without its two closing counter lines: the frames.
std::string FramesText(const std::string& text) {
  size_t end = text.size();
  for (int k = 0; k < 3 && end > 0; ++k) end = text.rfind('\n', end - 1);
  return end == std::string::npos ? std::string() : text.substr(0, end + 1);
}

TEST(Recorder, MemoryRecordingParsesBack) {
  Recorder rec;
  std::vector<uint8_t> a = {1, 2, 3}, b = {4};
  rec.Record(Direction::kHostToMachine, a, TimePoint{std::chrono::seconds(1)});
  rec.Record(Direction::kMachineToHost, b, TimePoint{std::chrono::seconds(1) + 2500us});
  Result<std::vector<RecordedChunk>> chunks = ParseRecording(rec.contents());
  ASSERT_TRUE(chunks) << chunks.error().ToString();
  ASSERT_EQ(chunks->size(), 2u);
  EXPECT_EQ((*chunks)[0].bytes, a);
  EXPECT_EQ((*chunks)[1].direction, Direction::kMachineToHost);
  EXPECT_EQ((*chunks)[1].offset, Duration(2500us));
}

TEST(Recorder, RejectsFilesThatAreNotRecordings) {
  EXPECT_EQ(ParseRecording("hello").error().code(), StatusCode::kDataError);
  std::string truncated = std::string(kRecordingMagic) + std::string("\x00\x00\x05\x01", 4);
  Result<std::vector<RecordedChunk>> r = ParseRecording(truncated);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("record 1 at byte 8"), std::string::npos)
      << r.error().message();
}

TEST(Recorder, FileRecordingMatchesMemoryRecording) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("hwlink_rec_" + std::to_string(getpid())))
          .string();
  Recorder mem;
  {
    Result<std::unique_ptr<Recorder>> file = Recorder::Open(path);
    ASSERT_TRUE(file) << file.error().ToString();
    RecordSession(mem);
    RecordSession(**file);
    ASSERT_TRUE((*file)->Flush().ok());
  }
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  EXPECT_EQ(bytes, mem.contents());
  EXPECT_FALSE(Recorder::Open("/nonexistent-dir/x.rec"));
}

TEST(Recorder, SessionDecodesToTheGoldenText) {
  Recorder rec;
  RecordSession(rec);
  Result<std::vector<RecordedChunk>> chunks = ParseRecording(rec.contents());
  ASSERT_TRUE(chunks);
  Decoded text = Decode(rec.contents());
  EXPECT_TRUE(text.end.ok()) << text.end.ToString();
  const std::string golden =
      "    0.000000 H>M HELLO v1.2 nonce=0x01020304 base=#0\n"
      "    0.001500 M>H HELLO_REPLY v1.2 accepted nonce=0x01020304 id=\"FDM1600-sim\" "
      "capacity=16 max_payload=240 resolution=1000nm executed<#0 received<#0 state=idle "
      "reports-next=0\n"
      "    0.003000 H>M DATA first=#0 (5 commands, 25 bytes)\n"
      "             #0 HOME xyz\n"
      "             #1 SET_TEMPERATURE liquefier 270.0C wait\n"
      "             #2 Z_STEP z=0.127mm thickness=0.127mm\n"
      "             #3 ROAD width=0.500mm flow=2.400mm3/s (1.000,2.000) (3.000,2.000)\n"
      "             #4 END\n"
      "    0.004500 M>H ACK received<#5 executed<#5 free=16 state=idle\n"
      "host to machine: 2 frames, 0 CRC errors, 0 resyncs, 0 bytes skipped\n"
      "machine to host: 2 frames, 0 CRC errors, 0 resyncs, 0 bytes skipped\n";
  EXPECT_EQ(text.out, golden);
  Decoded json = Decode(rec.contents(), {.json = true});
  EXPECT_TRUE(json.end.ok());
  EXPECT_NE(json.out.find("\"first_index\": 0"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("#3 ROAD"), std::string::npos);
  EXPECT_NE(json.out.find("\"commands\": 5,"), std::string::npos);
  EXPECT_NE(json.out.find("\"complete\": true"), std::string::npos);
}

TEST(Recorder, DecoderCountsGarbageAndWidensIndices) {
  HostConfig hc;
  hc.start_index = 70000;  // beyond 16 bits: the decoder must widen from the handshake
  HostSession host(hc);
  MachineSession machine;
  Recorder rec;
  TimePoint now{};
  ASSERT_TRUE(host.Submit(Dwell{5}));
  for (int i = 0; i < 3; ++i) {
    std::vector<uint8_t> h, m;
    host.TakeOutbox(now, h);
    h.insert(h.begin(), {0x11, kSync, 0x22});  // line noise before the frame
    rec.Record(Direction::kHostToMachine, h, now);
    machine.OnBytes(h, now);
    machine.TakeOutbox(now, m);
    rec.Record(Direction::kMachineToHost, m, now);
    host.OnBytes(m, now);
  }
  Result<std::vector<RecordedChunk>> chunks = ParseRecording(rec.contents());
  ASSERT_TRUE(chunks) << chunks.error().ToString();
  StreamDecoder s;
  bool found = false;
  for (const RecordedChunk& c : *chunks) {
    s.Feed(c.direction, c.offset, c.bytes, [&](const DecodedFrame& f) {
      if (f.type != static_cast<uint8_t>(FrameType::kData)) return;
      EXPECT_EQ(f.first_index, 70000u);
      ASSERT_EQ(f.commands.size(), 1u);
      EXPECT_EQ(f.commands[0], "#70000 DWELL 5ms");
      found = true;
    });
  }
  EXPECT_TRUE(found);
  EXPECT_GE(s.counters(Direction::kHostToMachine).resyncs, 1u);
  EXPECT_GE(s.counters(Direction::kHostToMachine).bytes_skipped, 3u);
}

TEST(Recorder, DecodePrintsTheRunsAckNakAndPongReportHeld) {
  // A machine at 70007 holding 70009..70011 and 70020..70024 beyond the gap: the runs are
  // widened from the received index, across a 16-bit wrap.
  Recorder rec;
  TimePoint now{};
  std::vector<uint8_t> hello, reply, credits;
  HelloReply r;
  r.capacity = 64;
  r.max_payload = 240;
  r.exec_next = r.recv_next = 70000;
  AppendFrame(hello, FrameType::kHello, 0, EncodePayload(Hello{1, 1, 9, 70000}));
  AppendFrame(reply, FrameType::kHelloReply, 0, EncodePayload(r));
  const std::vector<SackRange> runs = {{WireIndex(70009), WireIndex(70012)},
                                       {WireIndex(70020), WireIndex(70025)}};
  const CreditReport report{WireIndex(70007), WireIndex(70003), 60, MachineState::kRunning, runs};
  AppendFrame(credits, FrameType::kNak, report.recv_lo, EncodeAckPayload(report));
  AppendFrame(credits, FrameType::kAck, report.recv_lo, EncodeAckPayload(report));
  AppendFrame(credits, FrameType::kPong, 5, EncodePongPayload(report));
  const CreditReport none{WireIndex(70007), WireIndex(70003), 60, MachineState::kRunning, {}};
  AppendFrame(credits, FrameType::kAck, none.recv_lo, EncodeAckPayload(none));
  rec.Record(Direction::kHostToMachine, hello, now);
  rec.Record(Direction::kMachineToHost, reply, now);
  rec.Record(Direction::kMachineToHost, credits, now);
  const Decoded text = Decode(rec.contents());
  ASSERT_TRUE(text.end.ok()) << text.end.ToString();
  const std::string held = " held=#70009..#70011,#70020..#70024\n";
  EXPECT_NE(text.out.find("NAK received<#70007 executed<#70003 free=60 state=running" + held),
            std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("ACK received<#70007 executed<#70003 free=60 state=running" + held),
            std::string::npos)
      << text.out;
  EXPECT_NE(
      text.out.find("PONG token=5 received<#70007 executed<#70003 free=60 state=running" + held),
      std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("state=running\n"), std::string::npos) << "an ACK holding nothing";
  const Decoded json = Decode(rec.contents(), {.json = true});
  ASSERT_TRUE(json.end.ok());
  std::string compact;
  for (char c : json.out) {
    if (c != ' ' && c != '\n') compact += c;
  }
  const std::string held_json =
      "\"held\":[{\"first_index\":70009,\"end_index\":70012},"
      "{\"first_index\":70020,\"end_index\":70025}]";
  size_t count = 0;
  for (size_t at = compact.find(held_json); at != std::string::npos;
       at = compact.find(held_json, at + 1)) {
    ++count;
  }
  EXPECT_EQ(count, 3u) << json.out;
  EXPECT_NE(compact.find("\"held\":[]"), std::string::npos) << json.out;
}

// What a crash leaves: a recording cut anywhere. Everything before the cut is decoded, in
// blocks that split record headers too, and the cut is reported with its record and offset.
TEST(Recorder, TruncatedRecordingDecodesEverythingBeforeTheCut) {
  Recorder rec;
  const std::vector<size_t> ends = RecordLongSession(rec);
  const std::string& file = rec.contents();
  ASSERT_GE(ends.size(), 12u);
  ASSERT_EQ(ends.back(), file.size());
  const Decoded full = Decode(file);
  ASSERT_TRUE(full.end.ok()) << full.end.ToString();
  for (size_t cut = kRecordingMagic.size(); cut < file.size(); ++cut) {
    SCOPED_TRACE("cut at byte " + std::to_string(cut));
    const Decoded d = Decode(std::string_view(file).substr(0, cut), {}, 5);
    // The whole records before the cut, and the record it falls in.
    const auto next = std::lower_bound(ends.begin(), ends.end(), cut);
    const auto whole = static_cast<size_t>(next - ends.begin()) + (*next == cut ? 1 : 0);
    const size_t whole_end = whole == 0 ? kRecordingMagic.size() : ends[whole - 1];
    const std::string before = FramesText(Decode(std::string_view(file).substr(0, whole_end)).out);
    const std::string upto =
        whole < ends.size() ? FramesText(Decode(std::string_view(file).substr(0, ends[whole])).out)
                            : FramesText(full.out);
    const std::string got = FramesText(d.out);
    EXPECT_EQ(got.substr(0, before.size()), before) << "a frame of a whole record is missing";
    EXPECT_EQ(upto.substr(0, got.size()), got) << "decoded a frame that is not in the file";
    if (cut == whole_end) {
      EXPECT_TRUE(d.end.ok()) << d.end.ToString();  // a cut between records looks complete
      continue;
    }
    ASSERT_EQ(d.end.code(), StatusCode::kDataError);
    const std::string& m = d.end.message();
    EXPECT_NE(m.find("cut short"), std::string::npos) << m;
    EXPECT_NE(
        m.find("record " + std::to_string(whole + 1) + " at byte " + std::to_string(whole_end)),
        std::string::npos)
        << m;
    EXPECT_NE(m.find("at byte " + std::to_string(cut)), std::string::npos) << m;
    if (whole > 0) {
      EXPECT_NE(m.find("the last whole record, number " + std::to_string(whole) + ", is at "),
                std::string::npos)
          << m;
    }
    EXPECT_EQ(
        m.find("frames were decoded before that, the last whole one at ") == std::string::npos,
        got.empty())
        << m;
  }
}

TEST(Recorder, TruncatedRecordingStillGivesAWholeJsonDocument) {
  Recorder rec;
  RecordSession(rec);
  const std::string& file = rec.contents();
  const Decoded d = Decode(std::string_view(file).substr(0, file.size() - 3), {.json = true});
  EXPECT_EQ(d.end.code(), StatusCode::kDataError);
  EXPECT_NE(d.out.find("\"complete\": false,\n  \"error\": \"the recording is cut short"),
            std::string::npos)
      << d.out;
  EXPECT_EQ(d.out.substr(d.out.size() - 2), "}\n");
  EXPECT_NE(d.out.find("\"type\": \"HELLO_REPLY\""), std::string::npos);
}

TEST(Recorder, MalformedRecordsStopDecodingWhereTheyStart) {
  const std::string magic(kRecordingMagic);
  // A direction byte other than 0 or 1, after one whole record.
  std::string bad = magic + std::string("\x00\x00\x01\x11", 4) + "\x07";
  Decoded d = Decode(bad);
  EXPECT_EQ(d.end.code(), StatusCode::kDataError);
  EXPECT_NE(d.end.message().find("record 2 at byte 12 is malformed: its direction byte is 0x07"),
            std::string::npos)
      << d.end.message();
  // An empty record: a recorder never writes one, and endless zeros after a header are refused
  // at once.
  d = Decode(magic + std::string(1000, '\0'));
  EXPECT_NE(d.end.message().find("record 1 at byte 8 is malformed: it holds no bytes"),
            std::string::npos)
      << d.end.message();
  // A varint over 64 bits.
  d = Decode(magic + "\x01" + std::string(11, '\xff'));
  EXPECT_NE(d.end.message().find("longer than 64 bits"), std::string::npos) << d.end.message();
  // Not a recording at all, or only part of its header.
  EXPECT_NE(Decode(std::string(100, '\0')).end.message().find("not a link recording"),
            std::string::npos);
  EXPECT_NE(Decode("FDML").end.message().find("ends after 4 bytes, inside the"), std::string::npos);
  EXPECT_NE(Decode("").end.message().find("empty"), std::string::npos);
}

TEST(Recorder, RawInputWithoutFramesStopsAtTheGapLimit) {
  // Zeros are never a frame: decoding stops after kRawCaptureMaxGapBytes, not at the end.
  std::string out;
  RecordingDecoder decoder({.raw = true}, out);
  const std::vector<uint8_t> zeros(64 * 1024, 0);
  uint64_t fed = 0;
  while (decoder.Feed(zeros)) {
    fed += zeros.size();
    ASSERT_LE(fed, 2 * kRawCaptureMaxGapBytes);
    EXPECT_LT(out.size(), 4096u);  // nothing is buffered for output
  }
  const Status end = decoder.Finish();
  EXPECT_EQ(end.code(), StatusCode::kDataError);
  EXPECT_NE(end.message().find("no link frame in the"), std::string::npos) << end.message();
  EXPECT_NE(out.find("host to machine: 0 frames"), std::string::npos) << out;
}

TEST(Recorder, RawCaptureWithFramesBetweenNoiseDecodesToTheEnd) {
  // Frames every so often keep a long capture going: the limit is on the gap, not the size.
  HostSession host;
  std::vector<uint8_t> capture;
  TimePoint now{};
  for (int i = 0; i < 40; ++i) {
    capture.insert(capture.end(), kRawCaptureMaxGapBytes / 2, 0x11);  // noise
    host.TakeOutbox(now, capture);                                    // a HELLO
    now += std::chrono::seconds(3);
    host.OnTimer(now);
  }
  const Decoded d =
      Decode(std::string_view(reinterpret_cast<const char*>(capture.data()), capture.size()),
             {.raw = true}, 64 * 1024);
  EXPECT_TRUE(d.end.ok()) << d.end.ToString();
  EXPECT_NE(d.out.find("host to machine: 40 frames"), std::string::npos)
      << d.out.substr(d.out.size() - 200);
}

}  // namespace
}  // namespace fdm::hwlink
