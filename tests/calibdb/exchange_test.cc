#include "fdm/calibdb/exchange.h"

#include <gtest/gtest.h>

#include "fdm/calibdb/database.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/calibdb/stored_flow_model.h"
#include "test_util.h"

namespace fdm::calibdb {
namespace {

using testing::RawDb;
using testing::TempDir;

const std::string kProfile = kDefaultProfileName;

// A database with the defaults, one run with measurements and an activated fit.
void Populate(CalibrationDb& db) {
  Result<CalibrationRun> run =
      db.CreateRun(kProfile, FlowSetting::kAdjusted, "alice", "a, \"b\"\nc");
  ASSERT_TRUE(run);
  std::vector<Measurement> ms =
      testing::AsMeasurements(testing::SyntheticPoints({0.96, 0.2, 0.01, 0.2}, 20.32, 4, 0.002));
  ms[0].z = Length::In(0.09);
  ms[1].quality = "slight curl, gaps";
  ASSERT_TRUE(db.AddMeasurements(run->id, ms, "bob"));
  Result<FitRecord> fit = db.Fit(kProfile, {}, "alice");
  ASSERT_TRUE(fit);
  ASSERT_TRUE(db.Activate(fit->id, "alice"));
  FitRequest piecewise;
  piecewise.model = FlowModelKind::kPiecewiseLog;
  piecewise.segments = 2;
  ASSERT_TRUE(db.Fit(kProfile, piecewise, "alice"));
}

void ExpectSameDocument(const ExchangeDocument& a, const ExchangeDocument& b, double tol) {
  EXPECT_EQ(a.profile.name, b.profile.name);
  EXPECT_EQ(a.machine.name, b.machine.name);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (size_t i = 0; i < a.runs.size(); ++i) {
    EXPECT_EQ(a.runs[i].run.uid, b.runs[i].run.uid);
    EXPECT_EQ(a.runs[i].run.notes, b.runs[i].run.notes);
    ASSERT_EQ(a.runs[i].measurements.size(), b.runs[i].measurements.size());
    for (size_t k = 0; k < a.runs[i].measurements.size(); ++k) {
      const Measurement &x = a.runs[i].measurements[k], &y = b.runs[i].measurements[k];
      EXPECT_NEAR(x.width.mm(), y.width.mm(), tol);
      EXPECT_NEAR(x.flow_mm3_per_s, y.flow_mm3_per_s, tol);
      EXPECT_EQ(x.z.has_value(), y.z.has_value());
      EXPECT_EQ(x.quality, y.quality);
      EXPECT_EQ(x.measured_at, y.measured_at);
    }
  }
  ASSERT_EQ(a.fits.size(), b.fits.size());
  for (size_t i = 0; i < a.fits.size(); ++i) {
    EXPECT_EQ(a.fits[i].uid, b.fits[i].uid);
    EXPECT_EQ(a.fits[i].model, b.fits[i].model);
    EXPECT_EQ(a.fits[i].origin, b.fits[i].origin);
    EXPECT_EQ(a.fits[i].active, b.fits[i].active);
    EXPECT_EQ(a.fits[i].run_uids, b.fits[i].run_uids);
    ASSERT_EQ(a.fits[i].curves.size(), b.fits[i].curves.size());
    for (size_t k = 0; k < a.fits[i].curves.size(); ++k) {
      const FlowCurve &x = a.fits[i].curves[k].curve, &y = b.fits[i].curves[k].curve;
      for (double f = 0; f <= 1; f += 0.125) {
        const Length w =
            Length::Mm(x.min_width().mm() + f * (x.max_width().mm() - x.min_width().mm()));
        EXPECT_NEAR(*x.FlowRate(w), *y.FlowRate(w), tol * 10);
      }
    }
  }
}

TEST(Exchange, CsvRoundTripsExactly) {
  TempDir dir;
  Result<CalibrationDb> db = CalibrationDb::Open(dir.File("a.sqlite"));
  ASSERT_TRUE(db);
  Populate(*db);
  Result<ExchangeDocument> doc = db->Export(kProfile);
  ASSERT_TRUE(doc) << doc.error().message();
  ASSERT_EQ(doc->fits.size(), 3u);
  const std::string csv = FormatExchangeCsv(*doc);
  Result<ExchangeDocument> back = ParseExchange(csv, "export.csv");
  ASSERT_TRUE(back) << back.error().message();
  ExpectSameDocument(*doc, *back, 0.0);
  EXPECT_EQ(FormatExchangeCsv(*back), csv);
}

TEST(Exchange, JsonRoundTripsToTenDigits) {
  TempDir dir;
  Result<CalibrationDb> db = CalibrationDb::Open(dir.File("a.sqlite"));
  ASSERT_TRUE(db);
  Populate(*db);
  Result<ExchangeDocument> doc = db->Export(kProfile);
  ASSERT_TRUE(doc);
  Result<ExchangeDocument> back = ParseExchange(FormatExchangeJson(*doc), "export.json");
  ASSERT_TRUE(back) << back.error().message();
  ExpectSameDocument(*doc, *back, 1e-9);
}

TEST(Exchange, ImportIntoAFreshDatabaseGivesTheSameModels) {
  TempDir dir;
  Result<CalibrationDb> a = CalibrationDb::Open(dir.File("a.sqlite"));
  ASSERT_TRUE(a);
  Populate(*a);
  Result<ExchangeDocument> doc = a->Export(kProfile);
  ASSERT_TRUE(doc);
  Result<CalibrationDb> b = CalibrationDb::Open(dir.File("b.sqlite"));
  ASSERT_TRUE(b);
  Result<ImportSummary> sum =
      b->Import(*ParseExchange(FormatExchangeCsv(*doc), "export.csv"), "carol");
  ASSERT_TRUE(sum) << sum.error().message();
  EXPECT_FALSE(sum->profile_added);  // the fresh database has the default profile
  EXPECT_EQ(sum->runs_added, 1);
  EXPECT_EQ(sum->measurements_added, 16);
  EXPECT_EQ(sum->fits_added, 2);
  EXPECT_EQ(sum->fits_skipped, 1);  // the defaults, by their fixed uid
  // Imported fits are not active until the operator says so.
  EXPECT_EQ(b->ActiveFit(kProfile)->uid, kDefaultFitUid);
  const std::string active_uid = a->ActiveFit(kProfile)->uid;
  Result<std::vector<FitRecord>> fits = b->ListFits(kProfile);
  ASSERT_TRUE(fits);
  for (const FitRecord& f : *fits) {
    if (f.uid == active_uid) {
      ASSERT_TRUE(b->Activate(f.id, "carol"));
    }
  }
  Result<std::unique_ptr<StoredFlowModel>> ma = LoadFlowModel(*a, kProfile);
  Result<std::unique_ptr<StoredFlowModel>> mb = LoadFlowModel(*b, kProfile);
  ASSERT_TRUE(ma);
  ASSERT_TRUE(mb);
  for (Length h : (*ma)->Thicknesses()) {
    const slicer::WidthRange r = *(*ma)->RoadWidthRange(h);
    EXPECT_EQ(*(*ma)->FlowRate(h, r.min), *(*mb)->FlowRate(h, r.min));
    EXPECT_EQ(*(*ma)->FlowRate(h, r.max), *(*mb)->FlowRate(h, r.max));
  }
  // Importing the same file again changes nothing but the log.
  Result<ImportSummary> again = b->Import(*doc, "carol");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->runs_added, 0);
  EXPECT_EQ(again->runs_skipped, 1);
  EXPECT_EQ(again->fits_added, 0);
  EXPECT_EQ(again->fits_skipped, 3);
}

TEST(Exchange, AConflictingFileIsRefusedAndNothingIsWritten) {
  TempDir dir;
  Result<CalibrationDb> a = CalibrationDb::Open(dir.File("a.sqlite"));
  ASSERT_TRUE(a);
  Populate(*a);
  ExchangeDocument doc = *a->Export(kProfile);
  doc.profile.liquefier_c = 290;  // same name, other setting
  for (ExchangeRun& r : doc.runs) r.run.parameters.liquefier_c = 290;
  const std::string path = dir.File("b.sqlite");
  Result<CalibrationDb> b = CalibrationDb::Open(path);
  ASSERT_TRUE(b);
  RawDb raw(path);
  const int64_t before = raw.Int("SELECT count(*) FROM audit_log");
  Result<ImportSummary> sum = b->Import(doc, "carol");
  ASSERT_FALSE(sum);
  EXPECT_NE(sum.error().message().find("differs from the database's (liquefier temperature)"),
            std::string::npos)
      << sum.error().message();
  EXPECT_EQ(raw.Int("SELECT count(*) FROM audit_log"), before);
  EXPECT_EQ(raw.Int("SELECT count(*) FROM calibration_runs"), 0);
}

TEST(Exchange, EntersAVendorTableAsCsv) {
  const std::string csv =
      "format,fdm-calib,1\n"
      "# a QuickSlice table typed in by hand\n"
      "machine,fdm1600,Stratasys FDM 1600,254,254,254,300,70\n"
      "material,p400-abs,Stratasys P400 ABS\n"
      "nozzle,t12,0.3048,0.1016,0.4064,0.3048,1.016\n"
      "profile,quickslice,fdm1600,p400-abs,t12,270,70,20.32,raster\n"
      "fit,qs-1997,piecewise_log,import,1997-01-01T00:00:00Z,vendor,QuickSlice 5.0,,0,no,\n"
      "curve,qs-1997,0.127,0.3556,0.9,,,,,,,0\n"
      "knot,qs-1997,0.127,0.8,0.3556\n"
      "knot,qs-1997,0.127,1.4,0.55\n"
      "knot,qs-1997,0.127,2.6,0.9\n"
      "curve,qs-1997,0.254,0.40,1.0,,,,,,,0\r\n"
      "knot,qs-1997,0.254,1.9,0.40\r\n"
      "knot,qs-1997,0.254,5.5,1.0\r\n";
  Result<ExchangeDocument> doc = ParseExchange(csv, "vendor.csv");
  ASSERT_TRUE(doc) << doc.error().message();
  ASSERT_EQ(doc->fits.size(), 1u);
  ASSERT_EQ(doc->fits[0].curves.size(), 2u);
  EXPECT_EQ(doc->fits[0].curves[0].curve.knots().size(), 3u);
  TempDir dir;
  Result<CalibrationDb> db = CalibrationDb::Open(dir.File("c.sqlite"));
  ASSERT_TRUE(db);
  Result<ImportSummary> sum = db->Import(*doc, "alice");
  ASSERT_TRUE(sum) << sum.error().message();
  EXPECT_TRUE(sum->profile_added);
  EXPECT_EQ(db->ActiveFit("quickslice").error().code(), StatusCode::kNotFound);
  ASSERT_TRUE(db->Activate(db->ListFits("quickslice")->front().id, "alice"));
  Result<std::unique_ptr<StoredFlowModel>> m = LoadFlowModel(*db, "quickslice");
  ASSERT_TRUE(m);
  EXPECT_NEAR((*m)->RoadWidth(Length::Mm(0.127), 1.4)->mm(), 0.55, 1e-12);
}

struct BadInput {
  const char* text;
  const char* message;
};

TEST(Exchange, MalformedInputNamesTheLineOrMemberAndTheProblem) {
  const std::string head =
      "format,fdm-calib,1\n"
      "machine,fdm1600,Stratasys FDM 1600,254,254,254,300,70\n"
      "material,p400-abs,ABS\n"
      "nozzle,t12,0.3048,0.1016,0.4064,0.3048,1.016\n"
      "profile,p,fdm1600,p400-abs,t12,270,70,20.32,raster\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "the file is empty"},
      {"format,fdm-calib,2\n", "line 1: the first record must be 'format,fdm-calib,1'"},
      {head + "run,r1,2026-01-01T00:00:00Z,al\"ice,270,70,raster,default,\n",
       "line 6: a quote inside an unquoted field"},
      {head + "run,r1,2026-01-01T00:00:00Z,alice,270,70,raster,default\n",
       "line 6: run needs 9 fields, has 8"},
      {head + "measurement,r9,0.127,1,0.3,,,,2026-01-01T00:00:00Z,bob\n",
       "line 6: the measurement names run 'r9', which no earlier run line defines"},
      {head + "run,r1,2026-01-01T00:00:00Z,alice,270,70,raster,default,\n"
              "measurement,r1,0.127,abc,0.3,,,,2026-01-01T00:00:00Z,bob\n",
       "line 7: field 4 ('abc') is not a number"},
      {head + "run,r1,2026-01-01T00:00:00Z,alice,270,70,raster,default,\n"
              "measurement,r1,0.127,1,-0.3,,,,2026-01-01T00:00:00Z,bob\n",
       "line 7: road width"},
      {head + "run,r1,2026-01-01T00:00:00Z,alice,370,70,raster,default,\n",
       "line 6: liquefier temperature 370 C is out of range"},
      {head + "run,r1,yesterday,alice,270,70,raster,default,\n", "line 6: created at"},
      {head + "blob,1\n", "line 6: unknown record kind 'blob'"},
      {head + "run,r1,2026-01-01T00:00:00Z,\"alice,270\n", "a quoted field is not closed"},
      {"format,fdm-calib,1\nmaterial,m,x\n", "the file has no machine line"},
      {head + "fit,f1,continuous,fit,2026-01-01T00:00:00Z,a,,,0,no,\n",
       "line 6: the fit has no curves"},
      {head + "fit,f1,continuous,fit,2026-01-01T00:00:00Z,a,,,0,no,\n"
              "curve,f1,0.127,0.3,0.9,,,,,,,0\n",
       "line 7: a continuous curve needs k0"},
      {head + "fit,f1,piecewise_log,fit,2026-01-01T00:00:00Z,a,,,0,no,\n"
              "curve,f1,0.127,0.3,0.9,,,,,,,0\nknot,f1,0.127,1,0.3\nknot,f1,0.127,2,0.8\n",
       "line 7: the curve for 0.0050in (0.1270mm) layers: the width range"},
      {"{\"format\": \"fdm-calib\", \"version\": 1,",
       "line 1, column 38: syntax error while parsing object key"},
      {"{\"format\": \"fdm-calib\", \"version\": 2}", "version 2 is not supported"},
      {"{\"format\": \"fdm-calib\", \"version\": 1, \"extra\": 1}", "unknown member 'extra'"},
      {"{\"format\": \"fdm-calib\", \"version\": 1, \"machine\": []}",
       "machine: expected object, found array"},
      {"{\"a\": 1, \"a\": 2}", "member 'a' appears twice"},
      {"{\"a\": 01}", "line 1, column 8: syntax error while parsing object"},
      {"{\"a\": " + std::string(64, '[') + std::string(64, ']') + "}",
       "line 1, column 70: nesting deeper than 64 levels"},
      {"{\"a\": \"\xff\"}", "ill-formed UTF-8"},
      {"{\"a\": 56781e830}", "number overflow parsing '56781e830'"},
      {"{\"a\": \"\\ud800\"}", "surrogate U+D800..U+DBFF must be followed by U+DC00..U+DFFF"},
  };
  for (const auto& [text, message] : cases) {
    Result<ExchangeDocument> r = ParseExchange(text, "in.csv");
    ASSERT_FALSE(r) << text;
    EXPECT_EQ(r.error().code(), StatusCode::kDataError) << text;
    EXPECT_NE(r.error().message().find(message), std::string::npos)
        << "wanted '" << message << "' in: " << r.error().message();
    EXPECT_EQ(r.error().message().rfind("in.csv: ", 0), 0u) << r.error().message();
  }
}

