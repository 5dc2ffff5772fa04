// What fdmd does with a machine's own reports (link protocol 1.2), against the simulator: a plate
// sensor that reports the part taken off opens the plate-clear gate, and one that reports a part
// on the plate holds the next job even after the operator's word; a road gauge's measurements of
// a calibration block built through drive are recorded in the calibration run.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "daemon_fixture.h"
#include "fdm/calibdb/calibration_block.h"
#include "fdm/calibdb/database.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/calibdb/measurement_sheet.h"
#include "fdm/common/input_file.h"
#include "fdm/pipeline/calibdb_profile.h"
#include "fdm/pipeline/calibration_block_program.h"

namespace fdm::fdmd {
namespace {

using namespace daemon_test;

void WithPlateSensor(sim::ServeOptions& o) { o.link.plate_sensor = true; }
void WithRoadGauge(sim::ServeOptions& o) { o.link.road_gauge = true; }

// Waits until `pred` holds for machine 0's state; fails the test otherwise.
bool WaitForMachine(Daemon& d, const std::function<bool(const routes::MachineState&)>& pred,
                    const std::string& what, std::chrono::seconds timeout = 30s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  routes::MachineState last;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto machines = d.Machines();
    if (!machines.empty()) {
      last = machines[0];
      if (pred(last)) return true;
    }
    std::this_thread::sleep_for(20ms);
  }
  ADD_FAILURE() << "the machine never showed " << what << " (activity '" << last.activity
                << "', plate sensor '" << last.plate_sensor << "')";
  return false;
}

TEST_F(DaemonTest, ThePlateSensorReportingThePartTakenOffStartsTheNextJob) {
  config_.queue.require_plate_clear = true;
  SimMachine& sim = AddMachine("m0", WithPlateSensor);
  StartDaemon();
  // Never confirmed by an operator: the sensor's first report of an empty plate confirms it.
  ASSERT_TRUE(WaitForMachine(
      *daemon_, [](const auto& m) { return m.plate_sensor == "clear"; }, "an empty plate"));
  const JobId first = Submit("m0", {8, 8, 2});
  ASSERT_TRUE(WaitFor(first, JobState::kDone)) << Reasons(first);
  ASSERT_TRUE(WaitForMachine(
      *daemon_, [](const auto& m) { return m.plate_sensor == "occupied"; }, "the part on it"));
  const JobId second = Submit("m0", {8, 8, 2});
  ASSERT_TRUE(WaitFor(second, JobState::kReady));
  std::this_thread::sleep_for(1500ms);  // more than the runner's poll interval
  EXPECT_EQ(StateOf(second), JobState::kReady) << "started with the last part on the plate";
  EXPECT_FALSE(ValueOrFail(store_->PlateClear("m0"), "plate"));
  // The simulated operator takes the part off; the machine says so, and the job starts.
  const nlohmann::json cleared = sim.Control({{"op", "plate-clear"}});
  ASSERT_TRUE(cleared.value("ok", false)) << cleared.dump();
  ASSERT_TRUE(WaitFor(second, JobState::kDone)) << Reasons(second);
  const auto log = sim.log.Get();
  const std::vector<Command> program = ProgramOf(second);
  ASSERT_GE(log.size(), program.size());
  const std::vector<std::pair<uint64_t, Command>> tail(log.end() - program.size(), log.end());
  ExpectExecutedOnceInOrder(tail, program, tail.front().first);
}

TEST_F(DaemonTest, APlateSensorReportingAPartHoldsTheNextJobDespiteTheOperator) {
  config_.queue.require_plate_clear = true;
  SimMachine& sim = AddMachine("m0", WithPlateSensor);
  StartDaemon();
  const JobId first = Submit("m0", {8, 8, 2});
  ASSERT_TRUE(WaitFor(first, JobState::kDone)) << Reasons(first);
  ASSERT_TRUE(WaitForMachine(
      *daemon_, [](const auto& m) { return m.plate_sensor == "occupied"; }, "the part on it"));
  const JobId second = Submit("m0", {8, 8, 2});
  ASSERT_TRUE(WaitFor(second, JobState::kReady));
  ASSERT_TRUE(store_->ConfirmPlateClear("m0", "operator").ok());
  daemon_->Wake();
  ASSERT_TRUE(WaitForMachine(
      *daemon_,
      [](const auto& m) { return m.activity == "waiting: the sensor sees a part on the plate"; },
      "the job held for the part on the plate"));
  EXPECT_EQ(StateOf(second), JobState::kReady);
  // The sensor refuses a clear plate while the machine builds, and is believed once it is clear.
  ASSERT_TRUE(sim.Control({{"op", "plate-clear"}}).value("ok", false));
  ASSERT_TRUE(WaitFor(second, JobState::kDone)) << Reasons(second);
}

TEST_F(DaemonTest, WithoutThePolicyTheSensorDoesNotConfirmThePlate) {
  config_.queue.require_plate_clear = true;
  config_.queue.plate_sensor_confirms_clear = false;
  AddMachine("m0", WithPlateSensor);
  StartDaemon();
  ASSERT_TRUE(WaitForMachine(
      *daemon_, [](const auto& m) { return m.plate_sensor == "clear"; }, "an empty plate"));
  const JobId id = Submit("m0", {8, 8, 2});
  ASSERT_TRUE(WaitFor(id, JobState::kReady));
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(StateOf(id), JobState::kReady);
  ASSERT_TRUE(store_->ConfirmPlateClear("m0", "operator").ok());
  daemon_->Wake();
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
}

TEST_F(DaemonTest, ADriveThatLaysMaterialLeavesThePlateToBeConfirmedAgain) {
  config_.queue.require_plate_clear = true;
  AddMachine("m0");
  StartDaemon();
  ASSERT_TRUE(store_->ConfirmPlateClear("m0", "operator").ok());
  WaitForMachine(
      *daemon_, [](const auto& m) { return m.link == "connected"; }, "its link up");
  routes::DriveRequest home;
  home.op = routes::DriveRequest::Op::kHome;
  ValueOrFail(daemon_->Drive("m0", home), "home");
  routes::DriveRequest up;  // the first layer's height
  up.op = routes::DriveRequest::Op::kJog;
  up.dz_mm = 0.254;
  up.dx_mm = 10;
  ValueOrFail(daemon_->Drive("m0", up), "jog");
  routes::DriveRequest heat;
  heat.op = routes::DriveRequest::Op::kTemperature;
  heat.target_c = 270;
  heat.wait = true;
  ValueOrFail(daemon_->Drive("m0", heat), "heat");
  EXPECT_TRUE(ValueOrFail(store_->PlateClear("m0"), "plate"))
      << "homing, a jog and heating lay nothing";
  routes::DriveRequest road;
  road.op = routes::DriveRequest::Op::kExtrude;
  road.length_mm = 10;
  const routes::DriveResult r = ValueOrFail(daemon_->Drive("m0", road), "extrude");
  EXPECT_FALSE(ValueOrFail(store_->PlateClear("m0"), "plate"));
  ASSERT_TRUE(WaitExecuted(*daemon_, r.end_index));
  const JobId id = Submit("m0", {8, 8, 2});
  ASSERT_TRUE(WaitFor(id, JobState::kReady));
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(StateOf(id), JobState::kReady) << "started on top of the test road";
  ASSERT_TRUE(store_->ConfirmPlateClear("m0", "operator").ok());
  daemon_->Wake();
  ASSERT_TRUE(WaitFor(id, JobState::kDone)) << Reasons(id);
}

class CalibrationDriveTest : public DaemonTest {
 protected:
  // A calibration database with one run of the default profile, configured for fdmd.
  void MakeRun() {
    config_.calibration_db = (dir_ / "calib.sqlite").string();
    calibdb::CalibrationDb db =
        ValueOrFail(calibdb::CalibrationDb::Open(config_.calibration_db), "opening calibdb");
    run_ = ValueOrFail(db.CreateRun(calibdb::kDefaultProfileName, calibdb::FlowSetting::kDefault,
                                    "alice", "gauged block"),
                       "creating the run")
               .id;
  }

