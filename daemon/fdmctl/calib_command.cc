// fdmctl calib: the calibration database from the command line. Records calibration runs and
// their measurements (and withdraws wrong ones), fits flow curves, activates them, and shows,
// exports and imports them. Commands that only read open the database read only; only init and
// import create one.
#include <pwd.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <memory>

#include <fmt/format.h>

#include "args.h"
#include "calib_build.h"
#include "calib_output.h"
#include "commands.h"
#include "drive_client.h"
#include "fdm/calibdb/calibration_block.h"
#include "fdm/calibdb/database.h"
#include "fdm/calibdb/defaults.h"
#include "fdm/calibdb/exchange.h"
#include "fdm/calibdb/measurement_sheet.h"
#include "fdm/calibdb/residuals.h"
#include "fdm/calibdb/stored_flow_model.h"
#include "fdm/calibdb/thickness_steps.h"
#include "fdm/common/atomic_file.h"
#include "fdm/common/input_file.h"
#include "fdm/common/json_writer.h"
#include "fdm/pipeline/calibdb_profile.h"
#include "fdm/pipeline/calibration_block_program.h"
#include "quantities.h"

namespace fdm::cli {
namespace {

using calibdb::CalibrationDb;

constexpr const char* kDefaultDb = "fdm-calib.sqlite";

const std::vector<FlagSpec> kCommonFlags = {
    {"db", true, "the database", "FILE", kDefaultDb, false, "FDM_CALIB_DB"},
    {"units", true, "unit lengths and flows are printed in: in (default) or mm", "UNIT"},
    {"json", false, "print one JSON document (lengths in mm, keys say so)", ""},
    {"operator", true, "who is recorded for a change (default: the login name)", "NAME"},
};

constexpr const char* kUsage =
    "Usage: fdmctl calib COMMAND [OPTIONS]\n"
    "\n"
    "The calibration database: flow tables per layer thickness, fitted from recorded runs.\n"
    "\n"
    "Commands:\n"
    "  init                 create the database with the P400/T12 defaults (if it is missing)\n"
    "                       or migrate it; import creates one too, every other command\n"
    "                       needs one\n"
    "  profiles             list profiles, machines, materials, nozzles; --add NAME makes one\n"
    "  materials            --add NAME adds a material\n"
    "  new-run              record a calibration run and print its test block plan\n"
    "  plan                 the test block and the flows to command, recording nothing\n"
    "  measure              add a measured road width (or a sheet: --file) to a run\n"
    "  sheet RUN            print a blank measurement sheet for a run's block\n"
    "  program RUN          write a run's block as a machine program (--out FILE)\n"
    "  build RUN            build a run's block on a machine through fdmd (--machine NAME)\n"
    "  withdraw             withdraw a wrong measurement (kept, left out of later fits)\n"
    "  fit                  fit flow curves to a profile's measurements (stored, not active)\n"
    "  activate             make a fit the one its profile uses\n"
    "  flow                 ask the active fit for a flow (--width) or a width (--flow)\n"
    "  plot                 write a fit's curves and points as SVG (or PNG)\n"
    "  show                 a profile, a run (--run) or a fit (--fit)\n"
    "  history              the audit log, newest first\n"
    "  export               write a profile's runs, measurements and fits as JSON or CSV\n"
    "  import FILE          add what an exported (or hand-written) file holds\n"
    "\n"
    "Lengths given on the command line carry their unit (0.005in, 0.127mm); flows too\n"
    "(2.3mm3/s, 0.00014in3/s). Run 'fdmctl calib COMMAND --help' for a command's options.\n";

struct Context {
  Args args;
  LengthUnit unit = LengthUnit::kInch;
  bool json = false;
  std::string db_path;
  std::string actor;
  std::string name;  // "fdmctl calib measure"
};

// Prints a failed command's Status and returns its exit code; a wrong command line (an
// InvalidArgument) points at --help.
int Fail(const Context& ctx, const Status& s) {
  if (s.code() == StatusCode::kInvalidArgument) {
    std::fprintf(stderr, "%s: %s (see %s --help)\n", ctx.name.c_str(), s.message().c_str(),
                 ctx.name.c_str());
  } else {
    std::fprintf(stderr, "%s: %s\n", ctx.name.c_str(), s.message().c_str());
  }
  return ExitCodeFor(s);
}

int Usage(const Context& ctx, const std::string& message) {
  return Fail(ctx, Status::InvalidArgument(message));
}

std::string LoginName() {
  if (const char* u = std::getenv("USER"); u && *u) return u;
  if (const passwd* pw = ::getpwuid(::getuid()); pw && pw->pw_name) return pw->pw_name;
  return "unknown";
}

// Opens the database: read only for the commands that only read, read-write for those that
// change it, and creating only for init and import.
Result<CalibrationDb> OpenDb(const Context& ctx, calibdb::OpenMode mode) {
  calibdb::OpenOptions options;
  options.mode = mode;
  options.actor = ctx.actor;
  Result<CalibrationDb> db = CalibrationDb::Open(ctx.db_path, options);
  if (!db && db.error().code() == StatusCode::kNotFound) {
    return Status::NotFound(db.error().message() +
                            " (create one with 'fdmctl calib init', or name it with --db FILE or "
                            "FDM_CALIB_DB)");
  }
  return db;
}

constexpr calibdb::OpenMode kRead = calibdb::OpenMode::kReadOnly;
constexpr calibdb::OpenMode kWrite = calibdb::OpenMode::kReadWrite;
constexpr calibdb::OpenMode kCreate = calibdb::OpenMode::kCreate;

// "2.3mm3/s", "0.00014in3/s".
Result<double> ParseFlow(std::string_view text) {
  std::string_view s = text;
  double value = 0.0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  std::string_view unit(end, static_cast<size_t>(s.data() + s.size() - end));
  if (ec != std::errc() || !std::isfinite(value)) {
    return Status::InvalidArgument("'" + std::string(text) +
                                   "' is not a flow rate (e.g. 2.3mm3/s or 0.00014in3/s)");
  }
  if (unit == "mm3/s" || unit == "mm^3/s") return value;
  if (unit == "in3/s" || unit == "in^3/s") {
    return value * kMillimetresPerInch * kMillimetresPerInch * kMillimetresPerInch;
  }
  if (unit.empty()) {
    return Status::InvalidArgument("flow rate '" + std::string(text) +
                                   "' has no unit: write it as " + std::string(text) + "mm3/s or " +
                                   std::string(text) + "in3/s");
  }
  return Status::InvalidArgument("flow rate '" + std::string(text) + "': unknown unit '" +
                                 std::string(unit) + "' (use mm3/s or in3/s)");
}

Result<int64_t> ParseId(const Args& args, const std::string& flag) {
  std::optional<std::string> v = args.Get(flag);
  if (!v) return Status::InvalidArgument("--" + flag + " is required");
  int64_t id = 0;
  auto [end, ec] = std::from_chars(v->data(), v->data() + v->size(), id);
  if (v->empty() || ec != std::errc() || end != v->data() + v->size() || id <= 0) {
    return Status::InvalidArgument("--" + flag + ": '" + *v + "' is not a positive whole number");
  }
  return id;
}

Result<std::string> Required(const Args& args, const std::string& flag) {
  std::optional<std::string> v = args.Get(flag);
  if (!v || v->empty()) return Status::InvalidArgument("--" + flag + " is required");
  return *v;
}

void PrintJson(const JsonWriter& w) { std::printf("%s\n", w.str().c_str()); }

// The active model of a profile, or null when it has none (plans then show no flow).
std::unique_ptr<calibdb::StoredFlowModel> ActiveModel(CalibrationDb& db,
                                                      const std::string& profile) {
  Result<std::unique_ptr<calibdb::StoredFlowModel>> m = calibdb::LoadFlowModel(db, profile);
  return m ? std::move(*m) : nullptr;
}

// What a fit's residuals and steps are shown against: the measurements of its runs; the steps
// leave out the flagged ones and those the fit left out.
struct FitEvidence {
  calibdb::ResidualReport residuals;
  std::vector<calibdb::ThicknessStep> steps;
};

Result<FitEvidence> EvidenceOf(CalibrationDb& db, const calibdb::FitRecord& fit) {
  FDM_ASSIGN_OR_RETURN(const std::vector<calibdb::Measurement> ms, db.FitMeasurements(fit.id));
  std::vector<calibdb::FlowCurve> curves;
  for (const calibdb::StoredCurve& c : fit.curves) curves.push_back(c.curve);
  FitEvidence e;
  e.residuals = calibdb::ComputeResiduals(curves, ms);
  std::vector<calibdb::FitPoint> points;
  for (const calibdb::MeasurementResidual& r : e.residuals.rows) {
    // The step is the machine's, not a typo's: flagged points stay out of its means.
    if (r.flagged || std::find(fit.left_out.begin(), fit.left_out.end(), r.measurement_id) !=
                         fit.left_out.end()) {
      continue;
    }
    points.push_back({r.thickness, r.flow_mm3_per_s, r.width});
  }
  e.steps = calibdb::ThicknessSteps(curves, points);
  return e;
}

Status PrintFit(const Context& ctx, CalibrationDb& db, const calibdb::FitRecord& fit) {
  FDM_ASSIGN_OR_RETURN(const FitEvidence e, EvidenceOf(db, fit));
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Key("fit");
    WriteFitJson(w, fit);
    w.Key("residuals");
    WriteResidualsJson(w, e.residuals, fit.left_out);
    w.Key("steps");
    WriteStepsJson(w, e.steps);
    PrintJson(w.EndObject());
  } else {
    std::printf("%s%s%s", FormatFit(fit, ctx.unit).c_str(),
                FormatResiduals(e.residuals, fit.left_out, ctx.unit).c_str(),
                FormatSteps(e.steps, ctx.unit).c_str());
  }
  return Status::Ok();
}

// The roads to build and measure in each band, with the flow to command for each: from the
// profile's active fit where it covers the width, else from the stadium-road default at the
// profile's head speed (derived, not measured). `source` says which.
std::vector<calibdb::PlannedRoad> PlanRoads(const calibdb::CalibrationBlockPlan& plan,
                                            const calibdb::StoredFlowModel* model,
                                            double head_speed_mm_per_s, std::string* source) {
  std::vector<calibdb::PlannedRoad> roads;
  bool all_from_model = model != nullptr, any_from_model = false;
  double base = 0.0;
  for (size_t b = 0; b < plan.bands.size(); ++b) {
    const calibdb::LayerBand& band = plan.bands[b];
    const double top = base + band.layers * band.thickness.mm();
    for (Length w : calibdb::CalibrationRoadWidths()) {
      calibdb::PlannedRoad r{band.thickness, w, 0.0, Length::Mm(0.5 * (base + top)),
                             static_cast<int>(b)};
      Result<double> q = model ? model->FlowRate(band.thickness, w)
                               : Result<double>(Status::NotFound("no active fit"));
      if (q) {
        r.flow_mm3_per_s = *q;
        any_from_model = true;
      } else {
        all_from_model = false;
        const calibdb::ContinuousCoefficients k = calibdb::StadiumCoefficients();
        r.flow_mm3_per_s = (w.mm() - k.c1 * band.thickness.mm()) * band.thickness.mm() *
                           head_speed_mm_per_s / k.k0;
      }
      roads.push_back(r);
    }
    base = top;
  }
  *source = all_from_model   ? "the profile's active fit"
            : any_from_model ? "the active fit where it covers the width, else the stadium-road "
                               "default (derived, not measured)"
                             : "the stadium-road default, derived, not measured: no active fit "
                               "covers these widths";
  return roads;
}

std::string FormatRoads(const std::vector<calibdb::PlannedRoad>& roads, LengthUnit unit,
                        const std::string& source) {
  const std::string u(LengthUnitSymbol(unit));
  std::string out = "roads to build and measure in each band (flows from " + source + "):\n";
  out += fmt::format("  {:<6}{:<16}{:<17}{:<22}{}\n", "band", "thickness (" + u + ")",
                     "road width (" + u + ")", "command flow (" + FlowUnit(unit) + ")",
                     "z middle (" + u + ")");
  for (const calibdb::PlannedRoad& r : roads) {
    out += fmt::format("  {:<6}{:<16}{:<17}{:<22}{}\n", r.band + 1, Len(r.thickness, unit),
                       Len(r.width, unit), Flow(r.flow_mm3_per_s, unit), Len(r.z, unit));
  }
  return out;
}

// The run named by the positional argument or --run.
Result<int64_t> RunArgument(const Args& a) {
  if (!a.positional().empty()) {
    if (a.positional().size() > 1 || a.Has("run")) {
      return Status::InvalidArgument("name one run, as RUN or --run ID");
    }
    const std::string& v = a.positional().front();
    int64_t id = 0;
    auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), id);
    if (v.empty() || ec != std::errc() || end != v.data() + v.size() || id <= 0) {
      return Status::InvalidArgument("run '" + v + "' is not a positive whole number");
    }
    return id;
  }
  return ParseId(a, "run");
}

