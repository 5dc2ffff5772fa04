// fdm-sim replay and fdm-sim verify: a program file or G-code file run offline through the
// simulated machine; with --stl (always for verify) the deposit is then measured against the
// part. The deposit is not saved: verification runs on the replay's deposit, which takes seconds.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "args.h"
#include "commands.h"
#include "fdm/common/atomic_file.h"
#include "fdm/common/units.h"
#include "fdm/mesh/mesh_loader.h"
#include "fdm/sim/deposit.h"
#include "fdm/sim/pictures.h"
#include "fdm/sim/replay.h"
#include "fdm/sim/verify.h"
#include "model_flags.h"

namespace fdm::sim::tools {
namespace {

using cli::Args;
using cli::FlagSpec;

std::vector<FlagSpec> Flags(bool verify) {
  std::vector<FlagSpec> f = {
      {"stl", true,
       verify ? "the part to measure the deposit against"
              : "also measure the deposit against this part (as verify does)",
       "PART.stl", "", verify},
      {"place-mm", true,
       "where the part's lowest corner sits in the build, mm (default: its volume centroid on "
       "the deposit's in x and y, on the platform)",
       "X,Y,Z"},
      {"c-max", true, "the cusp tolerance the build was sliced for", "LENGTH", "0.00354in"},
      {"l-min", true,
       "the thinnest layer it could use (C_max is reachable where |n_z| <= "
       "C_max / L_min)",
       "LENGTH", "0.005in"},
      {"filament-diameter-mm", true, "filament diameter for G-code's E axis", "MM", "1.75"},
      {"report", true, "write the build report (and the verification) as JSON", "FILE.json"},
      {"measurements", true, "write every road's thickness, widths and flow as CSV", "FILE.csv"},
      {"pictures", true, "write side.svg (cut at --section-y-mm) and top.svg into this folder",
       "DIR"},
      {"section-y-mm", true, "where the side section cuts, mm (default: the deposit's middle)",
       "Y"},
      {"json", false, "print one JSON document instead of text", ""},
      {"quiet", false, "no progress lines on stderr", ""},
  };
  for (FlagSpec& m : ModelFlags()) f.push_back(std::move(m));
  return f;
}

constexpr const char* kReplayHelp =
    "Usage: fdm-sim replay PROGRAM.fdmprog|FILE.gcode [OPTIONS]\n"
    "\n"
    "Runs a machine program (docs/PROGRAM.md) or a G-code file from any slicer through the\n"
    "simulated machine, without a link: motion, heaters, material and deposition exactly as\n"
    "when serving. Prints the build report: simulated time, volumes, layers and road widths\n"
    "per thickness, underruns and faults. With --stl it also verifies the deposit against the\n"
    "part (see fdm-sim verify --help). A fault stops the replay; the report shows what was\n"
    "built until then.\n"
    "Exit code 0 when the program ran to its end, 65 when the input is malformed or the\n"
    "machine faulted on it (a move outside the envelope, a malformed command), 1 for another\n"
    "fault (a heater, the filament), 64 for wrong usage, 66 for an unreadable input, 74 when\n"
    "an output cannot be written.\n"
    "\n";

constexpr const char* kVerifyHelp =
    "Usage: fdm-sim verify --stl PART.stl PROGRAM.fdmprog|FILE.gcode [OPTIONS]\n"
    "\n"
    "Replays the program, then measures the deposit against the part, column by column at the\n"
    "deposit's resolution: the volume against the mesh's (and what lies outside it or was left\n"
    "empty), the largest deviation of the deposited surface from the mesh along its normal,\n"
    "and the cusp height of every stair on sloped surfaces (peak to valley along the normal,\n"
    "docs/SIMULATOR.md), by |n_z|, with the worst where C_max is reachable. The deposit is\n"
    "not saved; verify replays it.\n"
    "Exit codes as for replay.\n"
    "\n";

Result<std::optional<mesh::Vec3>> ParsePlace(const Args& args) {
  std::optional<std::string> text = args.Get("place-mm");
  if (!text) return std::optional<mesh::Vec3>{};
  double v[3];
  int n = 0;
  size_t pos = 0;
  while (n < 3 && pos <= text->size()) {
    const size_t comma = std::min(text->find(',', pos), text->size());
    const std::string part = text->substr(pos, comma - pos);
    char* end = nullptr;
    v[n] = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(v[n]) || std::abs(v[n]) > 1e6) break;
    ++n;
    pos = comma + 1;
  }
  if (n != 3 || pos <= text->size()) {
    return Status::InvalidArgument(
        fmt::format("--place-mm: '{}' is not three numbers X,Y,Z in millimetres", *text));
  }
  return std::optional<mesh::Vec3>{mesh::Vec3{v[0], v[1], v[2]}};
}

Result<double> ParseMm(const Args& args, const std::string& flag) {
  const std::string text = *args.Get(flag);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || std::abs(v) > 1e6) {
    return Status::InvalidArgument(
        fmt::format("--{}: '{}' is not a number of millimetres", flag, text));
  }
  return v;
}