TEST(Exchange, JsonMeasurementErrorsNameTheirPath) {
  TempDir dir;
  Result<CalibrationDb> db = CalibrationDb::Open(dir.File("a.sqlite"));
  ASSERT_TRUE(db);
  Populate(*db);
  std::string json = FormatExchangeJson(*db->Export(kProfile));
  const std::string key = "\"road_width_mm\": ";
  // Make the third measurement's width negative.
  size_t pos = 0;
  for (int i = 0; i < 3; ++i) pos = json.find(key, pos) + key.size();
  json.insert(pos, "-");
  Result<ExchangeDocument> r = ParseExchange(json, "e.json");
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message().find("runs[0].measurements[2]: road width"), std::string::npos)
      << r.error().message();
}

TEST(Exchange, AByteOrderMarkIsAccepted) {
  TempDir dir;
  Result<CalibrationDb> a = CalibrationDb::Open(dir.File("a.sqlite"));
  ASSERT_TRUE(a);
  Populate(*a);
  const ExchangeDocument doc = *a->Export(kProfile);
  const std::string bom = "\xEF\xBB\xBF";
  for (const std::string& text : {FormatExchangeCsv(doc), FormatExchangeJson(doc)}) {
    for (auto parse : {ParseExchange, text[0] == '{' ? ParseExchangeJson : ParseExchangeCsv}) {
      Result<ExchangeDocument> r = parse(bom + text, "bom");
      ASSERT_TRUE(r) << r.error().message();
      EXPECT_EQ(r->runs.size(), doc.runs.size());
      EXPECT_EQ(r->fits.size(), doc.fits.size());
    }
  }
}