Status WritePlot(const Context& ctx, CalibrationDb& db, const calibdb::FitRecord& fit,
                 const std::string& out);

// ---- the commands --------------------------------------------------------------------------

Status Init(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kCreate));
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Member("db", ctx.db_path).Member("schema_version", db.schema_version());
    PrintJson(w.EndObject());
  } else {
    std::printf("calibration database %s, schema version %d\n", ctx.db_path.c_str(),
                db.schema_version());
  }
  return Status::Ok();
}

Status AddProfile(Context& ctx, CalibrationDb& db) {
  const Args& a = ctx.args;
  calibdb::ProfileSpec spec = calibdb::DefaultProfileSpec();
  spec.name = *a.Get("add");
  if (auto v = a.Get("machine")) spec.machine = *v;
  if (auto v = a.Get("material")) spec.material = *v;
  if (auto v = a.Get("nozzle")) spec.nozzle = *v;
  for (auto [flag, target] : {std::pair<const char*, double*>{"liquefier", &spec.liquefier_c},
                              {"chamber", &spec.chamber_c}}) {
    FDM_ASSIGN_OR_RETURN(std::string text, Required(a, flag));
    Result<double> t = ParseTemperature(text);
    if (!t) return Status::InvalidArgument("--" + std::string(flag) + ": " + t.error().message());
    *target = *t;
  }
  FDM_ASSIGN_OR_RETURN(std::string style, Required(a, "style"));
  Result<calibdb::BuildStyle> s = calibdb::ParseBuildStyle(style);
  if (!s) return Status::InvalidArgument("--style: " + s.error().message());
  spec.style = *s;
  if (auto v = a.Get("speed")) {
    Result<double> speed = ParseSpeed(*v);
    if (!speed) return Status::InvalidArgument("--speed: " + speed.error().message());
    spec.head_speed_mm_per_s = *speed;
  }
  FDM_ASSIGN_OR_RETURN(calibdb::Profile p, db.AddProfile(spec, ctx.actor));
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Key("profile");
    WriteProfileJson(w, p);
    PrintJson(w.EndObject());
  } else {
    std::printf("profile %s added (no curves yet: run a calibration, fit, activate)\n%s",
                p.name.c_str(), FormatProfile(p, ctx.unit).c_str());
  }
  return Status::Ok();
}

