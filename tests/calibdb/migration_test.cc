// Migrations from the first schema to the current one keep the data.
#include <gtest/gtest.h>

#include "fdm/calibdb/database.h"
#include "fdm/calibdb/stored_flow_model.h"
#include "test_util.h"

namespace fdm::calibdb {
namespace {

using testing::RawDb;
using testing::TempDir;

OpenOptions AtVersion(int version) {
  OpenOptions o;
  o.schema_version = version;
  o.seed_defaults = false;
  return o;
}

// A schema-1 database as an old program left it: reference data, a profile, a run with
// measurements, and two generations of piecewise tables of which the second is active.
void FillVersion1(const std::string& path) {
  RawDb raw(path);
  const std::string err = raw.Exec(R"sql(
    INSERT INTO machines VALUES (1, 'fdm1600', 'Stratasys FDM 1600', 254, 254, 254, 300, 70);
    INSERT INTO materials VALUES (1, 'p400-abs', 'ABS');
    INSERT INTO nozzles VALUES (1, 't12', 0.3048, 0.1016, 0.4064, 0.3048, 1.016);
    INSERT INTO profiles VALUES (1, 'legacy', 1, 1, 1, 270, 70, 20.32, 'raster',
                                 '2025-03-01T10:00:00Z');
    INSERT INTO calibration_runs VALUES (1, 'run-0001', 1, '2025-03-02T10:00:00Z', 'justin',
                                         270, 70, 'raster', 'default', 'block a');
    INSERT INTO measurements VALUES (1, 1, 0.127, 0.9, 0.36, 'north', 1.5, 'curl', '2025-03-02T11:00:00Z', 'justin');
    INSERT INTO measurements VALUES (2, 1, 0.127, 1.3, 0.50, 'south', NULL, '', '2025-03-02T11:05:00Z', 'justin');
    INSERT INTO flow_curves VALUES (1, 1, 0.127, 0.30, 0.80, 'default', '2025-03-01T10:00:00Z', 0);
    INSERT INTO curve_knots VALUES (1, 0, 0.7, 0.30), (1, 1, 1.9, 0.80);
    INSERT INTO flow_curves VALUES (2, 1, 0.127, 0.32, 0.85, 'fit', '2025-03-03T09:00:00Z', 1);
    INSERT INTO curve_knots VALUES (2, 0, 0.8, 0.32), (2, 1, 1.2, 0.50), (2, 2, 2.0, 0.85);
    INSERT INTO flow_curves VALUES (3, 1, 0.254, 0.40, 1.00, 'fit', '2025-03-03T09:00:00Z', 1);
    INSERT INTO curve_knots VALUES (3, 0, 1.8, 0.40), (3, 1, 5.0, 1.00);
  )sql");
  ASSERT_EQ(err, "");
}

TEST(Migration, FromTheFirstSchemaToTheCurrentKeepsTheData) {
  TempDir dir;
  const std::string path = dir.File("old.sqlite");
  {
    Result<CalibrationDb> v1 = CalibrationDb::Open(path, AtVersion(1));
    ASSERT_TRUE(v1) << v1.error().message();
    EXPECT_EQ(v1->schema_version(), 1);
  }
  FillVersion1(path);

  Result<CalibrationDb> db = CalibrationDb::Open(path);
  ASSERT_TRUE(db) << db.error().message();
  EXPECT_EQ(db->schema_version(), 4);
  RawDb raw(path);
  EXPECT_EQ(raw.Text("PRAGMA integrity_check"), "ok");
  EXPECT_EQ(raw.Text("PRAGMA foreign_key_check"), "");

  // Nothing seeded into an existing database; everything old is there.
  Result<std::vector<Profile>> profiles = db->ListProfiles();
  ASSERT_TRUE(profiles);
  ASSERT_EQ(profiles->size(), 1u);
  EXPECT_EQ((*profiles)[0].name, "legacy");
  Result<std::vector<CalibrationRun>> runs = db->ListRuns("legacy");
  ASSERT_TRUE(runs);
  ASSERT_EQ(runs->size(), 1u);
  EXPECT_EQ((*runs)[0].uid, "run-0001");
  EXPECT_EQ((*runs)[0].notes, "block a");
  Result<std::vector<Measurement>> ms = db->ListMeasurements(1);
  ASSERT_TRUE(ms);
  ASSERT_EQ(ms->size(), 2u);
  EXPECT_EQ((*ms)[0].quality, "curl");
  EXPECT_NEAR((*ms)[0].z->mm(), 1.5, 1e-12);
  EXPECT_FALSE((*ms)[1].z);

  // Each generation of curves became one fit; the active one stayed active.
  Result<std::vector<FitRecord>> fits = db->ListFits("legacy");
  ASSERT_TRUE(fits);
  ASSERT_EQ(fits->size(), 2u);
  EXPECT_EQ((*fits)[0].origin, FitOrigin::kDefault);
  EXPECT_FALSE((*fits)[0].active);
  EXPECT_EQ((*fits)[1].origin, FitOrigin::kFit);
  EXPECT_TRUE((*fits)[1].active);
  EXPECT_EQ((*fits)[1].model, FlowModelKind::kPiecewiseLog);
  ASSERT_EQ((*fits)[1].curves.size(), 2u);
  EXPECT_EQ((*fits)[1].curves[0].curve.knots().size(), 3u);

  // The planner gets the answers the old tables gave.
  Result<std::unique_ptr<StoredFlowModel>> model = LoadFlowModel(*db, "legacy");
  ASSERT_TRUE(model) << model.error().message();
  EXPECT_NEAR(model->get()->RoadWidth(Length::Mm(0.127), 1.2)->mm(), 0.50, 1e-12);
  EXPECT_NEAR(*model->get()->FlowRate(Length::Mm(0.254), Length::Mm(1.0)), 5.0, 1e-12);
  EXPECT_FALSE(model->get()->FlowRate(Length::Mm(0.127), Length::Mm(0.9)));

  // The migrations are in the audit log, and new writes work on the migrated file.
  Result<std::vector<AuditEntry>> h = db->History({"", 10});
  ASSERT_TRUE(h);
  ASSERT_EQ(h->size(), 1u);
  EXPECT_EQ((*h)[0].action, "migrate");
  EXPECT_EQ((*h)[0].details, "{\"from\":1,\"to\":4}");
  Measurement m;
  m.thickness = Length::Mm(0.127);
  m.flow_mm3_per_s = 1.0;
  m.width = Length::Mm(0.4);
  EXPECT_TRUE(db->AddMeasurements(1, {m}, "alice"));
  EXPECT_TRUE(db->Activate((*fits)[0].id, "alice"));
}

TEST(Migration, EachStepKeepsTheDataOfTheStepBefore) {
  TempDir dir;
  const std::string path = dir.File("stepwise.sqlite");
  ASSERT_TRUE(CalibrationDb::Open(path, AtVersion(1)));
  FillVersion1(path);
  {
    Result<CalibrationDb> v2 = CalibrationDb::Open(path, AtVersion(2));
    ASSERT_TRUE(v2) << v2.error().message();
    EXPECT_EQ(v2->schema_version(), 2);
  }
  RawDb raw(path);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM flow_fits"), 2);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM flow_curves"), 3);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM curve_knots"), 7);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM activations"), 1);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM sqlite_schema WHERE name = 'audit_log'"), 0);
  ASSERT_TRUE(CalibrationDb::Open(path));
  EXPECT_EQ(raw.Int("PRAGMA user_version"), 4);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM curve_knots"), 7);
  // Opening again migrates nothing more.
  ASSERT_TRUE(CalibrationDb::Open(path));
  EXPECT_EQ(raw.Int("SELECT count(*) FROM audit_log WHERE action = 'migrate'"), 1);
}

TEST(Migration, RefusesADatabaseNewerThanThisProgram) {
  TempDir dir;
  const std::string path = dir.File("future.sqlite");
  ASSERT_TRUE(CalibrationDb::Open(path));
  {
    RawDb raw(path);
    ASSERT_EQ(raw.Exec("PRAGMA user_version = 9"), "");
  }
  Result<CalibrationDb> db = CalibrationDb::Open(path);
  ASSERT_FALSE(db);
  EXPECT_EQ(db.error().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(db.error().message().find("schema version 9"), std::string::npos);
}

}  // namespace
}  // namespace fdm::calibdb