  // The run's block as `fdmctl calib program` writes it, three roads a band at the stadium
  // default's flows, in the state directory.
  std::string WriteBlockProgram() {
    pipeline::CalibratedProfile p =
        ValueOrFail(pipeline::DefaultCalibratedProfile(), "the default profile");
    const calibdb::CalibrationBlockPlan plan = calibdb::MakeCalibrationBlockPlan({});
    std::vector<calibdb::PlannedRoad> roads;
    for (size_t b = 0; b < plan.bands.size(); ++b) {
      const double h = plan.bands[b].thickness.mm();
      for (Length w : calibdb::CalibrationRoadWidths()) {
        const calibdb::ContinuousCoefficients k = calibdb::StadiumCoefficients();
        roads.push_back({plan.bands[b].thickness, w,
                         (w.mm() - k.c1 * h) * h * p.flow->HeadSpeedMmPerS() / k.k0,
                         Length::Mm(1.0), static_cast<int>(b)});
      }
    }
    hwlink::ProgramFile program =
        ValueOrFail(pipeline::CalibrationBlockProgram(plan, roads, p.profile,
                                                      p.flow->HeadSpeedMmPerS(), "run-1"),
                    "the block's program");
    roads_ = program.header.totals.roads;
    const std::string path = (dir_ / "block.fdmprog").string();
    const std::vector<uint8_t> bytes =
        ValueOrFail(hwlink::EncodeProgramFile(program), "encoding the program");
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<long>(bytes.size()));
    return path;
  }