Status Profiles(Context& ctx) {
  const bool adding = ctx.args.Has("add");
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, adding ? kWrite : kRead));
  if (adding) return AddProfile(ctx, db);
  FDM_ASSIGN_OR_RETURN(std::vector<calibdb::Profile> profiles, db.ListProfiles());
  JsonWriter w;
  w.BeginObject().Key("profiles").BeginArray();
  for (const calibdb::Profile& p : profiles) {
    Result<calibdb::FitRecord> active = db.ActiveFit(p.name);
    if (ctx.json) {
      WriteProfileJson(w, p);
      continue;
    }
    std::printf("%s", FormatProfile(p, ctx.unit).c_str());
    if (active) {
      std::printf(
          "  active fit %lld (%s, %s, %zu thicknesses)\n", static_cast<long long>(active->id),
          std::string(calibdb::FlowModelKindName(active->model)).c_str(),
          std::string(calibdb::FitOriginName(active->origin)).c_str(), active->curves.size());
    } else {
      std::printf("  no active fit\n");
    }
  }
  FDM_ASSIGN_OR_RETURN(const std::vector<calibdb::Machine> machines, db.ListMachines());
  FDM_ASSIGN_OR_RETURN(const std::vector<calibdb::Material> materials, db.ListMaterials());
  FDM_ASSIGN_OR_RETURN(const std::vector<calibdb::Nozzle> nozzles, db.ListNozzles());
  if (ctx.json) {
    w.EndArray().Key("machines").BeginArray();
    for (const calibdb::Machine& m : machines) WriteMachineJson(w, m);
    w.EndArray().Key("materials").BeginArray();
    for (const calibdb::Material& m : materials) WriteMaterialJson(w, m);
    w.EndArray().Key("nozzles").BeginArray();
    for (const calibdb::Nozzle& n : nozzles) WriteNozzleJson(w, n);
    PrintJson(w.EndArray().EndObject());
  } else {
    std::printf("%s", FormatReference(machines, materials, nozzles, ctx.unit).c_str());
  }
  return Status::Ok();
}

Status AddMaterial(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(std::string name, Required(ctx.args, "add"));
  const calibdb::Material material{0, name, ctx.args.Get("description").value_or("")};
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kWrite));
  FDM_ASSIGN_OR_RETURN(const int64_t id, db.AddMaterial(material, ctx.actor));
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Member("material_id", id).Member("name", name);
    PrintJson(w.EndObject());
  } else {
    std::printf("material %s added\n", name.c_str());
  }
  return Status::Ok();
}

Status Withdraw(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(const int64_t id, ParseId(ctx.args, "measurement"));
  FDM_ASSIGN_OR_RETURN(const std::string reason, Required(ctx.args, "reason"));
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kWrite));
  FDM_ASSIGN_OR_RETURN(const bool changed, db.WithdrawMeasurement(id, reason, ctx.actor));
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Member("measurement_id", id).Member("changed", changed);
    PrintJson(w.EndObject());
  } else if (changed) {
    std::printf("measurement %lld withdrawn (%s); later fits leave it out\n",
                static_cast<long long>(id), reason.c_str());
  } else {
    std::printf("measurement %lld already is withdrawn; nothing changed\n",
                static_cast<long long>(id));
  }
  return Status::Ok();
}

// --flow default|adjusted, default when absent.
Result<calibdb::FlowSetting> FlowSettingFlag(const Args& a) {
  if (auto f = a.Get("flow")) {
    Result<calibdb::FlowSetting> parsed = calibdb::ParseFlowSetting(*f);
    if (!parsed) return Status::InvalidArgument("--flow: " + parsed.error().message());
    return *parsed;
  }
  return calibdb::FlowSetting::kDefault;
}

Status NewRun(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(std::string profile, Required(ctx.args, "profile"));
  FDM_ASSIGN_OR_RETURN(const calibdb::FlowSetting flow, FlowSettingFlag(ctx.args));
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kWrite));
  FDM_ASSIGN_OR_RETURN(calibdb::CalibrationRun run,
                       db.CreateRun(profile, flow, ctx.actor, ctx.args.Get("notes").value_or("")));
  const calibdb::CalibrationBlockPlan plan = calibdb::MakeCalibrationBlockPlan(run.parameters);
  std::unique_ptr<calibdb::StoredFlowModel> model = ActiveModel(db, run.profile);
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Key("run");
    WriteRunJson(w, run);
    w.Key("plan");
    WritePlanJson(w, plan, model.get());
    PrintJson(w.EndObject());
  } else {
    FDM_ASSIGN_OR_RETURN(const calibdb::Profile p, db.GetProfile(run.profile));
    std::string source;
    const std::vector<calibdb::PlannedRoad> roads =
        PlanRoads(plan, model.get(), p.head_speed_mm_per_s, &source);
    std::printf("%s%s%s", FormatRun(run).c_str(), FormatPlan(plan, model.get(), ctx.unit).c_str(),
                FormatRoads(roads, ctx.unit, source).c_str());
    std::printf(
        "print a sheet with: fdmctl calib sheet %lld > sheet.csv; fill it in, then: fdmctl calib "
        "measure %lld --file sheet.csv\n",
        static_cast<long long>(run.id), static_cast<long long>(run.id));
  }
  return Status::Ok();
}

// measure RUN --file SHEET: every row of a filled-in sheet, all or nothing.
Status MeasureSheet(Context& ctx, int64_t run, const std::string& file) {
  for (const char* flag : {"thickness", "flow", "width", "z", "position", "quality"}) {
    if (ctx.args.Has(flag)) {
      return Status::InvalidArgument("--" + std::string(flag) +
                                     " does not go with --file: the sheet holds every value");
    }
  }
  FDM_ASSIGN_OR_RETURN(InputFile bytes, InputFile::Read(file, kTableInputLimitBytes));
  FDM_ASSIGN_OR_RETURN(const std::vector<calibdb::SheetRow> rows,
                       calibdb::ParseMeasurementSheet(bytes.bytes(), file));
  std::vector<calibdb::Measurement> ms;
  for (const calibdb::SheetRow& r : rows) ms.push_back(r.measurement);
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kWrite));
  Result<std::vector<int64_t>> ids = db.AddMeasurements(
      run, ms, ctx.actor, [&](size_t i) { return fmt::format("{}: line {}", file, rows[i].line); });
  if (!ids) {
    // A value the library refuses is bad data in the file, not a wrong flag.
    if (ids.error().code() == StatusCode::kInvalidArgument) {
      return Status::DataError(ids.error().message() + " (nothing was added)");
    }
    return ids.error();
  }
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Member("run_id", run).Key("measurement_ids").BeginArray();
    for (int64_t id : *ids) w.Int(id);
    PrintJson(w.EndArray().EndObject());
  } else {
    std::printf("%zu measurements added to run %lld from %s (ids %lld to %lld)\n", ids->size(),
                static_cast<long long>(run), file.c_str(), static_cast<long long>(ids->front()),
                static_cast<long long>(ids->back()));
  }
  return Status::Ok();
}

Status Measure(Context& ctx) {
  const Args& a = ctx.args;
  FDM_ASSIGN_OR_RETURN(int64_t run, RunArgument(a));
  if (auto file = a.Get("file")) return MeasureSheet(ctx, run, *file);
  calibdb::Measurement m;
  for (auto [flag, target] :
       {std::pair<const char*, Length*>{"thickness", &m.thickness}, {"width", &m.width}}) {
    FDM_ASSIGN_OR_RETURN(std::string text, Required(a, flag));
    Result<Length> l = ParseLength(text);
    if (!l) return Status::InvalidArgument("--" + std::string(flag) + ": " + l.error().message());
    *target = *l;
  }
  FDM_ASSIGN_OR_RETURN(std::string flow_text, Required(a, "flow"));
  Result<double> flow = ParseFlow(flow_text);
  if (!flow) return Status::InvalidArgument("--flow: " + flow.error().message());
  m.flow_mm3_per_s = *flow;
  if (auto z = a.Get("z")) {
    Result<Length> l = ParseLength(*z);
    if (!l) return Status::InvalidArgument("--z: " + l.error().message());
    m.z = *l;
  }
  m.position = a.Get("position").value_or("");
  m.quality = a.Get("quality").value_or("");
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kWrite));
  FDM_ASSIGN_OR_RETURN(std::vector<int64_t> ids, db.AddMeasurements(run, {m}, ctx.actor));
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Member("measurement_id", ids.front()).Member("run_id", run);
    PrintJson(w.EndObject());
  } else {
    // The database stores the block layer a typed thickness stands for; say which it was.
    const Length layer = [&] {
      Result<Length> l = calibdb::BlockLayerFor(m.thickness);
      return l ? *l : m.thickness;
    }();
    const std::string taken = std::abs(layer.mm() - m.thickness.mm()) > 1e-9
                                  ? " (" + Len(m.thickness, ctx.unit, 2) + ", as typed)"
                                  : "";
    std::printf("measurement %lld added to run %lld: %s layer%s, %s, width %s\n",
                static_cast<long long>(ids.front()), static_cast<long long>(run),
                Len(layer, ctx.unit).c_str(), taken.c_str(),
                Flow(m.flow_mm3_per_s, ctx.unit).c_str(), Len(m.width, ctx.unit).c_str());
  }
  return Status::Ok();
}

