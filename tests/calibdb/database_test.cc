#include "fdm/calibdb/database.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fdm/calibdb/defaults.h"
#include "fdm/calibdb/stored_flow_model.h"
#include "fdm/common/atomic_file.h"
#include "test_util.h"

namespace fdm::calibdb {
namespace {

using testing::RawDb;
using testing::TempDir;

const std::string kProfile = kDefaultProfileName;

class DatabaseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    Result<CalibrationDb> db = CalibrationDb::Open(path_, testing::FixedClockOptions());
    ASSERT_TRUE(db) << db.error().message();
    db_ = std::make_unique<CalibrationDb>(std::move(*db));
  }

  // Row counts of every table, to show that a refused change wrote nothing.
  std::string Snapshot() {
    RawDb raw(path_);
    std::string out;
    for (const char* t :
         {"machines", "materials", "nozzles", "profiles", "calibration_runs", "measurements",
          "flow_fits", "flow_curves", "curve_knots", "activations", "audit_log"}) {
      out += std::string(t) + "=" +
             std::to_string(raw.Int(std::string("SELECT count(*) FROM ") + t)) + " ";
    }
    return out;
  }

  int64_t NewRun() {
    Result<CalibrationRun> run = db_->CreateRun(kProfile, FlowSetting::kDefault, "alice", "");
    EXPECT_TRUE(run) << run.error().message();
    return run ? run->id : 0;
  }

  TempDir dir_;
  std::string path_ = dir_.File("calib.sqlite");
  std::unique_ptr<CalibrationDb> db_;
};

TEST_F(DatabaseTest, NewFileIsWalWithForeignKeysAndTheCurrentSchema) {
  EXPECT_EQ(db_->schema_version(), 4);
  RawDb raw(path_);
  EXPECT_EQ(raw.Text("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(raw.Int("PRAGMA user_version"), 4);
  EXPECT_EQ(raw.Int("PRAGMA application_id"), 0x46444d43);
  EXPECT_EQ(raw.Text("PRAGMA integrity_check"), "ok");
}

TEST_F(DatabaseTest, StartsWithTheDefaultsLabelledAsDefaults) {
  Result<std::vector<Profile>> profiles = db_->ListProfiles();
  ASSERT_TRUE(profiles);
  ASSERT_EQ(profiles->size(), 1u);
  EXPECT_EQ((*profiles)[0].name, kProfile);
  EXPECT_EQ((*profiles)[0].machine.name, "fdm1600");
  Result<FitRecord> fit = db_->ActiveFit(kProfile);
  ASSERT_TRUE(fit) << fit.error().message();
  EXPECT_EQ(fit->origin, FitOrigin::kDefault);
  EXPECT_EQ(fit->uid, kDefaultFitUid);
  EXPECT_EQ(fit->curves.size(), 4u);
  EXPECT_FALSE(fit->rms_mm);
  EXPECT_NE(fit->notes.find("not measurements"), std::string::npos);
  EXPECT_EQ(fit->created_at, "2027-01-15T08:00:00Z");  // the injected clock
}

TEST_F(DatabaseTest, RecordsARunWhenItIsCreated) {
  Result<CalibrationRun> run = db_->CreateRun(kProfile, FlowSetting::kAdjusted, "alice", "first");
  ASSERT_TRUE(run) << run.error().message();
  EXPECT_EQ(run->parameters, (ParameterSet{270, 70, BuildStyle::kRaster, FlowSetting::kAdjusted}));
  Result<CalibrationRun> back = db_->GetRun(run->id);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->uid, run->uid);
  EXPECT_EQ(back->operator_name, "alice");
  EXPECT_EQ(back->notes, "first");
  EXPECT_EQ(back->measurements, 0);
  Result<std::vector<AuditEntry>> h = db_->History({kProfile, 1});
  ASSERT_TRUE(h);
  ASSERT_EQ(h->size(), 1u);
  EXPECT_EQ((*h)[0].action, "create-run");
  EXPECT_EQ((*h)[0].operator_name, "alice");
  EXPECT_NE((*h)[0].details.find("270/70-raster-adjusted"), std::string::npos);
}

TEST_F(DatabaseTest, AddsMeasurementsAllOrNone) {
  const int64_t run = NewRun();
  std::vector<Measurement> ms =
      testing::AsMeasurements(testing::SyntheticPoints({1, 0, 0, 0.2}, 20.32, 3, 0.0));
  Result<std::vector<int64_t>> ids = db_->AddMeasurements(run, ms, "bob");
  ASSERT_TRUE(ids) << ids.error().message();
  EXPECT_EQ(ids->size(), 12u);
  Result<std::vector<Measurement>> back = db_->ListMeasurements(run);
  ASSERT_TRUE(back);
  ASSERT_EQ(back->size(), 12u);
  EXPECT_EQ((*back)[0].operator_name, "bob");
  EXPECT_EQ((*back)[0].position, "north face");
  EXPECT_NEAR((*back)[5].width.mm(), ms[5].width.mm(), 1e-15);

  // One bad value in a batch: nothing of the batch is written.
  const std::string before = Snapshot();
  ms[7].width = Length::Mm(-0.2);
  Result<std::vector<int64_t>> bad = db_->AddMeasurements(run, ms, "bob");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.error().message().find("measurement 8 of 12"), std::string::npos)
      << bad.error().message();
  EXPECT_NE(bad.error().message().find("road width"), std::string::npos);
  EXPECT_EQ(Snapshot(), before);
}

