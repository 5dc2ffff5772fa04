#include "fdm/hwlink/frame_codec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace fdm::hwlink {
namespace {

std::vector<uint8_t> MakeFrame(FrameType type, uint16_t seq, std::vector<uint8_t> payload) {
  std::vector<uint8_t> out;
  AppendFrame(out, type, seq, payload);
  return out;
}

TEST(FrameCodec, LayoutIsSyncLenTypeSeqPayloadCrc) {
  std::vector<uint8_t> f = MakeFrame(FrameType::kData, 0x1234, {0xAA, 0xBB});
  ASSERT_GE(f.size(), kFrameOverhead + 2);
  EXPECT_EQ(f[0], kSync);
  EXPECT_EQ(f[1], 2);
  EXPECT_EQ(f[2], static_cast<uint8_t>(FrameType::kData));
  EXPECT_EQ(f[3], 0x34);
  EXPECT_EQ(f[4], 0x12);
  EXPECT_EQ(f[5], 0xAA);
  EXPECT_EQ(f[6], 0xBB);
}

TEST(FrameCodec, SyncAndEscapeBytesAreEscapedInside) {
  std::vector<uint8_t> f = MakeFrame(FrameType::kData, 0x7E7D, {kSync, kEscape, 0x01});
  EXPECT_EQ(std::count(f.begin(), f.end(), kSync), 1);  // only the leading one
  const std::vector<uint8_t> escaped_seq = {kEscape, 0x5E, kEscape, 0x5D};
  EXPECT_NE(std::search(f.begin(), f.end(), escaped_seq.begin(), escaped_seq.end()), f.end());
  FrameDecoder d;
  d.Feed(f);
  auto v = d.Next();
  ASSERT_TRUE(v.has_value());
  EXPECT_EQ(v->seq, 0x7E7D);
  EXPECT_EQ(std::vector<uint8_t>(v->payload.begin(), v->payload.end()),
            (std::vector<uint8_t>{kSync, kEscape, 0x01}));
  EXPECT_EQ(v->wire_size, f.size());
}

TEST(FrameCodec, AFrameCutShortIsAbandonedAtTheNextSync) {
  std::vector<uint8_t> a = MakeFrame(FrameType::kData, 1, std::vector<uint8_t>(100, 0x33));
  std::vector<uint8_t> b = MakeFrame(FrameType::kPing, 2, {});
  std::vector<uint8_t> stream(a.begin(), a.begin() + 20);  // the rest of `a` was lost
  stream.insert(stream.end(), b.begin(), b.end());
  FrameDecoder d;
  d.Feed(stream);
  auto v = d.Next();
  ASSERT_TRUE(v.has_value());  // found at once, without waiting for 80 more bytes
  EXPECT_EQ(v->seq, 2);
  EXPECT_EQ(d.counters().bytes_skipped, 20u);
}

TEST(FrameCodec, CheckSaysNeedMoreUntilComplete) {
  std::vector<uint8_t> f = MakeFrame(FrameType::kPing, 7, {});
  for (size_t n = 0; n < f.size(); ++n) {
    EXPECT_EQ(CheckFrame(std::span(f.data(), n)).kind, FrameCheck::Kind::kNeedMore) << n;
  }
  FrameCheck c = CheckFrame(f);
  EXPECT_EQ(c.kind, FrameCheck::Kind::kFrame);
  EXPECT_EQ(c.length, f.size());
}

TEST(FrameCodec, GarbageIsSkippedToTheNextSync) {
  std::vector<uint8_t> buf = {0x01, 0x02, 0x03, kSync, 0x00};
  FrameCheck c = CheckFrame(buf);
  EXPECT_EQ(c.kind, FrameCheck::Kind::kSkip);
  EXPECT_EQ(c.length, 3u);
}

TEST(FrameCodec, ImpossibleLengthSkipsAtOnce) {
  std::vector<uint8_t> buf = {kSync, static_cast<uint8_t>(kMaxPayload + 1), 0x02};
  FrameCheck c = CheckFrame(buf);
  EXPECT_EQ(c.kind, FrameCheck::Kind::kSkip);
  EXPECT_EQ(c.length, buf.size());
}

TEST(FrameCodec, BadCrcSkipsAndIsCounted) {
  std::vector<uint8_t> f = MakeFrame(FrameType::kData, 1, {1, 2, 3});
  f[6] ^= 0x10;
  FrameCheck c = CheckFrame(f);
  EXPECT_EQ(c.kind, FrameCheck::Kind::kSkip);
  EXPECT_TRUE(c.crc_error);
  FrameDecoder d;
  d.Feed(f);
  EXPECT_FALSE(d.Next().has_value());
  EXPECT_EQ(d.counters().crc_errors, 1u);
}

TEST(FrameCodec, DecoderFindsFramesByteByByteThroughGarbage) {
  std::vector<uint8_t> stream = {0x55, kSync, 0x03};  // noise, including a false sync
  std::vector<uint8_t> a = MakeFrame(FrameType::kData, 10, {0x7E, 0x7E, 0x01});
  std::vector<uint8_t> b = MakeFrame(FrameType::kPing, 11, {});
  stream.insert(stream.end(), a.begin(), a.end());
  stream.insert(stream.end(), {kSync, 0xFF, 0x00, 0x12});
  stream.insert(stream.end(), b.begin(), b.end());
  FrameDecoder d;
  std::vector<uint16_t> seqs;
  for (uint8_t byte : stream) {
    d.Feed(std::span(&byte, 1));
    while (auto f = d.Next()) seqs.push_back(f->seq);
  }
  EXPECT_EQ(seqs, (std::vector<uint16_t>{10, 11}));
  EXPECT_GT(d.counters().resyncs, 0u);
  EXPECT_EQ(d.buffered(), 0u);
}

TEST(FrameCodec, CountersDoNotDependOnHowBytesArrive) {
  // Garbage runs, a false sync with an impossible length, a frame with a bad CRC, good frames:
  // a decoder fed all at once, byte by byte or in odd pieces counts the same.
  std::vector<uint8_t> stream(50, 0x11);
  std::vector<uint8_t> good = MakeFrame(FrameType::kData, 10, {0x7E, 0x7D, 0x01});
  std::vector<uint8_t> bad = MakeFrame(FrameType::kPing, 11, {});
  bad[bad.size() - 2] ^= 0x01;
  for (const std::vector<uint8_t>* part : {&good, &bad, &good}) {
    stream.insert(stream.end(), part->begin(), part->end());
    stream.insert(stream.end(), {kSync, 0xFF, 0x22, 0x33, 0x44, 0x55, 0x66});
    stream.insert(stream.end(), 30, 0x22);
  }
  auto decode = [&](size_t piece) {
    FrameDecoder d;
    for (size_t pos = 0; pos < stream.size(); pos += piece) {
      d.Feed(std::span(stream).subspan(pos, std::min(piece, stream.size() - pos)));
      while (d.Next()) {
      }
    }
    return d.counters();
  };
  const DecoderCounters whole = decode(stream.size());
  EXPECT_EQ(whole.frames, 2u);
  EXPECT_EQ(whole.crc_errors, 1u);
  for (size_t piece : {1u, 2u, 3u, 7u}) {
    SCOPED_TRACE("pieces of " + std::to_string(piece));
    const DecoderCounters c = decode(piece);
    EXPECT_EQ(c.frames, whole.frames);
    EXPECT_EQ(c.crc_errors, whole.crc_errors);
    EXPECT_EQ(c.resyncs, whole.resyncs);
    EXPECT_EQ(c.bytes_skipped, whole.bytes_skipped);
  }
}

TEST(FrameCodec, FrameHiddenBehindAFalseStartIsFound) {
  // A noise sync whose length claims the real frame's bytes: the CRC fails once the claimed
  // bytes are there, and the decoder rescans from the byte after the false sync.
  std::vector<uint8_t> f = MakeFrame(FrameType::kData, 3, {9, 9, 9, 9});
  std::vector<uint8_t> stream = {kSync, 6};
  stream.insert(stream.end(), f.begin(), f.end());
  std::vector<uint8_t> g = MakeFrame(FrameType::kPing, 4, {});
  stream.insert(stream.end(), g.begin(), g.end());
  FrameDecoder d;
  d.Feed(stream);
  std::vector<uint16_t> seqs;
  while (auto fr = d.Next()) seqs.push_back(fr->seq);
  EXPECT_EQ(seqs, (std::vector<uint16_t>{3, 4}));
}

TEST(FrameCodec, RandomNoiseNeverYieldsAFrameAndNeverGrowsTheBuffer) {
  std::mt19937 rng(1234);
  FrameDecoder d;
  size_t frames = 0;
  for (int i = 0; i < 20000; ++i) {
    uint8_t chunk[37];
    for (uint8_t& b : chunk) b = static_cast<uint8_t>(rng() % 4 == 0 ? kSync : rng());
    d.Feed(chunk);
    while (d.Next()) ++frames;
    ASSERT_LE(d.buffered(), kMaxWireFrameSize + sizeof chunk);
  }
  EXPECT_EQ(frames, 0u);  // 2^-32 per candidate: none expected in this many
}

}  // namespace
}  // namespace fdm::hwlink