Status FitCommand(Context& ctx) {
  const Args& a = ctx.args;
  FDM_ASSIGN_OR_RETURN(std::string profile, Required(a, "profile"));
  calibdb::FitRequest request;
  if (auto m = a.Get("model")) {
    Result<calibdb::FlowModelKind> kind = calibdb::ParseFlowModelKind(*m);
    if (!kind) return Status::InvalidArgument("--model: " + kind.error().message());
    request.model = *kind;
  }
  if (auto s = a.Get("segments")) {
    int n = 0;
    auto [end, ec] = std::from_chars(s->data(), s->data() + s->size(), n);
    if (s->empty() || ec != std::errc() || end != s->data() + s->size() || n < 1 || n > 8) {
      return Status::InvalidArgument("--segments: '" + *s + "' is not a whole number from 1 to 8");
    }
    request.segments = n;
    if (request.model != calibdb::FlowModelKind::kPiecewiseLog) {
      return Status::InvalidArgument(
          "--segments applies to --model piecewise_log only; the continuous model has none");
    }
  }
  request.exclude_flagged = a.Has("exclude-flagged");
  if (auto runs = a.Get("runs")) {
    for (size_t pos = 0; pos <= runs->size();) {
      size_t comma = std::min(runs->find(',', pos), runs->size());
      const std::string item = runs->substr(pos, comma - pos);
      int64_t id = 0;
      auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), id);
      if (item.empty() || ec != std::errc() || end != item.data() + item.size() || id <= 0) {
        return Status::InvalidArgument("--runs: '" + item +
                                       "' is not a run id (write e.g. --runs 1,3)");
      }
      request.run_ids.push_back(id);
      pos = comma + 1;
    }
  }
  request.notes = a.Get("notes").value_or("");
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kWrite));
  FDM_ASSIGN_OR_RETURN(calibdb::FitRecord fit, db.Fit(profile, request, ctx.actor));
  FDM_RETURN_IF_ERROR(PrintFit(ctx, db, fit));
  if (auto plot = a.Get("plot")) FDM_RETURN_IF_ERROR(WritePlot(ctx, db, fit, *plot));
  if (!ctx.json) {
    std::printf(
        "not active yet: the profile keeps its current curves until fdmctl calib activate "
        "--fit %lld\n",
        static_cast<long long>(fit.id));
  }
  return Status::Ok();
}

// What a profile loses by switching from `before` to `after`: thicknesses no longer calibrated
// and valid width ranges that shrink.
std::vector<std::string> ActivationWarnings(const calibdb::FitRecord& before,
                                            const calibdb::FitRecord& after, LengthUnit unit) {
  std::vector<std::string> out;
  for (const calibdb::StoredCurve& b : before.curves) {
    const calibdb::FlowCurve* match = nullptr;
    for (const calibdb::StoredCurve& a : after.curves) {
      if (std::fabs(a.curve.thickness().mm() - b.curve.thickness().mm()) <=
          calibdb::kSameThicknessMm) {
        match = &a.curve;
      }
    }
    if (!match) {
      out.push_back(
          fmt::format("the {} layer is no longer calibrated (fit {} had it, fit {} "
                      "has no curve for it)",
                      Len(b.curve.thickness(), unit), before.id, after.id));
      continue;
    }
    const double tol = 1e-9;
    if (match->min_width().mm() > b.curve.min_width().mm() + tol ||
        match->max_width().mm() < b.curve.max_width().mm() - tol) {
      out.push_back(fmt::format(
          "the valid roads at {} shrink from {} to {} (fit {}) to {} to {} "
          "(fit {})",
          Len(b.curve.thickness(), unit), Len(b.curve.min_width(), unit, 2),
          Len(b.curve.max_width(), unit, 2), before.id, Len(match->min_width(), unit, 2),
          Len(match->max_width(), unit, 2), after.id));
    }
  }
  return out;
}

Status Activate(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(int64_t fit_id, ParseId(ctx.args, "fit"));
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kWrite));
  FDM_ASSIGN_OR_RETURN(calibdb::FitRecord fit, db.GetFit(fit_id));
  Result<calibdb::FitRecord> previous = db.ActiveFit(fit.profile);
  FDM_ASSIGN_OR_RETURN(bool changed, db.Activate(fit_id, ctx.actor));
  if (changed && previous) {
    for (const std::string& w : ActivationWarnings(*previous, fit, ctx.unit)) {
      std::fprintf(stderr, "%s: warning: %s\n", ctx.name.c_str(), w.c_str());
    }
  }
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Member("fit_id", fit_id).Member("profile", fit.profile);
    PrintJson(w.Member("changed", changed).EndObject());
  } else if (changed) {
    std::printf("fit %lld is now the active fit of profile %s\n", static_cast<long long>(fit_id),
                fit.profile.c_str());
  } else {
    std::printf("fit %lld already is the active fit of profile %s; nothing changed\n",
                static_cast<long long>(fit_id), fit.profile.c_str());
  }
  return Status::Ok();
}

Status PrintPlan(const Context& ctx, const calibdb::CalibrationBlockPlan& plan,
                 const calibdb::StoredFlowModel* model,
                 const std::vector<calibdb::PlannedRoad>& roads, const std::string& source) {
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Key("plan");
    WritePlanJson(w, plan, model);
    w.Member("flows_from", source).Key("roads").BeginArray();
    for (const calibdb::PlannedRoad& r : roads) {
      w.BeginObject().Member("band", r.band + 1).Member("thickness_mm", r.thickness.mm());
      w.Member("road_width_mm", r.width.mm()).Member("flow_mm3_per_s", r.flow_mm3_per_s);
      w.Member("z_mm", r.z.mm()).EndObject();
    }
    PrintJson(w.EndArray().EndObject());
  } else {
    std::printf("%s%s", FormatPlan(plan, model, ctx.unit).c_str(),
                FormatRoads(roads, ctx.unit, source).c_str());
  }
  return Status::Ok();
}

// plan --profile P: the block and its roads for a new run, recording nothing.
Status Plan(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(std::string name, Required(ctx.args, "profile"));
  FDM_ASSIGN_OR_RETURN(const calibdb::FlowSetting flow, FlowSettingFlag(ctx.args));
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kRead));
  FDM_ASSIGN_OR_RETURN(const calibdb::Profile profile, db.GetProfile(name));
  const calibdb::ParameterSet set{profile.liquefier_c, profile.chamber_c, profile.style, flow};
  const calibdb::CalibrationBlockPlan plan = calibdb::MakeCalibrationBlockPlan(set);
  std::unique_ptr<calibdb::StoredFlowModel> model = ActiveModel(db, name);
  std::string source;
  const std::vector<calibdb::PlannedRoad> roads =
      PlanRoads(plan, model.get(), profile.head_speed_mm_per_s, &source);
  if (!ctx.json) {
    std::printf("plan for profile %s, parameter set %s (no run recorded)\n", name.c_str(),
                calibdb::FormatParameterSet(set).c_str());
  }
  return PrintPlan(ctx, plan, model.get(), roads, source);
}

// A recorded run's block and the roads to lay in it, with where their flows came from.
struct RunBlock {
  calibdb::CalibrationRun run;
  calibdb::Profile profile;
  calibdb::CalibrationBlockPlan plan;
  std::vector<calibdb::PlannedRoad> roads;
  std::string source;
};

Result<RunBlock> LoadRunBlock(CalibrationDb& db, int64_t id) {
  RunBlock b;
  FDM_ASSIGN_OR_RETURN(b.run, db.GetRun(id));
  FDM_ASSIGN_OR_RETURN(b.profile, db.GetProfile(b.run.profile));
  b.plan = calibdb::MakeCalibrationBlockPlan(b.run.parameters);
  std::unique_ptr<calibdb::StoredFlowModel> model = ActiveModel(db, b.run.profile);
  b.roads = PlanRoads(b.plan, model.get(), b.profile.head_speed_mm_per_s, &b.source);
  return b;
}