TEST_F(DatabaseTest, RefusesInvalidValuesWithClearMessagesAndWritesNothing) {
  const int64_t run = NewRun();
  const std::string before = Snapshot();
  struct Case {
    const char* what;
    Measurement m;
    const char* message;
  };
  auto base = [] {
    Measurement m;
    m.thickness = Length::In(0.005);
    m.flow_mm3_per_s = 1.0;
    m.width = Length::In(0.014);
    return m;
  };
  std::vector<Case> cases;
  Measurement m = base();
  m.thickness = Length::In(0.006);
  cases.push_back({"thickness not in the block", m, "not a layer of the calibration block"});
  m = base();
  m.flow_mm3_per_s = 0.0;
  cases.push_back({"zero flow", m, "flow rate 0 mm3/s is out of range"});
  m = base();
  m.flow_mm3_per_s = std::nan("");
  cases.push_back({"nan flow", m, "flow rate"});
  m = base();
  m.width = Length::Mm(25);
  cases.push_back({"huge width", m, "road width"});
  m = base();
  m.z = Length::In(0.9);
  cases.push_back({"z above the block", m, "not on the calibration block"});
  m = base();
  m.position = std::string("a\x01b");
  cases.push_back({"control character", m, "control character"});
  for (const Case& c : cases) {
    Result<std::vector<int64_t>> r = db_->AddMeasurements(run, {c.m}, "bob");
    ASSERT_FALSE(r) << c.what;
    EXPECT_EQ(r.error().code(), StatusCode::kInvalidArgument) << c.what;
    EXPECT_NE(r.error().message().find(c.message), std::string::npos)
        << c.what << ": " << r.error().message();
  }
  // A temperature above the machine's limit, an unknown machine.
  ProfileSpec hot = DefaultProfileSpec();
  hot.name = "too-hot";
  hot.liquefier_c = 320;
  Result<Profile> p = db_->AddProfile(hot, "alice");
  ASSERT_FALSE(p);
  EXPECT_NE(p.error().message().find("liquefier temperature 320 C is out of range"),
            std::string::npos)
      << p.error().message();
  EXPECT_NE(p.error().message().find("to 300 C"), std::string::npos);
  hot.liquefier_c = 290;
  hot.chamber_c = 80;
  EXPECT_FALSE(db_->AddProfile(hot, "alice"));
  hot.chamber_c = 50;
  hot.head_speed_mm_per_s = 0;
  EXPECT_FALSE(db_->AddProfile(hot, "alice"));
  hot.head_speed_mm_per_s = 20;
  hot.machine = "fdm9000";
  p = db_->AddProfile(hot, "alice");
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().code(), StatusCode::kNotFound);
  hot.machine = "fdm1600";
  hot.name = "bad name!";
  EXPECT_FALSE(db_->AddProfile(hot, "alice"));
  Nozzle nozzle = DefaultNozzle();
  nozzle.name = "t16";
  nozzle.max_layer = Length::In(0.003);
  EXPECT_FALSE(db_->AddNozzle(nozzle, "alice"));
  EXPECT_FALSE(db_->AddMachine(DefaultMachine(), "alice"));  // duplicate name
  EXPECT_EQ(Snapshot(), before);
}

