#include "fdm/calibdb/residuals.h"

#include <gtest/gtest.h>

#include "fdm/calibdb/database.h"
#include "fdm/calibdb/defaults.h"
#include "test_util.h"

namespace fdm::calibdb {
namespace {

constexpr double kV = 20.32;

std::vector<Measurement> Measured(double noise_mm) {
  std::vector<Measurement> ms =
      testing::AsMeasurements(testing::SyntheticPoints(StadiumCoefficients(), kV, 12, noise_mm));
  for (size_t i = 0; i < ms.size(); ++i) ms[i].id = static_cast<int64_t>(i + 1);
  return ms;
}

TEST(Residuals, NoPointOfCleanDataIsFlagged) {
  const ResidualReport r = ComputeResiduals(DefaultCurves(), Measured(0.005));
  ASSERT_EQ(r.rows.size(), 48u);
  EXPECT_TRUE(r.flagged_ids.empty());
  for (const MeasurementResidual& m : r.rows) EXPECT_TRUE(m.fitted);
}

// One width typed ten times too wide among 48 is flagged and named; no other is.
TEST(Residuals, ATenfoldTypoIsFlagged) {
  std::vector<Measurement> ms = Measured(0.005);
  ms[20].width = Length::Mm(ms[20].width.mm() * 10);
  const ResidualReport r = ComputeResiduals(DefaultCurves(), ms);
  ASSERT_EQ(r.flagged_ids, std::vector<int64_t>{21});
  EXPECT_GT(r.rows[20].z, kOutlierZ);
  EXPECT_NEAR(r.bound.mm(), kOutlierZ * r.mad.mm() / 0.6745, 1e-12);
}

// Exact points do not flag gauge resolution: the MAD has a floor.
TEST(Residuals, ExactPointsFlagNothingBelowTheResolutionFloor) {
  std::vector<Measurement> ms = Measured(0.0);
  ms[3].width = Length::Mm(ms[3].width.mm() + 0.004);
  const ResidualReport r = ComputeResiduals(DefaultCurves(), ms);
  EXPECT_TRUE(r.flagged_ids.empty());
  EXPECT_EQ(r.mad.mm(), kMinMadMm);
}

// A database with one run of the default profile.
class ResidualsDb : public ::testing::Test {
 protected:
  void SetUp() override {
    Result<CalibrationDb> db = CalibrationDb::Open(dir_.File("c.sqlite"));
    ASSERT_TRUE(db) << db.error().message();
    db_ = std::make_unique<CalibrationDb>(std::move(*db));
    Result<CalibrationRun> run =
        db_->CreateRun(kDefaultProfileName, FlowSetting::kDefault, "a", "");
    ASSERT_TRUE(run) << run.error().message();
    run_ = run->id;
  }
  testing::TempDir dir_;
  std::unique_ptr<CalibrationDb> db_;
  int64_t run_ = 0;
};

TEST_F(ResidualsDb, FitExcludeFlaggedLeavesTheOutlierOutAndSaysSo) {
  std::vector<Measurement> ms = Measured(0.005);
  for (Measurement& m : ms) m.id = 0;
  ms[20].width = Length::Mm(ms[20].width.mm() * 2.5);
  Result<std::vector<int64_t>> ids = db_->AddMeasurements(run_, ms, "a");
  ASSERT_TRUE(ids) << ids.error().message();
  FitRequest plain;
  Result<FitRecord> with = db_->Fit(kDefaultProfileName, plain, "a");
  ASSERT_TRUE(with);
  EXPECT_TRUE(with->left_out.empty());
  FitRequest robust;
  robust.exclude_flagged = true;
  Result<FitRecord> without = db_->Fit(kDefaultProfileName, robust, "a");
  ASSERT_TRUE(without) << without.error().message();
  ASSERT_EQ(without->left_out, std::vector<int64_t>{(*ids)[20]});
  EXPECT_EQ(without->points, 47);
  EXPECT_LT(*without->rms_mm, *with->rms_mm / 5);
  EXPECT_NE(without->notes.find("left out as outliers"), std::string::npos) << without->notes;
}

TEST_F(ResidualsDb, MeasureRefusesWidthsNoRoadCanHave) {
  const struct {
    Length h, w;
    const char* reason;
  } cases[] = {{Length::In(0.005), Length::In(0.010), "narrower than nozzle 't12''s bore"},
               {Length::In(0.015), Length::In(0.013), "narrower than its layer"},
               {Length::In(0.010), Length::In(0.2), "wider than 3 times nozzle 't12''s widest"}};
  for (const auto& c : cases) {
    Measurement m;
    m.thickness = c.h;
    m.flow_mm3_per_s = 2.0;
    m.width = c.w;
    Result<std::vector<int64_t>> r = db_->AddMeasurements(run_, {m}, "a");
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message().find(c.reason), std::string::npos) << r.error().message();
  }
}

}  // namespace
}  // namespace fdm::calibdb