// sheet RUN: a blank measurement sheet for the run's block.
Status Sheet(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(const int64_t id, RunArgument(ctx.args));
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kRead));
  FDM_ASSIGN_OR_RETURN(const RunBlock block, LoadRunBlock(db, id));
  const calibdb::CalibrationRun& run = block.run;
  const std::vector<calibdb::PlannedRoad>& roads = block.roads;
  const std::string& source = block.source;
  const std::string text = calibdb::FormatBlankSheet(
      roads, ctx.unit,
      fmt::format("measurement sheet for run {} ({}), profile {}, {}; flows from {}", run.id,
                  run.uid, run.profile, calibdb::FormatParameterSet(run.parameters), source));
  const std::string out = ctx.args.Get("out").value_or("");
  if (out.empty() || out == "-") {
    std::fputs(text.c_str(), stdout);
    return Status::Ok();
  }
  FDM_RETURN_IF_ERROR(WriteFileAtomically(out, text));
  std::fprintf(stderr, "wrote a sheet of %zu roads for run %lld to %s\n", roads.size(),
               static_cast<long long>(id), out.c_str());
  return Status::Ok();
}

// The run's block as a machine program, laid at the run's temperatures: what `program` writes
// and `build` runs.
struct BlockProgram {
  RunBlock block;
  hwlink::ProgramFile program;
};

// The block program of the run the command line names.
Result<BlockProgram> RunBlockProgram(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(const int64_t id, RunArgument(ctx.args));
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kRead));
  BlockProgram b;
  FDM_ASSIGN_OR_RETURN(b.block, LoadRunBlock(db, id));
  FDM_ASSIGN_OR_RETURN(pipeline::CalibratedProfile build,
                       pipeline::LoadCalibratedProfile(db, b.block.run.profile));
  build.profile.liquefier_c = b.block.run.parameters.liquefier_c;
  build.profile.chamber_c = b.block.run.parameters.chamber_c;
  FDM_ASSIGN_OR_RETURN(b.program, pipeline::CalibrationBlockProgram(
                                      b.block.plan, b.block.roads, build.profile,
                                      b.block.profile.head_speed_mm_per_s, b.block.run.uid));
  return b;
}

// "the block of run 3 (90 layers, 270 planned roads, 270/70 C)".
std::string BlockSummary(const RunBlock& block) {
  return fmt::format("the block of run {} ({} layers, {} planned roads, {:.0f}/{:.0f} C)",
                     block.run.id, block.plan.layers.size(), block.roads.size(),
                     block.run.parameters.liquefier_c, block.run.parameters.chamber_c);
}

// program RUN --out FILE: the run's block as a machine program.
Status Program(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(std::string out, Required(ctx.args, "out"));
  FDM_ASSIGN_OR_RETURN(const BlockProgram b, RunBlockProgram(ctx));
  FDM_RETURN_IF_ERROR(hwlink::WriteProgramFile(out, b.program));
  std::fprintf(stderr, "wrote %s to %s; flows from %s\n", BlockSummary(b.block).c_str(),
               out.c_str(), b.block.source.c_str());
  return Status::Ok();
}

// build RUN --machine NAME: the run's block built on a machine through fdmd.
Status Build(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(std::string machine, Required(ctx.args, "machine"));
  FDM_ASSIGN_OR_RETURN(const BlockProgram b, RunBlockProgram(ctx));
  std::fprintf(stderr, "building %s on %s; flows from %s\n", BlockSummary(b.block).c_str(),
               machine.c_str(), b.block.source.c_str());
  return BuildCalibrationBlock(b.program,
                               {b.block.run.id, ctx.db_path, machine, *ctx.args.Get("socket"),
                                !ctx.args.Has("no-wait"), !ctx.args.Has("no-record")});
}

// Whether `program` is an executable file in a directory of $PATH.
std::string FindOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::string dirs = path;
  for (size_t pos = 0; pos <= dirs.size();) {
    const size_t colon = std::min(dirs.find(':', pos), dirs.size());
    const std::string candidate = dirs.substr(pos, colon - pos) + "/" + program;
    if (colon > pos && ::access(candidate.c_str(), X_OK) == 0) return candidate;
    pos = colon + 1;
  }
  return "";
}

// Writes the plot of `fit` to `out`: SVG, written atomically; PNG through rsvg-convert when it is
// installed (FailedPrecondition saying so otherwise).
Status WritePlot(const Context& ctx, CalibrationDb& db, const calibdb::FitRecord& fit,
                 const std::string& out) {
  FDM_ASSIGN_OR_RETURN(const FitEvidence e, EvidenceOf(db, fit));
  const std::string svg = FlowCurvesSvg(fit, e.residuals, ctx.unit);
  const bool png = out.size() >= 4 && out.compare(out.size() - 4, 4, ".png") == 0;
  if (!png) {
    FDM_RETURN_IF_ERROR(WriteFileAtomically(out, svg));
    std::fprintf(stderr, "wrote the curves of fit %lld to %s\n", static_cast<long long>(fit.id),
                 out.c_str());
    return Status::Ok();
  }
  const std::string converter = FindOnPath("rsvg-convert");
  if (converter.empty()) {
    return Status::FailedPrecondition(
        "a PNG needs rsvg-convert, which is not installed; write an SVG (--out curves.svg) or "
        "install librsvg2-bin");
  }
  const std::string tmp_svg = out + ".tmp.svg", tmp_png = out + ".tmp.png";
  FDM_RETURN_IF_ERROR(WriteFileAtomically(tmp_svg, svg));
  const std::vector<std::string> argv = {converter, "-o", tmp_png, tmp_svg};
  std::vector<char*> cargv;
  for (const std::string& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  pid_t pid = 0;
  int status = -1;
  const bool ran =
      ::posix_spawn(&pid, converter.c_str(), nullptr, nullptr, cargv.data(), environ) == 0 &&
      ::waitpid(pid, &status, 0) == pid;
  std::remove(tmp_svg.c_str());
  if (!ran || !WIFEXITED(status) || WEXITSTATUS(status) != 0 ||
      std::rename(tmp_png.c_str(), out.c_str()) != 0) {
    std::remove(tmp_png.c_str());
    return Status::IoError("could not write " + out + " with rsvg-convert");
  }
  std::fprintf(stderr, "wrote the curves of fit %lld to %s\n", static_cast<long long>(fit.id),
               out.c_str());
  return Status::Ok();
}

// plot --profile P [--fit ID] --out FILE.
Status Plot(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(const std::string out, Required(ctx.args, "out"));
  if (ctx.args.Has("fit") == ctx.args.Has("profile")) {
    return Status::InvalidArgument("name --profile (its active fit) or --fit");
  }
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kRead));
  calibdb::FitRecord fit;
  if (ctx.args.Has("fit")) {
    FDM_ASSIGN_OR_RETURN(const int64_t id, ParseId(ctx.args, "fit"));
    FDM_ASSIGN_OR_RETURN(fit, db.GetFit(id));
  } else {
    FDM_ASSIGN_OR_RETURN(fit, db.ActiveFit(*ctx.args.Get("profile")));
  }
  return WritePlot(ctx, db, fit, out);
}