  // Starts the daemon and waits for its machine's link.
  void StartConnected() {
    StartDaemon();
    WaitForMachine(
        *daemon_, [](const auto& m) { return m.link == "connected"; }, "its link up");
  }

  routes::DriveRequest BlockRun(const std::string& path) {
    routes::DriveRequest run;
    run.op = routes::DriveRequest::Op::kProgram;
    run.program_path = path;
    run.calibration_run = run_;
    return run;
  }

  // Waits for the runner to be done with the block's measurements; its record.
  routes::CalibrationRecording WaitRecorded() {
    routes::CalibrationRecording rec;
    WaitForMachine(
        *daemon_,
        [&rec](const auto& m) {
          if (m.calibration) rec = *m.calibration;
          return m.calibration && m.calibration->state != "building" &&
                 m.calibration->state != "collecting";
        },
        "the block's measurements recorded", 120s);
    return rec;
  }

  int64_t run_ = 0;
  uint64_t roads_ = 0;
};

TEST_F(CalibrationDriveTest, TheRoadGaugesMeasurementsOfTheBlockAreRecordedInTheRun) {
  MakeRun();
  SimMachine& sim = AddMachine("m0", WithRoadGauge);
  StartConnected();
  const std::string path = WriteBlockProgram();
  ASSERT_GT(roads_, 200u);
  const routes::DriveResult r = ValueOrFail(daemon_->Drive("m0", BlockRun(path)), "program");
  EXPECT_NE(r.message.find("calibration run"), std::string::npos) << r.message;
  const routes::CalibrationRecording rec = WaitRecorded();
  ASSERT_EQ(rec.state, "recorded") << rec.message;
  EXPECT_EQ(rec.run, run_);
  EXPECT_EQ(rec.measurements, roads_) << rec.message;
  EXPECT_EQ(rec.last_id - rec.first_id + 1, static_cast<int64_t>(roads_));

  calibdb::CalibrationDb db =
      ValueOrFail(calibdb::CalibrationDb::Open(config_.calibration_db), "opening calibdb");
  const std::vector<calibdb::Measurement> ms = ValueOrFail(db.ListMeasurements(run_), "list");
  ASSERT_EQ(ms.size(), roads_);
  // One for each road the machine laid, in order, with its commanded flow, at a layer of the
  // block, and a width near the commanded one (the material model's answer, not an echo).
  std::vector<hwlink::Road> laid;
  for (const auto& [index, c] : sim.log.Get()) {
    if (const auto* road = std::get_if<hwlink::Road>(&c)) laid.push_back(*road);
  }
  ASSERT_EQ(laid.size(), ms.size());
  size_t differ = 0;
  for (size_t i = 0; i < ms.size(); ++i) {
    ASSERT_TRUE(calibdb::BlockLayerFor(ms[i].thickness).has_value());
    EXPECT_DOUBLE_EQ(ms[i].flow_mm3_per_s, laid[i].flow_nl_s / 1000.0) << i;
    const double commanded = laid[i].width_um / 1000.0;
    EXPECT_NEAR(ms[i].width.mm(), commanded, 0.3 * commanded) << i;
    if (std::abs(ms[i].width.mm() - commanded) > 0.0015) ++differ;
    ASSERT_TRUE(ms[i].z.has_value());
    EXPECT_EQ(ms[i].operator_name, "machine m0 (its road gauge)");
  }
  EXPECT_GT(differ, 0u) << "every measured width equals the commanded one";
  EXPECT_EQ(ValueOrFail(store_->IntegrityCheck(), "integrity"), "ok");
}

