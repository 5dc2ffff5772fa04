#include "fdm/pipeline/program_builder.h"

#include <fmt/format.h>

#include <cmath>

#include "fdm/hwlink/byte_order.h"

namespace fdm::pipeline {
namespace {

using hwlink::PointUm;

size_t VarintSize(uint64_t v) {
  size_t n = 1;
  while (v >= 0x80) {
    v >>= 7;
    ++n;
  }
  return n;
}

// Bytes a point adds to a ROAD command after `prev` (the first point is relative to (0, 0)).
size_t PointBytes(PointUm p, PointUm prev) {
  return VarintSize(hwlink::ZigZag(int64_t{p.x} - prev.x)) +
         VarintSize(hwlink::ZigZag(int64_t{p.y} - prev.y));
}

Result<PointUm> ToPointUm(roads::GridPoint p) {
  if (p.x > INT32_MAX || p.x < INT32_MIN || p.y > INT32_MAX || p.y < INT32_MIN) {
    return Status::OutOfRange(
        fmt::format("road point ({}, {}) um is outside the machine's range", p.x, p.y));
  }
  return PointUm{static_cast<int32_t>(p.x), static_cast<int32_t>(p.y)};
}

Result<uint16_t> Field16(double v, std::string_view what, std::string_view unit) {
  const long long r = std::llround(v);
  if (!(r > 0 && r <= 0xFFFF)) {
    return Status::OutOfRange(
        fmt::format("{} {} {} does not fit a command (1 to 65535 {})", what, v, unit, unit));
  }
  return static_cast<uint16_t>(r);
}

struct Emitter {
  std::vector<hwlink::Command> commands;
  std::vector<roads::RoadKind> kinds;
  void Add(hwlink::Command c, roads::RoadKind kind = roads::RoadKind::kFill) {
    commands.push_back(std::move(c));
    kinds.push_back(kind);
  }
};

// TRAVEL (if needed) and the ROAD commands of one road.
Status EmitRoad(const roads::Road& road, uint16_t travel_dmm_s, PointUm& pos, Emitter& out) {
  FDM_ASSIGN_OR_RETURN(const uint16_t width, Field16(road.width_mm * 1000.0, "road width", "um"));
  FDM_ASSIGN_OR_RETURN(const uint16_t flow,
                       Field16(road.flow_mm3_per_s * 1000.0, "road flow", "nl/s"));
  FDM_ASSIGN_OR_RETURN(const PointUm start, ToPointUm(road.points.front()));
  if (!(start == pos)) out.Add(hwlink::Travel{start, travel_dmm_s});
  pos = start;
  hwlink::Road cmd{width, flow, {}};
  size_t size = 6;  // opcode, width, flow, count
  PointUm prev{0, 0};
  for (size_t i = 1; i < road.points.size(); ++i) {
    FDM_ASSIGN_OR_RETURN(const PointUm p, ToPointUm(road.points[i]));
    if (p == pos) continue;
    const size_t bytes = PointBytes(p, prev);
    if (cmd.points.size() == 255 || size + bytes > hwlink::kMaxCommandSize) {
      out.Add(std::move(cmd), road.kind);
      cmd = hwlink::Road{width, flow, {}};
      size = 6;
      prev = {0, 0};
    }
    size += PointBytes(p, prev);
    cmd.points.push_back(p);
    prev = p;
    pos = p;
  }
  if (!cmd.points.empty()) out.Add(std::move(cmd), road.kind);
  return Status::Ok();
}

}  // namespace

double RoadVolumeMm3(const hwlink::Road& road, PointUm from, double head_speed_mm_s) {
  double length_um = 0.0;
  for (const PointUm& p : road.points) {
    length_um += std::hypot(static_cast<double>(p.x - from.x), static_cast<double>(p.y - from.y));
    from = p;
  }
  return road.flow_nl_s * 1e-3 * length_um * 1e-3 / head_speed_mm_s;
}

Result<ProgramBuild> BuildProgram(std::span<const StepRoads> steps, const BuildProfile& profile,
                                  double head_speed_mm_s, std::string method,
                                  std::vector<hwlink::SourcePart> parts) {
  FDM_RETURN_IF_ERROR(Validate(profile));
  if (!(head_speed_mm_s > 0.0)) {
    return Status::InvalidArgument("the flow model's head speed must be positive");
  }
  FDM_ASSIGN_OR_RETURN(const uint16_t travel,
                       Field16(profile.limits.travel_speed_mm_s * 10.0, "travel speed", "0.1mm/s"));
  Emitter out;
  out.Add(hwlink::Home{});
  out.Add(hwlink::SetTemperature{hwlink::Heater::kChamber,
                                 static_cast<uint16_t>(std::lround(profile.chamber_c * 10)), true});
  out.Add(hwlink::SetTemperature{hwlink::Heater::kLiquefier,
                                 static_cast<uint16_t>(std::lround(profile.liquefier_c * 10)),
                                 true});
  std::vector<size_t> step_first;  // index of each step's first command
  hwlink::ProgramTotals totals;
  PointUm pos{0, 0};
  for (const StepRoads& step : steps) {
    const long long z = std::llround(step.z_mm * 1000.0);
    if (z <= 0 || z > UINT32_MAX) {
      return Status::OutOfRange(
          fmt::format("z step {} mm is outside the machine's range", step.z_mm));
    }
    step_first.push_back(out.commands.size());
    for (const RoadGroup& g : step.groups) {
      FDM_ASSIGN_OR_RETURN(const uint16_t h, Field16(g.thickness_mm * 1000.0, "layer", "um"));
      out.Add(hwlink::ZStep{static_cast<uint32_t>(z), h});
      for (const roads::LaidRoad& r : g.ordered.roads) {
        if (r.road.points.size() < 2) continue;
        FDM_RETURN_IF_ERROR(EmitRoad(r.road, travel, pos, out));
        ++totals.roads;
      }
    }
  }
  out.Add(hwlink::End{});

  ProgramBuild build;
  build.time = EstimateBuildTime(out.commands, profile.limits, head_speed_mm_s);
  // Totals from the commands as they will be sent.
  pos = {0, 0};
  double deposition_um = 0.0, travel_um = 0.0;
  for (const hwlink::Command& c : out.commands) {
    if (const auto* road = std::get_if<hwlink::Road>(&c)) {
      build.volume_mm3 += RoadVolumeMm3(*road, pos, head_speed_mm_s);
      for (const PointUm& p : road->points) {
        deposition_um +=
            std::hypot(static_cast<double>(p.x - pos.x), static_cast<double>(p.y - pos.y));
        pos = p;
      }
    } else if (const auto* t = std::get_if<hwlink::Travel>(&c)) {
      travel_um +=
          std::hypot(static_cast<double>(t->to.x - pos.x), static_cast<double>(t->to.y - pos.y));
      pos = t->to;
    } else if (std::holds_alternative<hwlink::Home>(c)) {
      pos = {0, 0};
    }
  }
  totals.z_steps = static_cast<uint32_t>(steps.size());
  totals.deposition_um = static_cast<uint64_t>(std::llround(deposition_um));
  totals.travel_um = static_cast<uint64_t>(std::llround(travel_um));
  totals.volume_nl = static_cast<uint64_t>(std::llround(build.volume_mm3 * 1000.0));
  totals.estimated_ms = static_cast<uint64_t>(std::llround(build.time.total_s * 1000.0));

  hwlink::ProgramWriter writer;
  size_t next_step = 0;
  for (size_t i = 0; i < out.commands.size(); ++i) {
    if (next_step < step_first.size() && step_first[next_step] == i) {
      const auto& z = std::get<hwlink::ZStep>(out.commands[i]);
      const double start = next_step < build.time.steps.size() ? build.time.steps[next_step].start_s
                                                               : build.time.total_s;
      writer.BeginStep(z.z_um, static_cast<uint64_t>(std::llround(start * 1000.0)));
      ++next_step;
    }
    FDM_RETURN_IF_ERROR(writer.Add(out.commands[i]));
  }
  hwlink::ProgramHeader header;
  header.machine = profile.machine;
  header.profile = profile.name;
  header.calibration = profile.calibration;
  header.method = std::move(method);
  header.parts = std::move(parts);
  header.totals = totals;
  build.program = std::move(writer).Finish(std::move(header));
  build.commands = std::move(out.commands);
  build.kinds = std::move(out.kinds);
  return build;
}

}  // namespace fdm::pipeline