// flow --profile P --thickness T (--width W | --flow F): what the slicer will use.
Status FlowQuery(Context& ctx) {
  const Args& a = ctx.args;
  FDM_ASSIGN_OR_RETURN(const std::string profile, Required(a, "profile"));
  FDM_ASSIGN_OR_RETURN(const std::string t, Required(a, "thickness"));
  Result<Length> h = ParseLength(t);
  if (!h) return Status::InvalidArgument("--thickness: " + h.error().message());
  if (a.Has("width") == a.Has("flow")) {
    return Status::InvalidArgument("give --width (for its flow) or --flow (for its width)");
  }
  std::optional<Length> width;
  std::optional<double> flow;
  if (auto w = a.Get("width")) {
    Result<Length> l = ParseLength(*w);
    if (!l) return Status::InvalidArgument("--width: " + l.error().message());
    width = *l;
  } else {
    Result<double> q = ParseFlow(*a.Get("flow"));
    if (!q) return Status::InvalidArgument("--flow: " + q.error().message());
    flow = *q;
  }
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kRead));
  FDM_ASSIGN_OR_RETURN(const calibdb::FitRecord fit, db.ActiveFit(profile));
  FDM_ASSIGN_OR_RETURN(std::unique_ptr<calibdb::StoredFlowModel> model,
                       calibdb::LoadFlowModel(db, profile));
  FDM_ASSIGN_OR_RETURN(const slicer::WidthRange range, model->RoadWidthRange(*h));
  if (width) {
    FDM_ASSIGN_OR_RETURN(const double q, model->FlowRate(*h, *width));
    flow = q;
  } else {
    FDM_ASSIGN_OR_RETURN(const Length w, model->RoadWidth(*h, *flow));
    width = w;
  }
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Member("profile", profile).Member("fit_id", fit.id);
    w.Member("model", calibdb::FlowModelKindName(fit.model)).Member("layer_thickness_mm", h->mm());
    w.Member("road_width_mm", width->mm()).Member("flow_mm3_per_s", *flow);
    w.Member("min_width_mm", range.min.mm()).Member("max_width_mm", range.max.mm());
    PrintJson(w.EndObject());
    return Status::Ok();
  }
  std::printf("%s road at %s layer: flow %s\n", Len(*width, ctx.unit, 1).c_str(),
              Len(*h, ctx.unit).c_str(), Flow(*flow, ctx.unit).c_str());
  std::printf(
      "  from the %s layer curve of fit %lld (%s, %s, active) of profile %s, valid for "
      "roads %s to %s\n",
      Len(*h, ctx.unit).c_str(), static_cast<long long>(fit.id),
      std::string(calibdb::FlowModelKindName(fit.model)).c_str(),
      std::string(calibdb::FitOriginName(fit.origin)).c_str(), profile.c_str(),
      Len(range.min, ctx.unit, 2).c_str(), Len(range.max, ctx.unit, 2).c_str());
  return Status::Ok();
}

Status ShowRun(Context& ctx, CalibrationDb& db, int64_t id) {
  FDM_ASSIGN_OR_RETURN(calibdb::CalibrationRun run, db.GetRun(id));
  FDM_ASSIGN_OR_RETURN(std::vector<calibdb::Measurement> ms, db.ListMeasurements(id));
  const calibdb::CalibrationBlockPlan plan = calibdb::MakeCalibrationBlockPlan(run.parameters);
  std::unique_ptr<calibdb::StoredFlowModel> model = ActiveModel(db, run.profile);
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Key("run");
    WriteRunJson(w, run);
    w.Key("plan");
    WritePlanJson(w, plan, model.get());
    w.Key("measurements").BeginArray();
    for (const calibdb::Measurement& m : ms) WriteMeasurementJson(w, m);
    PrintJson(w.EndArray().EndObject());
  } else {
    std::printf("%s%s%s", FormatRun(run).c_str(), FormatPlan(plan, model.get(), ctx.unit).c_str(),
                FormatMeasurements(ms, ctx.unit).c_str());
  }
  return Status::Ok();
}

Status ShowFit(Context& ctx, CalibrationDb& db, int64_t id) {
  FDM_ASSIGN_OR_RETURN(calibdb::FitRecord fit, db.GetFit(id));
  return PrintFit(ctx, db, fit);
}

Status ShowProfile(Context& ctx, CalibrationDb& db, const std::string& name) {
  FDM_ASSIGN_OR_RETURN(calibdb::Profile p, db.GetProfile(name));
  FDM_ASSIGN_OR_RETURN(std::vector<calibdb::FitRecord> fits, db.ListFits(name));
  FDM_ASSIGN_OR_RETURN(std::vector<calibdb::CalibrationRun> runs, db.ListRuns(name));
  const calibdb::FitRecord* active = nullptr;
  for (const calibdb::FitRecord& f : fits) {
    if (f.active) active = &f;
  }
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject().Key("profile");
    WriteProfileJson(w, p);
    w.Key("active_fit");
    if (active) {
      WriteFitJson(w, *active);
    } else {
      w.Null();
    }
    w.Key("fits").BeginArray();
    for (const calibdb::FitRecord& f : fits) {
      w.BeginObject().Member("id", f.id).Member("model", calibdb::FlowModelKindName(f.model));
      w.Member("origin", calibdb::FitOriginName(f.origin)).Member("active", f.active);
      w.Member("created_at", f.created_at).EndObject();
    }
    w.EndArray().Key("runs").BeginArray();
    for (const calibdb::CalibrationRun& r : runs) WriteRunJson(w, r);
    PrintJson(w.EndArray().EndObject());
    return Status::Ok();
  }
  std::printf("%s", FormatProfile(p, ctx.unit).c_str());
  if (active) {
    std::printf("\nactive ");
    FDM_RETURN_IF_ERROR(PrintFit(ctx, db, *active));
  } else {
    std::printf("\nno active fit\n");
  }
  std::printf("\nfits:\n  %-5s %-14s %-8s %-21s %-7s %-16s\n", "id", "model", "origin", "stored",
              "points", ("rms resid. (" + std::string(LengthUnitSymbol(ctx.unit)) + ")").c_str());
  for (const calibdb::FitRecord& f : fits) {
    std::printf("  %-5lld %-14s %-8s %-21s %-7lld %-16s%s\n", static_cast<long long>(f.id),
                std::string(calibdb::FlowModelKindName(f.model)).c_str(),
                std::string(calibdb::FitOriginName(f.origin)).c_str(), f.created_at.c_str(),
                static_cast<long long>(f.points),
                f.rms_mm ? Len(Length::Mm(*f.rms_mm), ctx.unit, 1).c_str() : "-",
                f.active ? "  ACTIVE" : "");
  }
  std::printf("runs:\n");
  if (runs.empty()) std::printf("  none\n");
  for (const calibdb::CalibrationRun& r : runs) {
    std::printf("  %-5lld %-28s %s by %s, %lld measurements\n", static_cast<long long>(r.id),
                calibdb::FormatParameterSet(r.parameters).c_str(), r.created_at.c_str(),
                r.operator_name.c_str(), static_cast<long long>(r.measurements));
  }
  return Status::Ok();
}

Status Show(Context& ctx) {
  const Args& a = ctx.args;
  const int chosen = a.Has("profile") + a.Has("run") + a.Has("fit");
  if (chosen != 1) return Status::InvalidArgument("name exactly one of --profile, --run or --fit");
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kRead));
  if (a.Has("run")) {
    Result<int64_t> id = ParseId(a, "run");
    FDM_RETURN_IF_ERROR(id);
    return ShowRun(ctx, db, *id);
  }
  if (a.Has("fit")) {
    Result<int64_t> id = ParseId(a, "fit");
    FDM_RETURN_IF_ERROR(id);
    return ShowFit(ctx, db, *id);
  }
  return ShowProfile(ctx, db, *a.Get("profile"));
}

Status History(Context& ctx) {
  calibdb::HistoryFilter filter;
  filter.profile = ctx.args.Get("profile").value_or("");
  if (auto l = ctx.args.Get("limit")) {
    auto [end, ec] = std::from_chars(l->data(), l->data() + l->size(), filter.limit);
    if (l->empty() || ec != std::errc() || end != l->data() + l->size() || filter.limit < 1) {
      return Status::InvalidArgument("--limit: '" + *l + "' is not a positive whole number");
    }
  }
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kRead));
  FDM_ASSIGN_OR_RETURN(std::vector<calibdb::AuditEntry> entries, db.History(filter));
  JsonWriter w;
  w.BeginObject().Key("history").BeginArray();
  if (!ctx.json) {
    std::printf("%-6s %-20s  %-12s %-17s %s  %s\n", "id", "at", "operator", "action", "entity",
                "details");
  }
  for (const calibdb::AuditEntry& e : entries) {
    if (ctx.json) {
      w.BeginObject().Member("id", e.id).Member("at", e.at).Member("operator", e.operator_name);
      w.Member("action", e.action).Member("entity", e.entity).Key("entity_id");
      if (e.entity_id) {
        w.Int(*e.entity_id);
      } else {
        w.Null();
      }
      w.Member("details", e.details).EndObject();
      continue;
    }
    std::printf("%-6lld %s  %-12s %-17s %s%s  %s\n", static_cast<long long>(e.id), e.at.c_str(),
                e.operator_name.c_str(), e.action.c_str(), e.entity.c_str(),
                e.entity_id ? (" " + std::to_string(*e.entity_id)).c_str() : "",
                FormatAuditDetails(e.details, ctx.unit).c_str());
  }
  if (ctx.json) PrintJson(w.EndArray().EndObject());
  return Status::Ok();
}

