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

// Runs a short session between a host and a machine, recording both directions.
void RecordSession(Recorder& rec) {
  HostConfig hc;
  hc.nonce = 0x01020304;
  HostSession host(hc);
  MachineConfig mc;
  mc.machine_id = "FDM1600-sim";
  mc.capacity = 16;
  MachineSession machine(mc);
  TimePoint now{std::chrono::seconds(10)};
  ASSERT_TRUE(host.Submit(Home{}));
  ASSERT_TRUE(host.Submit(SetTemperature{Heater::kLiquefier, 2700, true}));
  ASSERT_TRUE(host.Submit(ZStep{127, 127}));
  ASSERT_TRUE(host.Submit(Road{500, 2400, {{1000, 2000}, {3000, 2000}}}));
  ASSERT_TRUE(host.Submit(End{}));
  for (int i = 0; i < 4; ++i) {
    std::vector<uint8_t> h, m;
    host.TakeOutbox(now, h);
    rec.Record(Direction::kHostToMachine, h, now);
    machine.OnBytes(h, now);
    now += std::chrono::microseconds(1500);
    while (machine.CanExecute()) machine.PopExecuted(now);
    machine.TakeOutbox(now, m);
    rec.Record(Direction::kMachineToHost, m, now);
    host.OnBytes(m, now);
    now += std::chrono::microseconds(1500);
  }
  ASSERT_EQ(machine.exec_next(), 5u);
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
  DecodedStream stream = DecodeChunks(*chunks);
  EXPECT_EQ(stream.commands, 5u);
  const std::string golden =
      "    0.000000 H>M HELLO v1.0 nonce=0x01020304 base=#0\n"
      "    0.001500 M>H HELLO_REPLY v1.0 accepted nonce=0x01020304 id=\"FDM1600-sim\" "
      "capacity=16 max_payload=240 resolution=1000nm executed<#0 received<#0 state=idle\n"
      "    0.003000 H>M DATA first=#0 (5 commands, 25 bytes)\n"
      "             #0 HOME xyz\n"
      "             #1 SET_TEMPERATURE liquefier 270.0C wait\n"
      "             #2 Z_STEP z=0.127mm thickness=0.127mm\n"
      "             #3 ROAD width=0.500mm flow=2.400mm3/s (1.000,2.000) (3.000,2.000)\n"
      "             #4 END\n"
      "    0.004500 M>H ACK received<#5 executed<#5 free=16 state=idle\n"
      "host to machine: 2 frames, 0 CRC errors, 0 resyncs, 0 bytes skipped\n"
      "machine to host: 2 frames, 0 CRC errors, 0 resyncs, 0 bytes skipped\n";
  EXPECT_EQ(FormatDecoded(stream), golden);
  JsonWriter json;
  WriteDecodedJson(stream, json);
  EXPECT_NE(json.str().find("\"first_index\": 0"), std::string::npos) << json.str();
  EXPECT_NE(json.str().find("#3 ROAD"), std::string::npos);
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
  DecodedStream s = DecodeChunks(*ParseRecording(rec.contents()));
  bool found = false;
  for (const DecodedFrame& f : s.frames) {
    if (f.type == static_cast<uint8_t>(FrameType::kData)) {
      EXPECT_EQ(f.first_index, 70000u);
      ASSERT_EQ(f.commands.size(), 1u);
      EXPECT_EQ(f.commands[0], "#70000 DWELL 5ms");
      found = true;
    }
  }
  EXPECT_TRUE(found);
  EXPECT_GE(s.host_to_machine.resyncs, 1u);
  EXPECT_GE(s.host_to_machine.bytes_skipped, 3u);
}

}  // namespace
}  // namespace fdm::hwlink