TEST_F(DatabaseTest, UnknownProfilesRunsAndFitsAreNotFound) {
  const std::string before = Snapshot();
  Result<CalibrationRun> run = db_->CreateRun("p401", FlowSetting::kDefault, "alice", "");
  ASSERT_FALSE(run);
  EXPECT_EQ(run.error().code(), StatusCode::kNotFound);
  EXPECT_EQ(run.error().message(), "no profile named 'p401' (known: " + kProfile + ")");
  EXPECT_EQ(db_->Fit("p401", {}, "alice").error().code(), StatusCode::kNotFound);
  EXPECT_EQ(db_->AddMeasurements(99, {Measurement{}}, "bob").error().code(), StatusCode::kNotFound);
  EXPECT_EQ(db_->Activate(99, "alice").error().code(), StatusCode::kNotFound);
  EXPECT_EQ(db_->History({"p401", 5}).error().code(), StatusCode::kNotFound);
  EXPECT_EQ(db_->Export("p401").error().code(), StatusCode::kNotFound);
  EXPECT_EQ(Snapshot(), before);
}

TEST_F(DatabaseTest, FitIsStoredButUsedOnlyOnceActivated) {
  const int64_t run = NewRun();
  const ContinuousCoefficients truth{0.95, 0.3, 0.01, 0.2};
  ASSERT_TRUE(db_->AddMeasurements(
      run, testing::AsMeasurements(testing::SyntheticPoints(truth, 20.32, 5, 0.001)), "bob"));
  Result<FitRecord> fit = db_->Fit(kProfile, {}, "alice");
  ASSERT_TRUE(fit) << fit.error().message();
  EXPECT_EQ(fit->origin, FitOrigin::kFit);
  EXPECT_FALSE(fit->active);
  EXPECT_EQ(fit->points, 20);
  ASSERT_TRUE(fit->rms_mm);
  EXPECT_LT(*fit->rms_mm, 0.002);
  ASSERT_EQ(fit->run_uids.size(), 1u);
  EXPECT_EQ(fit->run_uids[0], db_->GetRun(run)->uid);
  for (const StoredCurve& c : fit->curves) ASSERT_TRUE(c.residual);
  EXPECT_EQ(db_->ActiveFit(kProfile)->uid, kDefaultFitUid);

  Result<bool> changed = db_->Activate(fit->id, "alice");
  ASSERT_TRUE(changed);
  EXPECT_TRUE(*changed);
  EXPECT_EQ(db_->ActiveFit(kProfile)->id, fit->id);
  EXPECT_FALSE(*db_->Activate(fit->id, "alice"));  // already active: nothing written

  // The defaults stay, for history, and can be switched back to.
  Result<std::vector<FitRecord>> fits = db_->ListFits(kProfile);
  ASSERT_TRUE(fits);
  ASSERT_EQ(fits->size(), 2u);
  EXPECT_FALSE((*fits)[0].active);
  EXPECT_TRUE((*fits)[1].active);
  ASSERT_TRUE(db_->Activate((*fits)[0].id, "carol"));
  EXPECT_EQ(db_->ActiveFit(kProfile)->uid, kDefaultFitUid);
  RawDb raw(path_);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM activations"), 3);

  Result<std::vector<AuditEntry>> h = db_->History({kProfile, 3});
  ASSERT_TRUE(h);
  ASSERT_EQ(h->size(), 3u);
  EXPECT_EQ((*h)[0].action, "activate");
  EXPECT_EQ((*h)[0].operator_name, "carol");
  EXPECT_EQ((*h)[1].action, "activate");
  EXPECT_EQ((*h)[2].action, "store-fit");
}