TEST_F(CalibrationDriveTest, EveryMeasurementArrivesOnceOverANoisyLine) {
  MakeRun();
  SimMachine& sim = AddMachine("m0", [](sim::ServeOptions& o) {
    o.link.road_gauge = true;
    o.link.noise.bit_error_rate = 2e-5;
    o.link.noise.drop_rate = 2e-3;
  });
  StartConnected();
  const std::string path = WriteBlockProgram();
  ValueOrFail(daemon_->Drive("m0", BlockRun(path)), "program");
  const routes::CalibrationRecording rec = WaitRecorded();
  ASSERT_EQ(rec.state, "recorded") << rec.message;
  EXPECT_EQ(rec.measurements, roads_) << rec.message;
  calibdb::CalibrationDb db =
      ValueOrFail(calibdb::CalibrationDb::Open(config_.calibration_db), "opening calibdb");
  const std::vector<calibdb::Measurement> ms = ValueOrFail(db.ListMeasurements(run_), "list");
  ASSERT_EQ(ms.size(), roads_);
  // In the order the roads were laid: each road's own report, none twice.
  size_t k = 0;
  for (const auto& [index, c] : sim.log.Get()) {
    if (const auto* road = std::get_if<hwlink::Road>(&c)) {
      ASSERT_LT(k, ms.size());
      EXPECT_DOUBLE_EQ(ms[k++].flow_mm3_per_s, road->flow_nl_s / 1000.0);
    }
  }
  EXPECT_EQ(k, ms.size());
  const nlohmann::json status = sim.Control({{"op", "status"}});
  EXPECT_GT(status["status"].value("bytes_dropped", 0), 0) << "the line was not noisy";
}

TEST_F(CalibrationDriveTest, MeasurementsTheDatabaseRefusesAreKeptAsASheetToRecordLater) {
  MakeRun();
  AddMachine("m0", WithRoadGauge);
  StartConnected();
  const std::string path = WriteBlockProgram();
  ValueOrFail(daemon_->Drive("m0", BlockRun(path)), "program");
  // The database goes away while the block is built.
  const fs::path moved = dir_ / "calib-moved.sqlite";
  fs::rename(config_.calibration_db, moved);
  const routes::CalibrationRecording rec = WaitRecorded();
  ASSERT_EQ(rec.state, "failed") << rec.message;
  const std::string marker = "they are kept in ";
  const size_t at = rec.message.find(marker);
  ASSERT_NE(at, std::string::npos) << rec.message;
  const std::string sheet =
      rec.message.substr(at + marker.size(), rec.message.find(':', at) - at - marker.size());
  const InputFile text = ValueOrFail(InputFile::Read(sheet, 1 << 20), "reading the sheet");
  const std::vector<calibdb::SheetRow> rows =
      ValueOrFail(calibdb::ParseMeasurementSheet(text.bytes(), sheet), "parsing the sheet");
  EXPECT_EQ(rows.size(), roads_);
  // Once the database is back, the sheet is recorded as the operator's would be.
  fs::rename(moved, config_.calibration_db);
  calibdb::CalibrationDb db =
      ValueOrFail(calibdb::CalibrationDb::Open(config_.calibration_db), "opening calibdb");
  std::vector<calibdb::Measurement> ms;
  for (const calibdb::SheetRow& r : rows) ms.push_back(r.measurement);
  EXPECT_EQ(ValueOrFail(db.AddMeasurements(run_, ms, "operator"), "adding").size(), roads_);
}

TEST_F(CalibrationDriveTest, AMachineWithoutAGaugeRecordsNothingAndSaysSo) {
  MakeRun();
  AddMachine("m0");
  StartConnected();
  const std::string path = WriteBlockProgram();
  ValueOrFail(daemon_->Drive("m0", BlockRun(path)), "program");
  const routes::CalibrationRecording rec = WaitRecorded();
  EXPECT_EQ(rec.state, "none");
  EXPECT_NE(rec.message.find("measure the block by hand"), std::string::npos) << rec.message;
  calibdb::CalibrationDb db =
      ValueOrFail(calibdb::CalibrationDb::Open(config_.calibration_db), "opening calibdb");
  EXPECT_TRUE(ValueOrFail(db.ListMeasurements(run_), "list").empty());
}

TEST_F(CalibrationDriveTest, AnUnknownRunOrNoDatabaseIsRefusedBeforeAnythingIsBuilt) {
  SimMachine& sim = AddMachine("m0", WithRoadGauge);
  StartConnected();
  const std::string path = WriteBlockProgram();
  routes::DriveRequest run = BlockRun(path);
  run.calibration_run = 7;
  Result<routes::DriveResult> refused = daemon_->Drive("m0", run);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code(), StatusCode::kFailedPrecondition);
  EXPECT_NE(refused.error().message().find("no calibration_db"), std::string::npos)
      << refused.error().message();
  daemon_.reset();
  MakeRun();
  StartConnected();
  run.calibration_run = run_ + 100;
  refused = daemon_->Drive("m0", run);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code(), StatusCode::kNotFound) << refused.error().message();
  EXPECT_TRUE(sim.log.Get().empty());
}

}  // namespace
}  // namespace fdm::fdmd