Result<double> ParseLengthFlag(const Args& args, const std::string& flag) {
  Result<Length> l = ParseLength(*args.Get(flag));
  if (!l || !(l->mm() > 0.0)) {
    return Status::InvalidArgument(
        fmt::format("--{}: '{}' is not a positive length with its unit (0.09mm, 0.00354in)", flag,
                    *args.Get(flag)));
  }
  return l->mm();
}

int Fail(std::string_view command, const Status& s) {
  fmt::print(stderr, "{}: {}\n", command, s.message());
  return cli::ExitCodeFor(s);
}

Status Write(const std::string& path, std::string_view contents) {
  return WriteFileAtomically(path, contents);
}

int Run(const std::vector<std::string>& argv, bool verify) {
  const std::string command = verify ? "fdm-sim verify" : "fdm-sim replay";
  const std::vector<FlagSpec> flags = Flags(verify);
  Args args;
  if (std::optional<int> exit =
          cli::ParseOrExit(command, argv, flags, verify ? kVerifyHelp : kReplayHelp, args)) {
    return *exit;
  }
  if (args.positional().size() != 1) {
    fmt::print(stderr, "{}: give exactly one PROGRAM or G-code file (see {} --help)\n", command,
               command);
    return cli::kExitUsage;
  }
  const std::string input = args.positional()[0];
  Result<SimConfig> config = ConfigFromFlags(args);
  if (!config) return Fail(command, config.error());
  GcodeOptions gcode;
  {
    Result<double> d = ParseMm(args, "filament-diameter-mm");
    if (!d) return Fail(command, d.error());
    gcode.filament_diameter_mm = *d;
    if (!(*d >= 0.1 && *d <= 10.0)) {
      return Fail(command, Status::InvalidArgument(fmt::format(
                               "--filament-diameter-mm: {} is outside 0.1 to 10 mm", *d)));
    }
  }
  Result<std::optional<mesh::Vec3>> place = ParsePlace(args);
  if (!place) return Fail(command, place.error());
  Result<double> c_max = ParseLengthFlag(args, "c-max");
  if (!c_max) return Fail(command, c_max.error());
  Result<double> l_min = ParseLengthFlag(args, "l-min");
  if (!l_min) return Fail(command, l_min.error());
  std::optional<double> section_y;
  if (args.Has("section-y-mm")) {
    Result<double> y = ParseMm(args, "section-y-mm");
    if (!y) return Fail(command, y.error());
    section_y = *y;
  }
  // The part first, so a broken STL is reported before a long replay.
  std::optional<mesh::PreparedMesh> part;
  if (std::optional<std::string> stl = args.Get("stl")) {
    Result<mesh::PreparedMesh> m = mesh::LoadMesh(*stl);
    if (!m) return Fail(command, m.error());
    part = std::move(*m);
  }

  Machine machine(config->model);
  const bool quiet = args.Has("quiet");
  auto last = std::chrono::steady_clock::now();
  ProgressFn progress = [&](const ReplayProgress& p) {
    if (quiet) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::seconds(2)) return;
    last = now;
    fmt::print(stderr, "{}: {:.0f} % ({} commands, {:.1f} s simulated)\n", command,
               100.0 * p.fraction, p.commands, machine.now_s());
  };
  Result<ReplayOutcome> outcome = ReplayFile(input, gcode, machine, progress);
  if (!outcome) return Fail(command, outcome.error());
  BuildReport report = machine.Report();
  report.last_executed_index = static_cast<int64_t>(outcome->commands) - 1;
  if (outcome->fault && !report.faults.empty()) {
    report.faults.back().command_index = outcome->fault->command_index;
  }

  std::optional<VerifyResult> verified;
  mesh::Vec3 offset{};
  if (part) {
    const mesh::Box3 box = mesh::Bounds(part->mesh);
    if (*place) {
      offset = **place - box.min;
    } else {
      offset = CentroidOffset(machine.deposit(), part->mesh);
    }
    Result<VerifyResult> v = Verify(machine.deposit(), part->mesh, {offset, *c_max, *l_min});
    if (!v)
      return Fail(command,
                  Status::DataError(fmt::format("{}: {}", *args.Get("stl"), v.error().message())));
    verified = *v;
  }

  // Outputs.
  nlohmann::json doc;
  doc["input"] = input;
  doc["format"] = outcome->gcode ? "gcode" : "program";
  if (outcome->fault) {
    doc["fault"] = {{"command_index", outcome->fault->command_index},
                    {"line", outcome->fault->line},
                    {"code", std::string(hwlink::FaultCodeName(outcome->fault->code))},
                    {"message", outcome->fault->message},
                    {"command", outcome->fault->command}};
  }
  if (!outcome->gcode) {
    // What the program claims, beside what the machine did.
    const hwlink::ProgramTotals& t = outcome->header.totals;
    doc["program"] = {{"method", outcome->header.method},
                      {"profile", outcome->header.profile},
                      {"z_steps", t.z_steps},
                      {"roads", t.roads},
                      {"estimated_time_s", t.estimated_ms * 1e-3},
                      {"volume_mm3", t.volume_nl * 1e-3}};
  }
  doc["build"] = nlohmann::json::parse(BuildReportJson(report));
  if (verified) {
    doc["verify"] = nlohmann::json::parse(VerifyResultJson(*verified));
    doc["verify"]["stl"] = *args.Get("stl");
    doc["verify"]["offset_mm"] = {offset.x, offset.y, offset.z};
  }
  const std::string json_text =
      doc.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  if (std::optional<std::string> path = args.Get("report")) {
    if (Status s = Write(*path, json_text); !s.ok()) return Fail(command, s);
  }
  if (std::optional<std::string> path = args.Get("measurements")) {
    if (Status s = Write(*path, MeasurementsCsv(machine.measurements())); !s.ok()) {
      return Fail(command, s);
    }
  }
  if (std::optional<std::string> dir = args.Get("pictures")) {
    std::error_code ec;
    std::filesystem::create_directories(*dir, ec);
    if (ec) {
      return Fail(command, Status::IoError(fmt::format("{}: cannot create the folder: {}", *dir,
                                                       ec.message())));
    }
    double y = 0.0;
    if (section_y) {
      y = *section_y;
    } else {
      const CellBounds b = machine.deposit().Bounds();
      y = b.empty() ? 0.0 : (b.y0 + b.y1 + 1) * machine.deposit().cell_mm() / 2;
    }
    const std::string side =
        SideSectionSvg(machine.deposit(), y, part ? &part->mesh : nullptr, offset);
    if (Status s = Write(*dir + "/side.svg", side); !s.ok()) return Fail(command, s);
    if (Status s = Write(*dir + "/top.svg", TopViewSvg(machine.deposit())); !s.ok()) {
      return Fail(command, s);
    }
  }
  if (args.Has("json")) {
    fmt::print("{}", json_text);
  } else {
    fmt::print("{} ({}{})\n\n{}", input, outcome->gcode ? "G-code" : "program",
               outcome->gcode ? fmt::format(", {} lines", outcome->gcode_summary.lines) : "",
               BuildReportText(report));
    if (!outcome->gcode && report.completed) {
      const hwlink::ProgramTotals& t = outcome->header.totals;
      const double est = t.estimated_ms * 1e-3;
      fmt::print(
          "against the program: estimated {:.1f} s, simulated {:.1f} s ({:+.1f} %); "
          "planned {:.3f} mm3, extruded {:.3f} mm3\n",
          est, report.total_time_s, est > 0 ? 100.0 * (report.total_time_s - est) / est : 0.0,
          t.volume_nl * 1e-3, report.extruded_volume_mm3);
    }
    if (verified)
      fmt::print("\nverified against {}\n{}", *args.Get("stl"), VerifyResultText(*verified));
    if (args.Has("pictures")) {
      fmt::print("\npictures: {}/side.svg, {}/top.svg (SVG only: no PNG converter is used)\n",
                 *args.Get("pictures"), *args.Get("pictures"));
    }
  }
  std::fflush(stdout);
  if (outcome->fault) {
    const ReplayFault& f = *outcome->fault;
    fmt::print(stderr, "{}: {}: the machine faulted at command {}{} ({}): {}: {}\n", command, input,
               f.command_index, f.line ? fmt::format(", line {}", f.line) : "", f.command,
               hwlink::FaultCodeName(f.code), f.message);
    const bool data =
        f.code == hwlink::FaultCode::kAxisLimit || f.code == hwlink::FaultCode::kInvalidCommand;
    return data ? cli::kExitDataErr : cli::kExitFailure;
  }
  return cli::kExitOk;
}

}  // namespace

int RunReplay(const std::vector<std::string>& argv) { return Run(argv, false); }
int RunVerify(const std::vector<std::string>& argv) { return Run(argv, true); }

}  // namespace fdm::sim::tools