TEST_F(DatabaseTest, FitWithoutMeasurementsOrFromAnotherProfilesRunIsRefused) {
  const std::string before = Snapshot();
  Result<FitRecord> fit = db_->Fit(kProfile, {}, "alice");
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(fit.error().message().find("no measurements"), std::string::npos);
  EXPECT_EQ(Snapshot(), before);
  ProfileSpec other = DefaultProfileSpec();
  other.name = "p400-t12-290-50-raster";
  other.liquefier_c = 290;
  other.chamber_c = 50;
  ASSERT_TRUE(db_->AddProfile(other, "alice"));
  Result<CalibrationRun> run = db_->CreateRun(other.name, FlowSetting::kDefault, "alice", "");
  ASSERT_TRUE(run);
  FitRequest request;
  request.run_ids = {run->id};
  fit = db_->Fit(kProfile, request, "alice");
  ASSERT_FALSE(fit);
  EXPECT_NE(fit.error().message().find("belongs to profile 'p400-t12-290-50-raster'"),
            std::string::npos);
}

TEST_F(DatabaseTest, HistoryIsAppendOnly) {
  RawDb raw(path_);
  EXPECT_NE(raw.Exec("UPDATE audit_log SET operator = 'mallory'").find("append-only"),
            std::string::npos);
  EXPECT_NE(raw.Exec("DELETE FROM audit_log").find("append-only"), std::string::npos);
  EXPECT_NE(raw.Exec("DELETE FROM flow_fits").find("kept"), std::string::npos);
  EXPECT_NE(raw.Exec("UPDATE flow_curves SET max_width_mm = 2").find("kept"), std::string::npos);
  EXPECT_NE(raw.Exec("DELETE FROM activations").find("append-only"), std::string::npos);
}

TEST_F(DatabaseTest, ConstraintsHoldAgainstWritesThatBypassTheLibrary) {
  RawDb raw(path_);
  raw.Exec("PRAGMA foreign_keys = ON");
  EXPECT_NE(raw.Exec("INSERT INTO measurements (run_id, layer_thickness_mm, flow_mm3_per_s, "
                     "road_width_mm, measured_at, operator) VALUES (1, -0.1, 1, 0.3, "
                     "'2026-01-01T00:00:00Z', 'x')"),
            "");
  EXPECT_NE(raw.Exec("INSERT INTO measurements (run_id, layer_thickness_mm, flow_mm3_per_s, "
                     "road_width_mm, measured_at, operator) VALUES (4242, 0.127, 1, 0.3, "
                     "'2026-01-01T00:00:00Z', 'x')")
                .find("FOREIGN KEY"),
            std::string::npos);
  EXPECT_NE(raw.Exec("INSERT INTO profiles (name, machine_id, material_id, nozzle_id, "
                     "liquefier_c, chamber_c, head_speed_mm_per_s, build_style, created_at) "
                     "VALUES ('x', 1, 1, 1, 299, 90, 20, 'raster', '2026-01-01T00:00:00Z')")
                .find("machine's range"),
            std::string::npos);
  EXPECT_NE(raw.Exec("INSERT INTO calibration_runs (uid, profile_id, created_at, operator, "
                     "liquefier_c, chamber_c, build_style, flow_setting) VALUES ('u', 1, "
                     "'2026-01-01T00:00:00Z', 'x', 270, 70, 'spiral', 'default')")
                .find("CHECK"),
            std::string::npos);
}

TEST_F(DatabaseTest, RefusesAFileThatIsNotACalibrationDatabase) {
  const std::string other = dir_.File("other.sqlite");
  { RawDb raw(other); }
  sqlite3* db = nullptr;
  sqlite3_open(other.c_str(), &db);
  sqlite3_exec(db, "CREATE TABLE t (x)", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  Result<CalibrationDb> r = CalibrationDb::Open(other);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), StatusCode::kDataError);
  EXPECT_NE(r.error().message().find("not an fdmd calibration database"), std::string::npos);

  const std::string text = dir_.File("notes.txt");
  ASSERT_TRUE(WriteFileAtomically(text, std::string(4096, 'x')).ok());
  r = CalibrationDb::Open(text);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), StatusCode::kDataError);

  OpenOptions no_create;
  no_create.mode = OpenMode::kReadWrite;
  r = CalibrationDb::Open(dir_.File("missing.sqlite"), no_create);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), StatusCode::kNotFound);
}