Result<calibdb::ExchangeFormat> FormatFor(const Args& a, const std::string& file) {
  if (auto f = a.Get("format")) return calibdb::ParseExchangeFormat(*f);
  if (file.size() >= 4 && file.compare(file.size() - 4, 4, ".csv") == 0) {
    return calibdb::ExchangeFormat::kCsv;
  }
  return calibdb::ExchangeFormat::kJson;
}

Status Export(Context& ctx) {
  FDM_ASSIGN_OR_RETURN(std::string profile, Required(ctx.args, "profile"));
  const std::string out = ctx.args.Get("out").value_or("");
  Result<calibdb::ExchangeFormat> format = FormatFor(ctx.args, out);
  if (!format) return Status::InvalidArgument("--format: " + format.error().message());
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kRead));
  FDM_ASSIGN_OR_RETURN(calibdb::ExchangeDocument doc, db.Export(profile));
  const std::string text = *format == calibdb::ExchangeFormat::kCsv
                               ? calibdb::FormatExchangeCsv(doc)
                               : calibdb::FormatExchangeJson(doc);
  if (out.empty() || out == "-") {
    std::fputs(text.c_str(), stdout);
    return Status::Ok();
  }
  FDM_RETURN_IF_ERROR(WriteFileAtomically(out, text));
  std::fprintf(stderr, "exported profile %s (%zu runs, %zu fits) to %s\n", profile.c_str(),
               doc.runs.size(), doc.fits.size(), out.c_str());
  return Status::Ok();
}

Status Import(Context& ctx) {
  if (ctx.args.positional().size() != 1) return Status::InvalidArgument("name one file to import");
  const std::string file = ctx.args.positional().front();
  FDM_ASSIGN_OR_RETURN(InputFile bytes, InputFile::Read(file, kTableInputLimitBytes));
  Result<calibdb::ExchangeDocument> doc = Status::Internal("unset");
  if (auto f = ctx.args.Get("format")) {
    Result<calibdb::ExchangeFormat> format = calibdb::ParseExchangeFormat(*f);
    if (!format) return Status::InvalidArgument("--format: " + format.error().message());
    doc = *format == calibdb::ExchangeFormat::kCsv
              ? calibdb::ParseExchangeCsv(bytes.bytes(), file)
              : calibdb::ParseExchangeJson(bytes.bytes(), file);
  } else {
    doc = calibdb::ParseExchange(bytes.bytes(), file);
  }
  FDM_RETURN_IF_ERROR(doc);
  FDM_ASSIGN_OR_RETURN(CalibrationDb db, OpenDb(ctx, kCreate));
  Result<calibdb::ImportSummary> sum = db.Import(*doc, ctx.actor);
  if (!sum) return sum.error().WithContext(file);
  if (ctx.json) {
    JsonWriter w;
    w.BeginObject()
        .Member("profile", doc->profile.name)
        .Member("profile_added", sum->profile_added);
    w.Member("runs_added", sum->runs_added).Member("runs_skipped", sum->runs_skipped);
    w.Member("measurements_added", sum->measurements_added);
    w.Member("withdrawals_added", sum->withdrawals_added);
    w.Member("fits_added", sum->fits_added).Member("fits_skipped", sum->fits_skipped);
    PrintJson(w.EndObject());
  } else {
    std::printf(
        "imported %s into %s: profile %s%s, %d runs added (%d already present), %d "
        "measurements, %d withdrawals, %d fits added (%d already present); imported fits are "
        "not active\n",
        file.c_str(), ctx.db_path.c_str(), doc->profile.name.c_str(),
        sum->profile_added ? " (new)" : "", sum->runs_added, sum->runs_skipped,
        sum->measurements_added, sum->withdrawals_added, sum->fits_added, sum->fits_skipped);
  }
  return Status::Ok();
}

struct Subcommand {
  std::function<Status(Context&)> run;
  std::vector<FlagSpec> flags;
  const char* help;
};

