// POST /v1/parts: STL uploads are checked before they are stored; refused ones store nothing.
#include <fmt/format.h>

#include "fdm/common/input_file.h"
#include "routes_test_util.h"
#include "temp_dir.h"

namespace fdm::routes::testing {
namespace {

using fdm::testing::Contents;

TEST_F(RoutesTest, UploadStoresBinaryAndAsciiStlByHash) {
  Start();
  for (const bool ascii : {false, true}) {
    const std::string stl = BlockStl(10, ascii);
    const api::ClientResponse r =
        Send({"POST", "/v1/parts?name=block.stl", std::nullopt, stl, "model/stl"});
    ASSERT_EQ(r.status, 201) << r.body;
    const json body = Body(r);
    EXPECT_EQ(body["facets"], 12);
    EXPECT_EQ(body["bytes"], stl.size());
    EXPECT_EQ(body["format"], ascii ? "ascii" : "binary");
    EXPECT_EQ(body["name"], "block.stl");
    const std::string hash = body["hash"];
    EXPECT_TRUE(jobstore::PartStore::IsHash(hash)) << hash;
    EXPECT_EQ(Contents(store_->parts().PathOf(hash)), stl);
  }
  // The same bytes again: the same hash, stored once.
  const std::string first = Upload(BlockStl());
  EXPECT_EQ(Upload(BlockStl()), first);
  EXPECT_EQ(fdm::testing::Names(store_->parts().directory()).size(), 2u);
  EXPECT_EQ(topic_->last_id(), 0u) << "an upload is not a job event";
}

TEST_F(RoutesTest, UnreadableStlIsRefusedAndNothingStored) {
  Start();
  // A binary header whose count promises 100 facets, with room for 2.
  std::string truncated = BlockStl().substr(0, 84 + 2 * 50);
  truncated[80] = 100;
  ExpectRefused({"POST", "/v1/parts?name=cut.stl", std::nullopt, truncated}, 400, "bad_stl",
                "cut.stl: binary STL header declares 100 facets");
  ExpectRefused({"POST", "/v1/parts", std::nullopt, "solid x\n  facet normal 0 0 1\n  outer\n"},
                400, "bad_stl", "the upload:");
  // Readable, but nothing to build.
  ExpectRefused({"POST", "/v1/parts", std::nullopt, std::string(84, '\0')}, 400, "bad_stl",
                "holds no facets");
  ExpectRefused({"POST", "/v1/parts", std::nullopt, "solid empty\nendsolid empty\n"}, 400,
                "bad_stl", "holds no facets");
  ExpectRefused({"POST", "/v1/parts", std::nullopt, std::string()}, 400, "bad_stl", "empty");
  EXPECT_TRUE(fdm::testing::Names(store_->parts().directory()).empty());
}

TEST_F(RoutesTest, OversizedUploadIs413AndNothingStored) {
  Start();
  const std::string big = SphereStl(8000);  // 400,084 bytes, over the 256 KiB the test allows
  ASSERT_GT(big.size(), config_.queue.max_parts_bytes);
  ExpectRefused({"POST", "/v1/parts", std::nullopt, big}, 413, "payload_too_large",
                "over the limit of 256 KiB");
  // Just within the limit is fine.
  const std::string fits = SphereStl(4000);
  ASSERT_LE(fits.size(), config_.queue.max_parts_bytes);
  EXPECT_FALSE(Upload(fits).empty());
}

TEST_F(RoutesTest, UploadRefusesOtherContentTypesAndBadNames) {
  Start();
  ExpectRefused({"POST", "/v1/parts", std::nullopt, BlockStl(), "application/json"}, 415,
                "unsupported_media_type", "not 'application/json'");
  ExpectRefused({"POST", "/v1/parts", std::nullopt, BlockStl(), ""}, 415, "unsupported_media_type",
                "without a Content-Type");
  ExpectRefused({"POST", "/v1/parts?name=..%2F..%2Fetc%2Fpasswd", std::nullopt, BlockStl()}, 400,
                "bad_request", "'../../etc/passwd' is not a name");
  ExpectRefused({"POST", "/v1/parts?name=a&name=b", std::nullopt, BlockStl()}, 400, "bad_request",
                "given twice");
  ExpectRefused({"POST", "/v1/parts?colour=red", std::nullopt, BlockStl()}, 400, "bad_request",
                "unknown query parameter 'colour'");
  // A media type's parameters and case do not matter.
  const api::ClientResponse r =
      Send({"POST", "/v1/parts", std::nullopt, BlockStl(), "Application/Octet-Stream; x=1"});
  EXPECT_EQ(r.status, 201) << r.body;
}

}  // namespace
}  // namespace fdm::routes::testing