TEST_F(DatabaseTest, RefusesMeasurementsBelowThePhysicalFloors) {
  const int64_t run = NewRun();
  const std::string before = Snapshot();
  Measurement m;
  m.thickness = Length::In(0.005);
  m.flow_mm3_per_s = 1.0;
  m.width = Length::Mm(1e-320);  // a denormal: positive, finite, and no road
  Result<std::vector<int64_t>> r = db_->AddMeasurements(run, {m}, "alice");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(r.error().message().find("road width 1e-320 mm is below the physical floor of 0.05 mm"),
            std::string::npos)
      << r.error().message();
  m.width = Length::Mm(0.4);
  m.flow_mm3_per_s = 1e-9;
  r = db_->AddMeasurements(run, {m}, "alice");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("flow rate 1e-09 mm3/s is below the physical floor of "
                                     "0.001 mm3/s"),
            std::string::npos)
      << r.error().message();
  EXPECT_EQ(Snapshot(), before);
  // The schema refuses it too, for writers that bypass the library.
  RawDb raw(path_);
  EXPECT_NE(raw.Exec("INSERT INTO measurements (run_id, layer_thickness_mm, flow_mm3_per_s, "
                     "road_width_mm, measured_at, operator) VALUES (" +
                     std::to_string(run) + ", 0.127, 1, 1e-320, '2026-01-01T00:00:00Z', 'x')")
                .find("physical floor"),
            std::string::npos);
}

TEST_F(DatabaseTest, AWithdrawnMeasurementIsKeptAndLeftOutOfFits) {
  const int64_t run = NewRun();
  const ContinuousCoefficients truth{0.96, 0.2, 0.01, 0.2};
  std::vector<Measurement> ms =
      testing::AsMeasurements(testing::SyntheticPoints(truth, 20.32, 5, 0.0));
  Measurement outlier = ms.back();
  outlier.width = Length::Mm(outlier.width.mm() * 1.8);  // misread caliper
  ms.push_back(outlier);
  Result<std::vector<int64_t>> ids = db_->AddMeasurements(run, ms, "bob");
  ASSERT_TRUE(ids);
  Result<FitRecord> skewed = db_->Fit(kProfile, {}, "alice");
  ASSERT_TRUE(skewed);
  EXPECT_GT(*skewed->rms_mm, 1e-3);

  Result<bool> withdrawn = db_->WithdrawMeasurement(ids->back(), "caliper slipped", "carol");
  ASSERT_TRUE(withdrawn) << withdrawn.error().message();
  EXPECT_TRUE(*withdrawn);
  const std::string before = Snapshot();
  Result<bool> again = db_->WithdrawMeasurement(ids->back(), "twice", "carol");
  ASSERT_TRUE(again);
  EXPECT_FALSE(*again);
  EXPECT_EQ(Snapshot(), before) << "a second withdrawal wrote something";

  Result<std::vector<Measurement>> listed = db_->ListMeasurements(run);
  ASSERT_TRUE(listed);
  ASSERT_EQ(listed->size(), ms.size()) << "the withdrawn measurement is kept";
  ASSERT_TRUE(listed->back().withdrawal);
  EXPECT_EQ(listed->back().withdrawal->reason, "caliper slipped");
  EXPECT_EQ(listed->back().withdrawal->operator_name, "carol");
  EXPECT_EQ(listed->back().withdrawal->at, "2027-01-15T08:00:00Z");
  EXPECT_FALSE(listed->front().withdrawal);

  Result<FitRecord> clean = db_->Fit(kProfile, {}, "alice");
  ASSERT_TRUE(clean);
  EXPECT_EQ(clean->points, static_cast<int64_t>(ms.size()) - 1);
  EXPECT_LT(*clean->rms_mm, 1e-6);
  Result<std::vector<AuditEntry>> h = db_->History({kProfile, 2});
  ASSERT_TRUE(h);
  EXPECT_EQ((*h)[1].action, "withdraw-measurement");
  EXPECT_NE((*h)[1].details.find("caliper slipped"), std::string::npos);

  // Measurements and withdrawals are append-only.
  RawDb raw(path_);
  EXPECT_NE(raw.Exec("UPDATE measurements SET road_width_mm = 0.4").find("withdraw one instead"),
            std::string::npos);
  EXPECT_NE(raw.Exec("DELETE FROM measurements").find("withdraw one instead"), std::string::npos);
  EXPECT_NE(raw.Exec("DELETE FROM measurement_withdrawals").find("append-only"), std::string::npos);
}

