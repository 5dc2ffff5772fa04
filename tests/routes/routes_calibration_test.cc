// The calibration endpoints read the configured calibration database: its profiles with their
// active fits, its runs and a run's measurements; without one they say so.
#include <gtest/gtest.h>

#include "fdm/calibdb/database.h"
#include "fdm/calibdb/defaults.h"
#include "routes_test_util.h"

namespace fdm::routes::testing {
namespace {

class CalibrationRoutesTest : public RoutesTest {
 protected:
  void UseDatabase() {
    config_.calibration_db = dir_.File("calib.sqlite");
    Result<calibdb::CalibrationDb> db = calibdb::CalibrationDb::Open(config_.calibration_db);
    ASSERT_TRUE(db) << db.error().ToString();
    Result<calibdb::CalibrationRun> run = db->CreateRun(
        calibdb::kDefaultProfileName, calibdb::FlowSetting::kDefault, "alice", "first block");
    ASSERT_TRUE(run) << run.error().ToString();
    run_id_ = run->id;
    calibdb::Measurement m;
    m.thickness = Length::Mm(0.127);
    m.flow_mm3_per_s = 1.3;
    m.width = Length::Mm(0.51);
    m.position = "north face";
    Result<std::vector<int64_t>> added = db->AddMeasurements(run_id_, {m}, "alice");
    ASSERT_TRUE(added) << added.error().ToString();
  }
  int64_t run_id_ = 0;
};

TEST_F(CalibrationRoutesTest, ProfilesRunsAndARunsMeasurementsAreRead) {
  UseDatabase();
  Start();
  api::ClientResponse profiles = Get("/v1/calibration/profiles");
  ASSERT_EQ(profiles.status, 200);
  const json p = Body(profiles)["profiles"];
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0]["name"], calibdb::kDefaultProfileName);
  ASSERT_TRUE(p[0]["active_fit"].is_object());
  EXPECT_FALSE(p[0]["active_fit"]["thicknesses_mm"].empty());

  api::ClientResponse runs = Get("/v1/calibration/runs");
  ASSERT_EQ(runs.status, 200);
  ASSERT_EQ(Body(runs)["runs"].size(), 1u);
  EXPECT_EQ(Body(runs)["runs"][0]["operator"], "alice");
  EXPECT_EQ(Body(runs)["runs"][0]["measurements"], 1);

  api::ClientResponse run = Get("/v1/calibration/runs/" + std::to_string(run_id_));
  ASSERT_EQ(run.status, 200);
  const json list = Body(run)["measurement_list"];
  ASSERT_EQ(list.size(), 1u);
  EXPECT_NEAR(list[0]["width_mm"].get<double>(), 0.51, 1e-9);
  EXPECT_EQ(list[0]["position"], "north face");

  EXPECT_EQ(Get("/v1/calibration/runs/999").status, 404);
  EXPECT_EQ(Get("/v1/calibration/runs/12abc").status, 400);
  EXPECT_EQ(Get("/v1/calibration/runs?profile=..%2Fx").status, 400);
  EXPECT_EQ(Get("/v1/calibration/runs?colour=blue").status, 400);
  EXPECT_EQ(Get("/v1/calibration/runs?profile=nope").status, 404);
}

TEST_F(CalibrationRoutesTest, WithoutACalibrationDatabaseTheyAreNotFoundAndSaySo) {
  Start();
  api::ClientResponse r = Get("/v1/calibration/runs");
  EXPECT_EQ(r.status, 404);
  EXPECT_NE(ErrorMessage(r).find("no calibration database is configured"), std::string::npos);
}

}  // namespace
}  // namespace fdm::routes::testing
