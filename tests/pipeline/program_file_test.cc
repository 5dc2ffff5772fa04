// The machine program file: round trip, byte-identical output, every damaged byte refused before
// use, resumable at any z step, and the hex example of docs/PROGRAM.md decoding to what the
// document says.
#include "fdm/hwlink/program_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

#include "fdm/common/input_file.h"

namespace fdm::hwlink {
namespace {

std::span<const uint8_t> Bytes(std::string_view s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

// The program of the example in docs/PROGRAM.md: two z steps of one short road each.
ProgramFile Example() {
  ProgramWriter w;
  EXPECT_TRUE(w.Add(Home{}).ok());
  EXPECT_TRUE(w.Add(SetTemperature{Heater::kLiquefier, 2700, true}).ok());
  w.BeginStep(127, 0);
  EXPECT_TRUE(w.Add(ZStep{127, 127}).ok());
  EXPECT_TRUE(w.Add(Travel{{1000, 1000}, 2540}).ok());
  EXPECT_TRUE(w.Add(Road{508, 1241, {{11000, 1000}}}).ok());
  w.BeginStep(254, 1500);
  EXPECT_TRUE(w.Add(ZStep{254, 127}).ok());
  EXPECT_TRUE(w.Add(Road{508, 1241, {{1000, 1000}}}).ok());
  EXPECT_TRUE(w.Add(End{}).ok());
  ProgramHeader h;
  h.machine = "fdm1600";
  h.profile = "p400-t12-270-70-raster";
  h.calibration = "defaults-p400-t12-270-70-raster-v1";
  h.method = "local";
  h.parts.push_back({"abc.stl", PartHash::kFnv1a64, Fnv1a64(Bytes("abc")), 3});
  h.totals = {2, 2, 20000, 1414, 2443, 3000};
  return std::move(w).Finish(std::move(h));
}

std::vector<uint8_t> Encode(const ProgramFile& p) {
  Result<std::vector<uint8_t>> b = EncodeProgramFile(p);
  EXPECT_TRUE(b.has_value()) << b.error().ToString();
  return b ? *b : std::vector<uint8_t>{};
}

std::string Hex(const std::vector<uint8_t>& bytes) {
  std::string out;
  for (size_t i = 0; i < bytes.size(); ++i) {
    static const char* d = "0123456789abcdef";
    out += d[bytes[i] >> 4];
    out += d[bytes[i] & 15];
    out += (i % 16 == 15) ? '\n' : ' ';
  }
  if (!out.empty() && out.back() == ' ') out.back() = '\n';
  return out;
}

// The hex block of docs/PROGRAM.md that follows the line "<!-- example -->".
std::vector<uint8_t> DocumentExample() {
  Result<InputFile> doc = InputFile::Read(FDM_SOURCE_DIR "/docs/PROGRAM.md", 1 << 20);
  EXPECT_TRUE(doc.has_value()) << doc.error().ToString();
  if (!doc) return {};
  std::istringstream in{std::string(doc->bytes())};
  std::string line;
  bool seen_marker = false, in_block = false;
  std::vector<uint8_t> out;
  while (std::getline(in, line)) {
    if (line == "<!-- example -->") {
      seen_marker = true;
    } else if (seen_marker && !in_block && line.rfind("```", 0) == 0) {
      in_block = true;
    } else if (in_block && line.rfind("```", 0) == 0) {
      break;
    } else if (in_block) {
      std::istringstream words(line);
      std::string w;
      while (words >> w) out.push_back(static_cast<uint8_t>(std::stoul(w, nullptr, 16)));
    }
  }
  EXPECT_TRUE(in_block) << "docs/PROGRAM.md has no example block";
  return out;
}

TEST(ProgramFile, Fnv1a64MatchesItsReferenceValues) {
  EXPECT_EQ(Fnv1a64(Bytes("")), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a64(Bytes("a")), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a64(Bytes("foobar")), 0x85944171f73967e8ull);
}

TEST(ProgramFile, DecodesBackToTheSameProgram) {
  const ProgramFile p = Example();
  Result<ProgramFile> d = DecodeProgramFile(Encode(p));
  ASSERT_TRUE(d) << d.error().ToString();
  EXPECT_EQ(d->header, p.header);
  EXPECT_EQ(d->layers, p.layers);
  EXPECT_EQ(d->commands, p.commands);
  EXPECT_EQ(d->command_count, 8u);
}

TEST(ProgramFile, IdenticalProgramsGiveIdenticalFiles) {
  const std::string a = ::testing::TempDir() + "a.fdmprog." + std::to_string(getpid());
  const std::string b = ::testing::TempDir() + "b.fdmprog." + std::to_string(getpid());
  ASSERT_TRUE(WriteProgramFile(a, Example()).ok());
  ASSERT_TRUE(WriteProgramFile(b, Example()).ok());
  Result<InputFile> fa = InputFile::Read(a, 1 << 20), fb = InputFile::Read(b, 1 << 20);
  ASSERT_TRUE(fa && fb);
  EXPECT_EQ(fa->bytes(), fb->bytes());
  Result<ProgramFile> back = ReadProgramFile(a);
  ASSERT_TRUE(back) << back.error().ToString();
  EXPECT_EQ(back->header, Example().header);
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST(ProgramFile, EveryChangedByteIsRefusedBeforeAnythingIsUsed) {
  const std::vector<uint8_t> good = Encode(Example());
  for (size_t i = 0; i < good.size(); ++i) {
    for (uint8_t flip : {uint8_t{0x01}, uint8_t{0x80}}) {
      std::vector<uint8_t> bad = good;
      bad[i] ^= flip;
      Result<ProgramFile> d = DecodeProgramFile(bad);
      ASSERT_FALSE(d) << "byte " << i << " changed, file accepted";
      EXPECT_EQ(d.error().code(), StatusCode::kDataError);
    }
  }
  std::vector<uint8_t> bad = good;
  bad[40] ^= 0x04;
  Result<ProgramFile> d = DecodeProgramFile(bad);
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message().find("damaged"), std::string::npos) << d.error().message();
  // A truncated file is refused too.
  bad = good;
  bad.resize(good.size() - 9);
  EXPECT_FALSE(DecodeProgramFile(bad));
}

TEST(ProgramFile, StreamingResumesAtAnyZStep) {
  const ProgramFile p = Example();
  Result<std::vector<Command>> all = DecodeCommands(p.commands);
  ASSERT_TRUE(all);
  Result<std::vector<Command>> preamble = DecodeCommands(p.Preamble());
  ASSERT_TRUE(preamble);
  ASSERT_EQ(preamble->size(), 2u);
  for (size_t step = 0; step < p.layers.size(); ++step) {
    Result<std::vector<Command>> tail = DecodeCommands(p.From(step));
    ASSERT_TRUE(tail);
    ASSERT_EQ(tail->size(), all->size() - p.layers[step].command);
    EXPECT_EQ(std::get<ZStep>(tail->front()).z_um, p.layers[step].z_um);
    EXPECT_TRUE(std::equal(tail->begin(), tail->end(),
                           all->begin() + static_cast<std::ptrdiff_t>(p.layers[step].command)));
  }
}

TEST(ProgramFile, LayerEntryThatMissesItsZStepIsRefusedNamingIt) {
  ProgramFile p = Example();
  p.layers[1].byte_offset -= 1;
  Result<ProgramFile> d = DecodeProgramFile(Encode(p));  // a consistent CRC, a wrong index
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message().find("layer entry 1"), std::string::npos) << d.error().message();
}

TEST(ProgramFile, MissingFileIsNotFoundNamingThePath) {
  Result<ProgramFile> d = ReadProgramFile("/nonexistent/x.fdmprog");
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code(), StatusCode::kNotFound);
  EXPECT_NE(d.error().message().find("/nonexistent/x.fdmprog"), std::string::npos);
}

TEST(ProgramFile, TheHexExampleOfTheDocumentDecodesToWhatItSays) {
  const std::vector<uint8_t> doc = DocumentExample();
  const std::vector<uint8_t> ours = Encode(Example());
  EXPECT_EQ(doc, ours) << "the example in docs/PROGRAM.md should be:\n" << Hex(ours);
  Result<ProgramFile> d = DecodeProgramFile(doc);
  ASSERT_TRUE(d) << d.error().ToString();
  EXPECT_EQ(d->header.machine, "fdm1600");
  EXPECT_EQ(d->header.method, "local");
  ASSERT_EQ(d->header.parts.size(), 1u);
  EXPECT_EQ(d->header.parts[0].hash, 0xe71fa2190541574bull);
  ASSERT_EQ(d->layers.size(), 2u);
  EXPECT_EQ(d->layers[1].z_um, 254u);
  EXPECT_EQ(d->layers[1].start_ms, 1500u);
  Result<std::vector<Command>> c = DecodeCommands(d->commands);
  ASSERT_TRUE(c);
  ASSERT_EQ(c->size(), 8u);
  EXPECT_EQ(std::get<Road>((*c)[4]), (Road{508, 1241, {{11000, 1000}}}));
}

}  // namespace
}  // namespace fdm::hwlink
