#include "fdm/calibdb/stored_flow_model.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "fdm/calibdb/defaults.h"
#include "test_util.h"

namespace fdm::calibdb {
namespace {

TEST(StoredFlowModel, AnswersThePlannerFromTheActiveFit) {
  testing::TempDir dir;
  Result<CalibrationDb> db = CalibrationDb::Open(dir.File("c.sqlite"));
  ASSERT_TRUE(db);
  Result<std::unique_ptr<StoredFlowModel>> model = LoadFlowModel(*db, kDefaultProfileName);
  ASSERT_TRUE(model) << model.error().message();
  const slicer::FlowModel& m = **model;
  ASSERT_EQ(m.Thicknesses().size(), 4u);
  EXPECT_NEAR(m.Thicknesses()[0].in(), 0.005, 1e-12);
  EXPECT_NEAR(m.HeadSpeedMmPerS(), 20.32, 1e-12);
  Result<slicer::WidthRange> range = m.RoadWidthRange(Length::In(0.0075));
  ASSERT_TRUE(range);
  EXPECT_NEAR(range->min.in(), 0.012, 1e-12);
  EXPECT_NEAR(range->max.in(), 0.040, 1e-12);
  Result<double> q = m.FlowRate(Length::In(0.010), Length::In(0.020));
  ASSERT_TRUE(q);
  EXPECT_NEAR(m.RoadWidth(Length::In(0.010), *q)->in(), 0.020, 1e-12);
  // The thickness a planner computes (0.030 in / 4) matches 0.0075 in.
  EXPECT_TRUE(m.FlowRate(Length::In(0.030 / 4), Length::In(0.02)));
}

TEST(StoredFlowModel, RefusesUncalibratedThicknessesAndOutOfRangeWidths) {
  Result<std::unique_ptr<StoredFlowModel>> model =
      StoredFlowModel::FromCurves("p", DefaultCurves());
  ASSERT_TRUE(model);
  Result<double> q = (*model)->FlowRate(Length::In(0.006), Length::In(0.02));
  ASSERT_FALSE(q);
  EXPECT_EQ(q.error().code(), StatusCode::kNotFound);
  EXPECT_NE(q.error().message().find("no flow curve for layer thickness 0.0060in"),
            std::string::npos);
  EXPECT_NE(q.error().message().find("calibrated: 0.0050in (0.1270mm), 0.0075in"),
            std::string::npos)
      << q.error().message();
  q = (*model)->FlowRate(Length::In(0.005), Length::In(0.045));
  ASSERT_FALSE(q);
  EXPECT_EQ(q.error().code(), StatusCode::kOutOfRange);
  EXPECT_NE(q.error().message().find("0.0120in (0.3048mm) to 0.0400in (1.0160mm)"),
            std::string::npos)
      << q.error().message();
  EXPECT_FALSE((*model)->RoadWidth(Length::In(0.005), 100.0));
  EXPECT_FALSE((*model)->RoadWidthRange(Length::In(0.02)));
}

TEST(StoredFlowModel, RefusesInconsistentCurveSets) {
  EXPECT_FALSE(StoredFlowModel::FromCurves("p", {}));
  std::vector<FlowCurve> twice = DefaultCurves();
  twice.push_back(twice[0]);
  EXPECT_FALSE(StoredFlowModel::FromCurves("p", twice));
  std::vector<FlowCurve> speeds = DefaultCurves();
  speeds.push_back(*FlowCurve::Continuous(Length::In(0.012), 10.0, StadiumCoefficients(),
                                          Length::In(0.015), Length::In(0.03)));
  EXPECT_FALSE(StoredFlowModel::FromCurves("p", speeds));
}

TEST(StoredFlowModel, ConcurrentLookupsAgree) {
  Result<std::unique_ptr<StoredFlowModel>> model =
      StoredFlowModel::FromCurves("p", DefaultCurves());
  ASSERT_TRUE(model);
  const StoredFlowModel& m = **model;
  const double expected = *m.FlowRate(Length::In(0.015), Length::In(0.03));
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 20000; ++i) {
        Result<double> q = m.FlowRate(Length::In(0.015), Length::In(0.03));
        if (!q || *q != expected) ++wrong;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(wrong.load(), 0);
}

}  // namespace
}  // namespace fdm::calibdb