TEST_F(DatabaseTest, AWithdrawalNeedsAKnownMeasurementAndAReason) {
  const int64_t run = NewRun();
  Result<std::vector<int64_t>> ids = db_->AddMeasurements(
      run, testing::AsMeasurements(testing::SyntheticPoints({1, 0, 0, 0.2}, 20.32, 3, 0.0)), "bob");
  ASSERT_TRUE(ids);
  const std::string before = Snapshot();
  Result<bool> unknown = db_->WithdrawMeasurement(9999, "typo", "carol");
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code(), StatusCode::kNotFound);
  EXPECT_NE(unknown.error().message().find("no measurement 9999"), std::string::npos);
  Result<bool> no_reason = db_->WithdrawMeasurement(ids->front(), "", "carol");
  ASSERT_FALSE(no_reason);
  EXPECT_EQ(no_reason.error().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Snapshot(), before);
}

TEST_F(DatabaseTest, MaterialsAreAddedAndListedWithTheMachinesAndNozzles) {
  Material petg{0, "petg", "a copolyester"};
  Result<int64_t> id = db_->AddMaterial(petg, "alice");
  ASSERT_TRUE(id) << id.error().message();
  Result<int64_t> twice = db_->AddMaterial(petg, "alice");
  ASSERT_FALSE(twice);
  EXPECT_EQ(twice.error().code(), StatusCode::kInvalidArgument);
  Result<std::vector<Material>> materials = db_->ListMaterials();
  ASSERT_TRUE(materials);
  ASSERT_EQ(materials->size(), 2u);
  EXPECT_EQ((*materials)[0].name, DefaultMaterial().name);
  EXPECT_EQ((*materials)[1].name, "petg");
  EXPECT_EQ((*materials)[1].description, "a copolyester");
  EXPECT_EQ(db_->ListMachines()->front().name, DefaultMachine().name);
  EXPECT_EQ(db_->ListNozzles()->front().name, DefaultNozzle().name);
  Result<std::vector<AuditEntry>> h = db_->History({"", 1});
  ASSERT_TRUE(h);
  EXPECT_EQ((*h)[0].action, "create-material");
  EXPECT_EQ((*h)[0].details, "{\"name\":\"petg\"}");
}

TEST_F(DatabaseTest, AStoredFitOfUnknownOriginIsADataErrorNotAGuess) {
  RawDb raw(path_);
  // Another writer (or a newer program) stored an origin this program does not know.
  ASSERT_EQ(raw.Exec("PRAGMA ignore_check_constraints = ON; INSERT INTO flow_fits (uid, "
                     "profile_id, model, origin, created_at, operator) VALUES ('f-odd', 1, "
                     "'continuous', 'guessed', '2026-01-01T00:00:00Z', 'x')"),
            "");
  const int64_t id = raw.Int("SELECT id FROM flow_fits WHERE uid = 'f-odd'");
  Result<FitRecord> fit = db_->GetFit(id);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().code(), StatusCode::kDataError);
  EXPECT_NE(fit.error().message().find("stored flow_fits.origin: unknown fit origin 'guessed'"),
            std::string::npos)
      << fit.error().message();
}