const std::map<std::string, Subcommand>& Subcommands() {
  static const std::map<std::string, Subcommand> kCommands = {
      {"init",
       {Init,
        {},
        "Usage: fdmctl calib init [--db FILE]\n\nCreates the database with "
        "the FDM 1600 / P400 ABS / T12 defaults, if it does not exist.\n"}},
      {"profiles",
       {Profiles,
        {{"add", true, "add a profile with this name (needs --liquefier, --chamber, --style)",
          "NAME"},
         {"liquefier", true, "liquefier temperature T_L in C", "TEMP"},
         {"chamber", true, "chamber temperature T_C in C", "TEMP"},
         {"style", true, "build style: contour or raster", "STYLE"},
         {"speed", true, "head speed (default 0.8in/s)", "SPEED"},
         {"machine", true, "machine name (default fdm1600)", "NAME"},
         {"material", true, "material name (default p400-abs)", "NAME"},
         {"nozzle", true, "nozzle name (default t12)", "NAME"}},
        "Usage: fdmctl calib profiles [--add NAME --liquefier T --chamber T --style S]\n\n"
        "Lists the profiles and the fit each uses, or adds one.\n"}},
      {"new-run",
       {NewRun,
        {{"profile", true, "the profile calibrated (required)", "NAME"},
         {"flow", true, "default or adjusted road widths (default: default)", "SETTING"},
         {"notes", true, "free text kept with the run", "TEXT"}},
        "Usage: fdmctl calib new-run --profile NAME [--flow default|adjusted]\n\n"
        "Records a calibration run now and prints the test block to build: 1.0 x 1.0 x 0.72 in,\n"
        "36 x 0.0050, 24 x 0.0075, 18 x 0.0100, 12 x 0.0150 in layers, bottom to top.\n"}},
      {"plan",
       {Plan,
        {{"profile", true, "the profile to calibrate (required)", "NAME"},
         {"flow", true, "default or adjusted road widths (default: default)", "SETTING"}},
        "Usage: fdmctl calib plan --profile NAME [--flow default|adjusted]\n\n"
        "Prints the test block and the roads to build and measure in each band, with the flow\n"
        "to command for each, without recording a run.\n"}},
      {"sheet",
       {Sheet,
        {{"run", true, "the run (or name it as RUN)", "ID"},
         {"out", true, "the file to write (default: standard output)", "FILE"}},
        "Usage: fdmctl calib sheet RUN [--out FILE] [--units in|mm]\n\n"
        "Prints a blank measurement sheet (CSV, units in the header) for the run's block: one\n"
        "row a road, width left to fill in. Read it back with 'fdmctl calib measure RUN "
        "--file'.\n"}},
      {"program",
       {Program,
        {{"run", true, "the run whose block is built (or name it as RUN)", "ID"},
         {"out", true, "the machine program file to write (required)", "FILE"}},
        "Usage: fdmctl calib program RUN --out block.fdmprog\n\n"
        "Writes the run's calibration block as a machine program: home, heat to the run's\n"
        "temperatures and wait, then every layer bottom to top with its band's roads, one\n"
        "straight 1.0 in road per planned width at the plan's flow, 0.25 in apart; then END.\n"
        "Replay it with 'fdm-sim replay --measurements' or send it to the machine.\n"}},
      {"build",
       {Build,
        {{"run", true, "the run whose block is built (or name it as RUN)", "ID"},
         {"machine", true, "the machine fdmd builds it on (required)", "NAME"},
         SocketFlag(),
         {"no-wait", false, "return once the block is queued, without following it", ""},
         {"no-record", false, "do not have fdmd record the machine's road measurements in the run",
          ""}},
        "Usage: fdmctl calib build RUN --machine NAME [--socket PATH] [--no-record]\n\n"
        "Builds the run's calibration block on a machine through fdmd: the program 'calib\n"
        "program' writes, uploaded, run by 'fdmctl drive's program operation and followed to its\n"
        "end. A machine with a road gauge reports every road's width, and fdmd records them in\n"
        "the run (its configured calibration_db must be this database). Otherwise measure the\n"
        "block's roads and record them with 'fdmctl calib measure RUN --file SHEET.csv'\n"
        "('fdmctl calib sheet RUN' writes the blank sheet).\n"}},
      {"measure",
       {Measure,
        {{"run", true, "the run measured (or name it as RUN)", "ID"},
         {"file", true, "a filled-in sheet (CSV, units in the header): every row, all or none",
          "FILE"},
         {"thickness", true, "layer thickness, e.g. 0.005in (required)", "LENGTH"},
         {"flow", true, "commanded flow rate, e.g. 1.3mm3/s (required)", "FLOW"},
         {"width", true, "measured road width, e.g. 0.0142in (required)", "LENGTH"},
         {"z", true, "height on the block where it was measured", "LENGTH"},
         {"position", true, "where on the part, e.g. 'north face'", "TEXT"},
         {"quality", true, "remarks on quality: curl, gaps, delamination", "TEXT"}},
        "Usage: fdmctl calib measure RUN --thickness L --flow Q --width W [OPTIONS]\n"
        "       fdmctl calib measure RUN --file SHEET.csv\n\n"
        "Adds one measured road to a run, or every row of a sheet (all or none).\n"}},
      {"withdraw",
       {Withdraw,
        {{"measurement", true, "the measurement withdrawn (required)", "ID"},
         {"reason", true, "why, kept with the withdrawal (required)", "TEXT"}},
        "Usage: fdmctl calib withdraw --measurement ID --reason TEXT\n\n"
        "Withdraws a measurement: it stays, with who, when and why, and later fits leave it\n"
        "out. Measurements are never changed or deleted.\n"}},
      {"materials",
       {AddMaterial,
        {{"add", true, "the new material's name (required)", "NAME"},
         {"description", true, "what it is, e.g. 'Stratasys P400 ABS'", "TEXT"}},
        "Usage: fdmctl calib materials --add NAME [--description TEXT]\n\n"
        "Adds a material for new profiles; 'fdmctl calib profiles' lists them.\n"}},
      {"fit",
       {FitCommand,
        {{"profile", true, "the profile fitted (required)", "NAME"},
         {"model", true, "continuous (default) or piecewise_log", "MODEL"},
         {"segments", true, "piecewise_log: logarithmic pieces per thickness (default 1)", "N"},
         {"runs", true, "only these runs, e.g. 1,3 (default: all of the profile)", "IDS"},
         {"notes", true, "free text kept with the fit", "TEXT"},
         {"plot", true, "also write the curves and points (SVG, or PNG with rsvg-convert)", "FILE"},
         {"exclude-flagged", false,
          "fit again without the measurements flagged as outliers (modified z-score above 3.5)",
          ""}},
        "Usage: fdmctl calib fit --profile NAME [--model continuous|piecewise_log]\n\n"
        "Fits flow curves to the profile's measurements and stores them, not active. Prints\n"
        "the residuals and the width step between adjacent thicknesses at equal flow.\n"}},
      {"flow",
       {FlowQuery,
        {{"profile", true, "the profile asked (required)", "NAME"},
         {"thickness", true, "layer thickness, e.g. 0.010in (required)", "LENGTH"},
         {"width", true, "road width: print the flow that lays it", "LENGTH"},
         {"flow", true, "flow rate: print the width it lays", "FLOW"}},
        "Usage: fdmctl calib flow --profile NAME --thickness T (--width W | --flow Q)\n\n"
        "Asks the profile's active fit what the slicer will use, with the curve and range.\n"}},
      {"plot",
       {Plot,
        {{"profile", true, "plot the profile's active fit", "NAME"},
         {"fit", true, "plot this fit", "ID"},
         {"out", true, "the file: .svg, or .png when rsvg-convert is installed (required)",
          "FILE"}},
        "Usage: fdmctl calib plot (--profile NAME | --fit ID) --out curves.svg\n\n"
        "Plots road width against flow per thickness: the fitted curves over their valid\n"
        "ranges, the measured points and the flagged outliers.\n"}},
      {"activate",
       {Activate,
        {{"fit", true, "the fit to use from now on (required)", "ID"}},
        "Usage: fdmctl calib activate --fit ID\n\nMakes a fit the one its profile uses; "
        "earlier fits are kept.\n"}},
      {"show",
       {Show,
        {{"profile", true, "show a profile, its active fit, its fits and runs", "NAME"},
         {"run", true, "show a run, its block plan and measurements", "ID"},
         {"fit", true, "show a fit's curves, residuals and steps", "ID"}},
        "Usage: fdmctl calib show --profile NAME | --run ID | --fit ID\n"}},
      {"history",
       {History,
        {{"profile", true, "only changes to this profile", "NAME"},
         {"limit", true, "at most N entries (default 50)", "N"}},
        "Usage: fdmctl calib history [--profile NAME] [--limit N]\n\nThe audit log, newest "
        "first.\n"}},
      {"export",
       {Export,
        {{"profile", true, "the profile exported (required)", "NAME"},
         {"format", true, "json or csv (default: from --out's extension, else json)", "FORMAT"},
         {"out", true, "the file to write (default: standard output)", "FILE"}},
        "Usage: fdmctl calib export --profile NAME [--format json|csv] [--out FILE]\n"}},
      {"import",
       {Import,
        {{"format", true, "json or csv (default: told by the content)", "FORMAT"}},
        "Usage: fdmctl calib import FILE [--format json|csv]\n\nAdds the file's profile, runs, "
        "measurements and fits; what is already present is skipped.\nImported fits are not "
        "activated.\n"}},
  };
  return kCommands;
}

}  // namespace

int RunCalib(const std::vector<std::string>& argv) {
  if (argv.empty()) {
    std::fputs(kUsage, stderr);
    return kExitUsage;
  }
  const std::string& sub = argv.front();
  if (sub == "-h" || sub == "--help" || sub == "help") {
    std::fputs(kUsage, stdout);
    return kExitOk;
  }
  auto it = Subcommands().find(sub);
  if (it == Subcommands().end()) {
    std::fprintf(stderr, "fdmctl calib: unknown command '%s'\n\n%s", sub.c_str(), kUsage);
    return kExitUsage;
  }
  Context ctx;
  ctx.name = "fdmctl calib " + sub;
  std::vector<FlagSpec> flags = kCommonFlags;
  flags.insert(flags.end(), it->second.flags.begin(), it->second.flags.end());
  Result<Args> args = Args::Parse({argv.begin() + 1, argv.end()}, flags);
  if (!args) return Usage(ctx, args.error().message());
  if (args->help()) {
    std::printf("%s\n%s", it->second.help, FormatFlags(flags).c_str());
    return kExitOk;
  }
  ctx.args = std::move(*args);
  if (sub != "import" && sub != "measure" && sub != "sheet" && sub != "program" && sub != "build" &&
      !ctx.args.positional().empty()) {
    return Usage(ctx, "unexpected argument '" + ctx.args.positional().front() + "'");
  }
  if (auto u = ctx.args.Get("units")) {
    Result<LengthUnit> unit = ParseLengthUnit(*u);
    if (!unit) return Usage(ctx, "--units: " + unit.error().message());
    ctx.unit = *unit;
  }
  ctx.json = ctx.args.Has("json");
  ctx.db_path = ctx.args.Get("db").value_or(kDefaultDb);
  ctx.actor = ctx.args.Get("operator").value_or(LoginName());
  if (ctx.actor.empty()) return Usage(ctx, "--operator must not be empty");
  const Status s = it->second.run(ctx);
  return s.ok() ? kExitOk : Fail(ctx, s);
}

}  // namespace fdm::cli
