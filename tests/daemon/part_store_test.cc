// Parts stored by their hash: equal bytes are stored once, a name with a path in it is only a
// label (the file on disk is the hash, inside parts/), and sizes are bounded.
#include "fdm/jobstore/part_store.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "fdm/common/atomic_file.h"
#include "jobstore_test_util.h"

namespace fdm::jobstore {
namespace {

using testing::Contents;
using testing::Names;
using testing::OpenStore;
using testing::TempDir;
using testing::TestClock;

TEST(PartStore, EqualPartsAreStoredOnce) {
  TempDir dir;
  Result<PartStore> parts = PartStore::Open(dir.File("parts"), 1000);
  ASSERT_TRUE(parts);
  Result<StoredPart> a = parts->Put("solid a\nendsolid a\n");
  Result<StoredPart> again = parts->Put("solid a\nendsolid a\n");
  Result<StoredPart> b = parts->Put("solid b\nendsolid b\n");
  ASSERT_TRUE(a && again && b);
  EXPECT_EQ(a->hash, again->hash);
  EXPECT_NE(a->hash, b->hash);
  EXPECT_EQ(a->bytes, 19u);
  EXPECT_TRUE(PartStore::IsHash(a->hash));
  EXPECT_EQ(Names(dir.File("parts")),
            (std::vector<std::string>{std::min(a->hash, b->hash), std::max(a->hash, b->hash)}));
  EXPECT_EQ(Contents(parts->PathOf(b->hash)), "solid b\nendsolid b\n");
}

TEST(PartStore, TheHashIsFnv1a64OfTheBytes) {
  TempDir dir;
  Result<PartStore> parts = PartStore::Open(dir.File("parts"), 1000);
  ASSERT_TRUE(parts);
  // FNV-1a 64 of "a" is af63dc4c8601ec8c (the published test vector).
  EXPECT_EQ(parts->Put("a")->hash, "af63dc4c8601ec8c");
}

TEST(PartStore, EmptyAndOversizedPartsAreRefused) {
  TempDir dir;
  Result<PartStore> parts = PartStore::Open(dir.File("parts"), 10);
  ASSERT_TRUE(parts);
  EXPECT_EQ(parts->Put("").error().code(), StatusCode::kDataError);
  Result<StoredPart> big = parts->Put("01234567890");
  ASSERT_FALSE(big);
  EXPECT_EQ(big.error().code(), StatusCode::kOutOfRange);
  EXPECT_NE(big.error().message().find("over the limit of 10 bytes"), std::string::npos)
      << big.error().message();
  EXPECT_TRUE(Names(dir.File("parts")).empty());
}

TEST(PartStore, ADifferentFileUnderAHashIsACollisionNotADuplicate) {
  TempDir dir;
  Result<PartStore> parts = PartStore::Open(dir.File("parts"), 1000);
  ASSERT_TRUE(parts);
  Result<StoredPart> a = parts->Put("a");
  ASSERT_TRUE(a);
  // Stand-in for two contents with one FNV hash: the stored file differs from what is put.
  ASSERT_TRUE(WriteFileAtomically(parts->PathOf(a->hash), "b").ok());
  Result<StoredPart> collided = parts->Put("a");
  ASSERT_FALSE(collided);
  EXPECT_EQ(collided.error().code(), StatusCode::kDataError);
  EXPECT_NE(collided.error().message().find("collision"), std::string::npos);
  EXPECT_EQ(Contents(parts->PathOf(a->hash)), "b") << "the stored part is kept";
}

TEST(PartStore, AStoredPartThatCannotBeReadIsNeverOverwritten) {
  TempDir dir;
  Result<PartStore> parts = PartStore::Open(dir.File("parts"), 1000);
  ASSERT_TRUE(parts);
  const std::string hash = "af63dc4c8601ec8c";  // of "a"
  std::filesystem::create_directory(parts->PathOf(hash));
  Result<StoredPart> put = parts->Put("a");
  ASSERT_FALSE(put);
  EXPECT_NE(put.error().message().find("reading the stored part"), std::string::npos)
      << put.error().message();
  EXPECT_TRUE(std::filesystem::is_directory(parts->PathOf(hash)));
}

TEST(PartStore, ANameWithAPathIsOnlyALabel) {
  TempDir dir;
  TestClock clock;
  const std::string state = dir.File("state");
  auto store = OpenStore(state, &clock);
  ASSERT_TRUE(store);
  Result<StoredPart> part = store->StorePart("solid x\nendsolid x\n");
  ASSERT_TRUE(part);
  NewJob job;
  job.name = "../../escape";
  job.profile = "p";
  job.machine = "m1";
  job.parts.push_back({"../../../etc/passwd", part->hash, 0, std::nullopt});
  job.parts.push_back({"/tmp/abs.stl", part->hash, 0, std::nullopt});
  Result<JobId> id = store->Submit(job, "test");
  ASSERT_TRUE(id) << id.error().ToString();
  Result<JobDetail> d = store->Show(*id);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->parts[0].name, "../../../etc/passwd") << "the name is kept as given";
  EXPECT_EQ(d->parts[1].name, "/tmp/abs.stl");
  // Nothing was written outside the state directory, and inside it only the hash.
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"state"});
  EXPECT_EQ(Names(state + "/parts"), std::vector<std::string>{part->hash});
  for (const std::string& n : Names(state)) {
    EXPECT_TRUE(n == "parts" || n.starts_with("jobs.sqlite")) << n;
  }
}

}  // namespace
}  // namespace fdm::jobstore