// 0.19mm and 0.00751in are both the 0.0075in layer: stored as that layer, fitted as one curve,
// and the fit activates and loads as a model the slicer can use.
TEST_F(DatabaseTest, ThicknessesTypedInEitherUnitAreStoredAsTheirBlockLayer) {
  const int64_t run = NewRun();
  const ContinuousCoefficients k = StadiumCoefficients();
  const double v = 20.32;
  std::vector<Measurement> ms;
  const Length typed[] = {Length::Mm(0.19), Length::In(0.0075), Length::In(0.00751)};
  for (int i = 0; i < 6; ++i) {
    for (const Length h : {Length::In(0.005), typed[i % 3]}) {
      Measurement m;
      m.thickness = h;
      m.flow_mm3_per_s = 1.5 + 0.25 * i;
      m.width = Length::Mm(testing::TrueWidth(k, h.mm(), v, m.flow_mm3_per_s));
      ms.push_back(m);
    }
  }
  ASSERT_TRUE(db_->AddMeasurements(run, ms, "alice"));
  Result<std::vector<Measurement>> stored = db_->ListMeasurements(run);
  ASSERT_TRUE(stored);
  for (const Measurement& m : *stored) {
    EXPECT_TRUE(m.thickness.mm() == Length::In(0.005).mm() ||
                m.thickness.mm() == Length::In(0.0075).mm())
        << m.thickness.mm();
  }
  for (FlowModelKind model : {FlowModelKind::kContinuous, FlowModelKind::kPiecewiseLog}) {
    FitRequest request;
    request.model = model;
    Result<FitRecord> fit = db_->Fit(kProfile, request, "alice");
    ASSERT_TRUE(fit) << fit.error().message();
    EXPECT_EQ(fit->curves.size(), 2u);
    ASSERT_TRUE(db_->Activate(fit->id, "alice"));
    Result<std::unique_ptr<StoredFlowModel>> loaded = LoadFlowModel(*db_, kProfile);
    ASSERT_TRUE(loaded) << loaded.error().message();
    EXPECT_TRUE((*loaded)->FlowRate(Length::Mm(0.19), Length::In(0.020)));
  }
}

// Near a layer is that layer; farther is refused with the nearest layer suggested.
TEST_F(DatabaseTest, AThicknessNearNoLayerIsRefusedWithTheNearestSuggested) {
  const int64_t run = NewRun();
  Measurement m;
  m.thickness = Length::Mm(0.13);
  m.flow_mm3_per_s = 1.2;
  m.width = Length::In(0.016);
  ASSERT_TRUE(db_->AddMeasurements(run, {m}, "alice"));
  m.thickness = Length::Mm(0.14);
  const std::string before = Snapshot();
  Result<std::vector<int64_t>> r = db_->AddMeasurements(run, {m}, "alice");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("did you mean 0.1270mm (0.0050in)?"), std::string::npos)
      << r.error().message();
  EXPECT_EQ(Snapshot(), before);
}

// A fit whose curves the slicer could not load (two for one thickness) is not activated.
TEST_F(DatabaseTest, ActivateRefusesAFitTheSlicerCannotLoad) {
  {
    RawDb raw(path_);
    ASSERT_EQ(raw.Exec("INSERT INTO flow_fits (uid, profile_id, model, origin, created_at, "
                       "operator) SELECT 'split', profile_id, model, 'import', created_at, 'x' "
                       "FROM flow_fits WHERE id = 1;"
                       "INSERT INTO flow_curves (fit_id, layer_thickness_mm, min_width_mm, "
                       "max_width_mm, k0, k1_per_mm, c0_mm, c1) SELECT 2, layer_thickness_mm + "
                       "d, min_width_mm, max_width_mm, k0, k1_per_mm, c0_mm, c1 FROM flow_curves, "
                       "(SELECT 0 AS d UNION ALL SELECT 0.0003) WHERE fit_id = 1"),
              "");
  }
  const std::string before = Snapshot();
  Result<bool> r = db_->Activate(2, "alice");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("two curves for"), std::string::npos) << r.error().message();
  EXPECT_EQ(Snapshot(), before);
  Result<FitRecord> active = db_->ActiveFit(kProfile);
  ASSERT_TRUE(active);
  EXPECT_EQ(active->id, 1);
}

}  // namespace
}  // namespace fdm::calibdb