TEST(Exchange, WithdrawalsTravelThroughExportAndImport) {
  TempDir dir;
  Result<CalibrationDb> a = CalibrationDb::Open(dir.File("a.sqlite"));
  ASSERT_TRUE(a);
  Populate(*a);
  const CalibrationRun run = a->ListRuns(kProfile)->front();
  const std::vector<Measurement> ms = *a->ListMeasurements(run.id);
  ASSERT_TRUE(*a->WithdrawMeasurement(ms[2].id, "smudged, \"re-measure\"", "carol"));
  const ExchangeDocument doc = *a->Export(kProfile);
  ASSERT_TRUE(doc.runs[0].measurements[2].withdrawal);
  for (const std::string& text : {FormatExchangeCsv(doc), FormatExchangeJson(doc)}) {
    Result<ExchangeDocument> parsed = ParseExchange(text, "export");
    ASSERT_TRUE(parsed) << parsed.error().message();
    const std::optional<Withdrawal>& w = parsed->runs[0].measurements[2].withdrawal;
    ASSERT_TRUE(w);
    EXPECT_EQ(w->reason, "smudged, \"re-measure\"");
    EXPECT_EQ(w->operator_name, "carol");
    EXPECT_FALSE(parsed->runs[0].measurements[1].withdrawal);
  }
  // Into a fresh database with the run, and into one that has the run without the withdrawal.
  Result<CalibrationDb> b = CalibrationDb::Open(dir.File("b.sqlite"));
  ASSERT_TRUE(b);
  ExchangeDocument before = doc;
  before.runs[0].measurements[2].withdrawal.reset();
  ASSERT_TRUE(b->Import(before, "dave"));
  Result<ImportSummary> sum = b->Import(*ParseExchange(FormatExchangeCsv(doc), "x"), "dave");
  ASSERT_TRUE(sum) << sum.error().message();
  EXPECT_EQ(sum->runs_skipped, 1);
  EXPECT_EQ(sum->withdrawals_added, 1);
  const CalibrationRun copy = b->ListRuns(kProfile)->front();
  const std::vector<Measurement> copied = *b->ListMeasurements(copy.id);
  ASSERT_TRUE(copied[2].withdrawal);
  EXPECT_EQ(copied[2].withdrawal->at, doc.runs[0].measurements[2].withdrawal->at);
  EXPECT_EQ(b->Import(doc, "dave")->withdrawals_added, 0) << "a second import adds nothing";
}

