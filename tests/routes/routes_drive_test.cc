// The program uploads and the drive endpoint through a real server: what is stored, what reaches
// the daemon's Drive, and every refusal, which reaches neither the store nor the daemon.
#include <fmt/format.h>

#include "../support/value_or_fail.h"
#include "fdm/common/input_file.h"
#include "fdm/hwlink/program_file.h"
#include "routes_test_util.h"

namespace fdm::routes::testing {
namespace {

using test_support::ValueOrFail;
using Op = DriveRequest::Op;

// A valid program file: homing and heating, then `steps` z steps of `roads` roads each.
std::string ProgramBytes(int steps, int roads = 1) {
  hwlink::ProgramWriter w;
  EXPECT_TRUE(w.Add(hwlink::Home{}).ok());
  EXPECT_TRUE(w.Add(hwlink::SetTemperature{hwlink::Heater::kLiquefier, 2700, true}).ok());
  for (int i = 0; i < steps; ++i) {
    const uint32_t z = 254 * static_cast<uint32_t>(i + 1);
    w.BeginStep(z, 1000 * static_cast<uint64_t>(i));
    EXPECT_TRUE(w.Add(hwlink::ZStep{z, 254}).ok());
    for (int r = 0; r < roads; ++r) {
      EXPECT_TRUE(w.Add(hwlink::Road{500, 1241, {{10000 + 1000 * (r % 50), 5000}}}).ok());
    }
  }
  EXPECT_TRUE(w.Add(hwlink::End{}).ok());
  hwlink::ProgramHeader h;
  h.machine = "fdm1600";
  h.profile = "p400-t12-270-70-raster";
  h.calibration = "defaults-p400-t12-270-70-raster-v1";
  h.method = "local";
  h.totals.z_steps = static_cast<uint32_t>(steps);
  h.totals.estimated_ms = 1000 * static_cast<uint64_t>(steps);
  const std::vector<uint8_t> bytes = ValueOrFail(
      hwlink::EncodeProgramFile(std::move(w).Finish(std::move(h))), "encode the program");
  return std::string(bytes.begin(), bytes.end());
}

std::string HashOf(const std::string& bytes) {
  return fmt::format(
      "{:016x}", hwlink::Fnv1a64({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}));
}

class DriveRoutesTest : public RoutesTest {
 protected:
  std::string uploads() const { return state_dir() + "/programs/uploads"; }
  // POST /v1/programs; the hash answered ("" and a failed test when refused).
  std::string UploadProgram(const std::string& bytes) {
    const api::ClientResponse r = Send({"POST", "/v1/programs", std::nullopt, bytes});
    if (r.status != 201) {
      ADD_FAILURE() << "program upload: " << r.status << " " << r.body;
      return "";
    }
    return Body(r).value("program", "");
  }
  // POST /v1/machines/sim/drive with `body`, answered 200; the request the daemon was given.
  DriveRequest Drive(const json& body) {
    const size_t before = control_->drives().size();
    const api::ClientResponse r = Post("/v1/machines/sim/drive", body);
    EXPECT_EQ(r.status, 200) << body << ": " << r.body;
    const auto drives = control_->drives();
    if (drives.size() != before + 1) {
      ADD_FAILURE() << body << " did not reach the daemon once";
      return {};
    }
    EXPECT_EQ(drives.back().first, "sim");
    return drives.back().second;
  }
};

TEST_F(DriveRoutesTest, ProgramUploadIsStoredByHashWithItsFigures) {
  Start();
  const std::string bytes = ProgramBytes(3, 2);
  const api::ClientResponse r = Send({"POST", "/v1/programs", std::nullopt, bytes});
  ASSERT_EQ(r.status, 201) << r.body;
  const json body = Body(r);
  EXPECT_EQ(body["program"], HashOf(bytes));
  EXPECT_EQ(body["bytes"], bytes.size());
  EXPECT_EQ(body["commands"], 2 + 3 * 3 + 1);
  EXPECT_EQ(body["z_steps"], 3);
  EXPECT_EQ(body["estimated_s"], 3.0);
  EXPECT_EQ(fdm::testing::Names(uploads()), std::vector<std::string>{HashOf(bytes)});
  const InputFile stored =
      ValueOrFail(InputFile::Read(uploads() + "/" + HashOf(bytes), 1 << 20), "read the upload");
  EXPECT_EQ(stored.bytes(), bytes);
  // The same program again is the same file; another is a second one.
  EXPECT_EQ(UploadProgram(bytes), HashOf(bytes));
  EXPECT_EQ(UploadProgram(ProgramBytes(1)), HashOf(ProgramBytes(1)));
  EXPECT_EQ(fdm::testing::Names(uploads()).size(), 2u);
}

TEST_F(DriveRoutesTest, UploadsNotUploadedAgainForAWeekAreRemovedByTheNextUpload) {
  Start();
  namespace fs = std::filesystem;
  const std::string old_bytes = ProgramBytes(1), recent_bytes = ProgramBytes(2);
  const std::string old_hash = UploadProgram(old_bytes), recent = UploadProgram(recent_bytes);
  ASSERT_EQ(fdm::testing::Names(uploads()).size(), 2u);
  const auto now = fs::file_time_type::clock::now();
  fs::last_write_time(uploads() + "/" + old_hash, now - std::chrono::hours(8 * 24));
  fs::last_write_time(uploads() + "/" + recent, now - std::chrono::hours(6 * 24));
  const std::string fresh = UploadProgram(ProgramBytes(3));
  std::vector<std::string> want = {recent, fresh};
  std::sort(want.begin(), want.end());
  EXPECT_EQ(fdm::testing::Names(uploads()), want);
  // Uploading a program again renews it: the next upload keeps it.
  fs::last_write_time(uploads() + "/" + recent, now - std::chrono::hours(8 * 24));
  EXPECT_EQ(UploadProgram(recent_bytes), recent);
  const std::string another = UploadProgram(ProgramBytes(4));
  want.push_back(another);
  std::sort(want.begin(), want.end());
  EXPECT_EQ(fdm::testing::Names(uploads()), want);
}

TEST_F(DriveRoutesTest, DamagedProgramIs400BadProgramAndNothingStored) {
  Start();
  const std::string good = ProgramBytes(2);
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x10;
  ExpectRefused({"POST", "/v1/programs", std::nullopt, flipped}, 400, "bad_program", "CRC");
  ExpectRefused({"POST", "/v1/programs", std::nullopt, good.substr(0, good.size() - 7)}, 400,
                "bad_program", "not a valid program file");
  ExpectRefused({"POST", "/v1/programs", std::nullopt, std::string()}, 400, "bad_program",
                "0 bytes");
  ExpectRefused({"POST", "/v1/programs", std::nullopt, BlockStl()}, 400, "bad_program",
                "not a valid program file");
  ExpectRefused({"POST", "/v1/programs?name=x", std::nullopt, good}, 400, "bad_request",
                "unknown query parameter 'name'");
  std::error_code ec;
  EXPECT_FALSE(std::filesystem::exists(uploads(), ec)) << "a refused upload made the folder";
  // Beside a stored one, a damaged upload leaves the folder as it was.
  ASSERT_FALSE(UploadProgram(good).empty());
  ExpectRefused({"POST", "/v1/programs", std::nullopt, flipped}, 400, "bad_program", "CRC");
  EXPECT_EQ(fdm::testing::Names(uploads()), std::vector<std::string>{HashOf(good)});
}

TEST_F(DriveRoutesTest, OversizedProgramIs413BeforeAnythingIsStored) {
  limits_.max_body_bytes = 8 * 1024;
  Start();
  const std::string big = ProgramBytes(40, 20);
  ASSERT_GT(big.size(), limits_.max_body_bytes);
  ExpectRefused({"POST", "/v1/programs", std::nullopt, big}, 413, "payload_too_large",
                "over the limit of 8192 bytes");
  std::error_code ec;
  EXPECT_FALSE(std::filesystem::exists(uploads(), ec));
  const std::string fits = ProgramBytes(4, 5);
  ASSERT_LE(fits.size(), limits_.max_body_bytes);
  EXPECT_EQ(UploadProgram(fits), HashOf(fits));
}

TEST_F(DriveRoutesTest, EachOperationReachesTheDaemonAsItsRequest) {
  Start();
  control_->SetDrive(DriveResult{40, 42, "homing"});
  const api::ClientResponse r = Post("/v1/machines/sim/drive", {{"op", "home"}, {"axes", "zx"}});
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(Body(r), json({{"first_index", 40}, {"end_index", 42}, {"message", "homing"}}));
  ASSERT_EQ(control_->drives().size(), 1u);
  EXPECT_EQ(control_->drives()[0].second.op, Op::kHome);
  EXPECT_EQ(control_->drives()[0].second.axes, 5);
  EXPECT_EQ(Drive({{"op", "home"}}).axes, 7) << "every axis by default";

  const DriveRequest jog =
      Drive({{"op", "jog"}, {"dx_mm", 10}, {"dy_mm", -5.5}, {"dz_mm", 0.254}, {"speed_mm_s", 30}});
  EXPECT_EQ(jog.op, Op::kJog);
  EXPECT_EQ(jog.dx_mm, 10);
  EXPECT_EQ(jog.dy_mm, -5.5);
  EXPECT_EQ(jog.dz_mm, 0.254);
  EXPECT_EQ(jog.speed_mm_s, 30);
  const DriveRequest short_jog = Drive({{"op", "jog"}, {"dy_mm", 1}});
  EXPECT_EQ(short_jog.dx_mm, 0);
  EXPECT_EQ(short_jog.speed_mm_s, 20) << "the default speed";

  const DriveRequest heat =
      Drive({{"op", "temperature"}, {"heater", "chamber"}, {"target_c", 70}, {"wait", true}});
  EXPECT_EQ(heat.op, Op::kTemperature);
  EXPECT_EQ(heat.heater, "chamber");
  EXPECT_EQ(heat.target_c, 70);
  EXPECT_TRUE(heat.wait);
  EXPECT_FALSE(Drive({{"op", "temperature"}, {"heater", "liquefier"}, {"target_c", 0}}).wait);

  const DriveRequest road =
      Drive({{"op", "extrude"}, {"length_mm", 15}, {"width_mm", 0.6}, {"thickness_mm", 0.3}});
  EXPECT_EQ(road.op, Op::kExtrude);
  EXPECT_EQ(road.length_mm, 15);
  EXPECT_EQ(road.width_mm, 0.6);
  EXPECT_EQ(road.thickness_mm, 0.3);

  const std::string hash = UploadProgram(ProgramBytes(5));
  // The daemon names the program by its file, the answer by its hash.
  control_->SetDrive(DriveResult{5, 14, uploads() + "/" + hash + ": the whole program"});
  const api::ClientResponse ran =
      Post("/v1/machines/sim/drive", {{"op", "program"}, {"program", hash}});
  EXPECT_EQ(Body(ran)["message"], "program " + hash + ": the whole program") << ran.body;
  const DriveRequest whole = control_->drives().back().second;
  EXPECT_EQ(whole.op, Op::kProgram);
  EXPECT_EQ(whole.program_path, uploads() + "/" + hash);
  EXPECT_FALSE(whole.from_step);
  EXPECT_FALSE(whole.to_step);
  const DriveRequest range =
      Drive({{"op", "program"}, {"program", hash}, {"from_step", 2}, {"to_step", 4}});
  EXPECT_EQ(range.from_step, 2u);
  EXPECT_EQ(range.to_step, 4u);
  EXPECT_EQ(Drive({{"op", "program"}, {"program", hash}, {"from_step", 3}}).from_step, 3u);
  EXPECT_FALSE(range.calibration_run);
  EXPECT_EQ(Drive({{"op", "program"}, {"program", hash}, {"calibration_run", 4}}).calibration_run,
            std::optional<int64_t>(4));

  EXPECT_EQ(Drive({{"op", "stop"}}).op, Op::kEmergencyStop);
}

TEST_F(DriveRoutesTest, BadDriveRequestsAre400NamingTheMemberAndReachNothing) {
  Start();
  control_->SetDrive(DriveResult{1, 2, "done"});
  const std::string hash = UploadProgram(ProgramBytes(2));
  const std::string drive = "/v1/machines/sim/drive";
  const auto refused = [&](const json& body, const std::string& message) {
    ExpectRefused({"POST", drive, body}, 400, "bad_request", message);
  };
  refused({{"op", "dance"}}, "op: 'dance' is not an operation (operations: home, jog");
  refused({{"axes", "xyz"}}, "op: required");
  refused({{"op", 3}}, "op: expected a string, found an integer");
  refused(json::array({1}), "the body: expected an object, found an array");
  refused({{"op", "home"}, {"dx_mm", 1}}, "unknown key 'dx_mm' (known: op, axes)");
  refused({{"op", "stop"}, {"now", true}}, "unknown key 'now' (known: op)");
  refused({{"op", "jog"}, {"axes", "x"}}, "unknown key 'axes'");
  refused({{"op", "home"}, {"axes", "xq"}}, "axes: 'xq' must name each of x, y and z");
  refused({{"op", "home"}, {"axes", "xx"}}, "at most once");
  refused({{"op", "home"}, {"axes", ""}}, "axes: names no axis");
  refused({{"op", "home"}, {"axes", 7}}, "axes: expected a string, found an integer");
  refused({{"op", "jog"}, {"dx_mm", "10mm"}}, "dx_mm: expected a number, found a string");
  refused({{"op", "jog"}, {"speed_mm_s", nullptr}}, "speed_mm_s: expected a number, found null");
  refused({{"op", "temperature"}, {"target_c", 270}}, "heater: required for temperature");
  refused({{"op", "temperature"}, {"heater", "nozzle"}, {"target_c", 270}},
          "heater: 'nozzle' is not liquefier or chamber");
  refused({{"op", "temperature"}, {"heater", "liquefier"}}, "target_c: required");
  refused({{"op", "temperature"}, {"heater", "liquefier"}, {"target_c", 270}, {"wait", "yes"}},
          "wait: expected a boolean, found a string");
  refused({{"op", "extrude"}, {"width_mm", true}}, "width_mm: expected a number, found a boolean");
  refused({{"op", "program"}}, "program: required for program");
  refused({{"op", "program"}, {"program", "../../etc/passwd"}},
          "program: '../../etc/passwd' is not a program hash");
  refused({{"op", "program"}, {"program", hash}, {"from_step", 0}}, "from_step: 0 is not 1 to");
  refused({{"op", "program"}, {"program", hash}, {"to_step", 1.5}},
          "to_step: expected an integer, found a number with a fraction");
  refused({{"op", "program"}, {"program", hash}, {"from_step", 3}, {"to_step", 2}},
          "to_step: 2 is before from_step 3");
  ExpectRefused({"POST", drive, json{{"op", "program"}, {"program", "0123456789abcdef"}}}, 404,
                "unknown_program", "no program '0123456789abcdef' was uploaded");
  ExpectRefused({"POST", drive}, 400, "bad_request", "the request body is empty");
  ExpectRefused({"POST", drive + "?force=1", json{{"op", "stop"}}}, 400, "bad_request",
                "unknown query parameter 'force'");
  ExpectRefused({"POST", "/v1/machines/nope/drive", json{{"op", "stop"}}}, 404, "not_found",
                "no machine 'nope' is configured");
  ExpectRefused({"POST", "/v1/machines/..%2F..%2Fetc/drive", json{{"op", "stop"}}}, 400,
                "bad_request", "the machine '../../etc' is not a name");
  ExpectRefused({"POST", "/v1/machines/../drive", json{{"op", "stop"}}}, 400, "bad_request",
                "is not a name");
  ExpectRefused({"GET", drive}, 405, "method_not_allowed", "");
  EXPECT_TRUE(control_->drives().empty()) << "a refused request reached the daemon";
}

TEST_F(DriveRoutesTest, TheDaemonsRefusalsMapToTheirStatuses) {
  Start();
  const std::string drive = "/v1/machines/sim/drive";
  const json home = {{"op", "home"}};
  control_->SetDrive(
      Status::FailedPrecondition("machine 'sim' is busy with job 12: pause or cancel it first"));
  ExpectRefused({"POST", drive, home}, 409, "conflict", "machine 'sim' is busy with job 12");
  control_->SetDrive(Status::Unavailable("machine 'sim' is not connected (lost)"));
  ExpectRefused({"POST", drive, home}, 503, "unavailable", "is not connected");
  control_->SetDrive(Status::InvalidArgument("jog: the move would leave the envelope"));
  ExpectRefused({"POST", drive, json{{"op", "jog"}, {"dx_mm", 900}}}, 400, "bad_request",
                "leave the envelope");
  EXPECT_EQ(control_->drives().size(), 3u);
}

TEST_F(DriveRoutesTest, MachinesShowTheMachinesExecutedIndex) {
  Start();
  MachineState sim;
  sim.name = "sim";
  sim.link = "connected";
  sim.activity = "idle";
  sim.exec_next = 1234;
  control_->SetMachines({sim});
  EXPECT_EQ(Body(Get("/v1/machines/sim"))["exec_next"], 1234);
  EXPECT_TRUE(Body(Get("/v1/machines/p400"))["exec_next"].is_null())
      << "a machine its runner has not reported";
}

}  // namespace
}  // namespace fdm::routes::testing