TEST(Exchange, ValuesBelowThePhysicalFloorInAFileAreDataErrors) {
  const std::string head =
      "format,fdm-calib,1\nmachine,fdm1600,m,254,254,254,300,70\nmaterial,p400-abs,\n"
      "nozzle,t12,0.3048,0.1016,0.4064,0.3048,1.016\n"
      "profile,p,fdm1600,p400-abs,t12,270,70,20.32,raster\n"
      "run,r1,2026-01-01T00:00:00Z,alice,270,70,raster,default,\n";
  for (const auto& [line, message] : std::vector<std::pair<std::string, std::string>>{
           {"measurement,r1,0.127,1,1e-320,,,,2026-01-01T00:00:00Z,bob\n",
            "line 7: road width 1e-320 mm is below the physical floor of 0.05 mm"},
           {"measurement,r1,0.127,1e-9,0.4,,,,2026-01-01T00:00:00Z,bob\n",
            "line 7: flow rate 1e-09 mm3/s is below the physical floor of 0.001 mm3/s"},
           {"measurement,r1,0.127,1,0.4,,,,2026-01-01T00:00:00Z,bob\nwithdrawal,r1,2,"
            "2026-01-02T00:00:00Z,bob,typo\n",
            "line 8: the withdrawal names measurement 2 of run 'r1'"},
           {"measurement,r1,0.127,1,0.4,,,,2026-01-01T00:00:00Z,bob\nwithdrawal,r1,1,"
            "2026-01-02T00:00:00Z,bob,\n",
            "line 7: a withdrawal needs its operator and reason"},
       }) {
    Result<ExchangeDocument> r = ParseExchangeCsv(head + line, "in.csv");
    ASSERT_FALSE(r) << line;
    EXPECT_EQ(r.error().code(), StatusCode::kDataError);
    EXPECT_NE(r.error().message().find(message), std::string::npos)
        << "wanted '" << message << "' in: " << r.error().message();
  }
}

TEST(Exchange, ImportConflictsAreDataErrors) {
  TempDir dir;
  Result<CalibrationDb> a = CalibrationDb::Open(dir.File("a.sqlite"));
  ASSERT_TRUE(a);
  Populate(*a);
  ExchangeDocument doc = *a->Export(kProfile);
  doc.nozzle.tip_diameter = Length::Mm(0.5);
  Result<CalibrationDb> b = CalibrationDb::Open(dir.File("b.sqlite"));
  ASSERT_TRUE(b);
  Result<ImportSummary> sum = b->Import(doc, "carol");
  ASSERT_FALSE(sum);
  EXPECT_EQ(sum.error().code(), StatusCode::kDataError);
  EXPECT_NE(sum.error().message().find("nozzle 't12' in the file differs from the database's "
                                       "(tip diameter)"),
            std::string::npos)
      << sum.error().message();
  doc = *a->Export(kProfile);
  doc.runs[0].measurements[0].width = Length::Mm(40);
  sum = b->Import(doc, "carol");
  ASSERT_FALSE(sum);
  EXPECT_EQ(sum.error().code(), StatusCode::kDataError) << sum.error().message();
}

TEST(Exchange, APresentRunGetsTheMeasurementsTheFileHasBeyondTheStoredOnes) {
  TempDir dir;
  Result<CalibrationDb> a = CalibrationDb::Open(dir.File("a.sqlite"));
  ASSERT_TRUE(a);
  Populate(*a);
  Result<CalibrationDb> b = CalibrationDb::Open(dir.File("b.sqlite"));
  ASSERT_TRUE(b);
  ASSERT_TRUE(b->Import(*a->Export(kProfile), "dave"));
  const CalibrationRun run = a->ListRuns(kProfile)->front();
  Measurement later = a->ListMeasurements(run.id)->front();
  later.id = 0;
  later.measured_at.clear();
  ASSERT_TRUE(a->AddMeasurements(run.id, {later}, "bob"));
  Result<ImportSummary> sum = b->Import(*a->Export(kProfile), "dave");
  ASSERT_TRUE(sum) << sum.error().message();
  EXPECT_EQ(sum->runs_skipped, 1);
  EXPECT_EQ(sum->measurements_added, 1);
  EXPECT_EQ(b->ListRuns(kProfile)->front().measurements, 17);
  // A file whose common measurements disagree with the database's is refused.
  ExchangeDocument changed = *a->Export(kProfile);
  changed.runs[0].measurements[3].width =
      Length::Mm(changed.runs[0].measurements[3].width.mm() + 0.1);
  Result<ImportSummary> refused = b->Import(changed, "dave");
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code(), StatusCode::kDataError);
  EXPECT_NE(refused.error().message().find("measurement 4: the file's measurement differs"),
            std::string::npos)
      << refused.error().message();
}

}  // namespace
}  // namespace fdm::calibdb
