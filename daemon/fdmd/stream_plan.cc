#include "stream_plan.h"

#include <algorithm>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "fdm/common/input_file.h"
#include "state_paths.h"

namespace fdm::fdmd {

StreamPlan StreamPlan::Whole(const hwlink::ProgramFile& program) {
  StreamPlan plan;
  plan.pieces.push_back({0, program.command_count});
  return plan;
}

StreamPlan StreamPlan::FromStep(const hwlink::ProgramFile& program, size_t step) {
  StreamPlan plan;
  const uint64_t first = program.layers.at(step).command;
  const uint64_t preamble =
      program.layers.empty() ? program.command_count : program.layers.front().command;
  if (preamble > 0) plan.pieces.push_back({0, preamble});
  plan.pieces.push_back({first, program.command_count});
  return plan;
}

uint64_t StreamPlan::size() const {
  uint64_t n = 0;
  for (const Piece& p : pieces) n += p.end - p.begin;
  return n;
}

uint64_t StreamPlan::ProgramIndex(uint64_t position) const {
  for (const Piece& p : pieces) {
    if (position < p.end - p.begin) return p.begin + position;
    position -= p.end - p.begin;
  }
  return pieces.empty() ? 0 : pieces.back().end;
}

uint64_t StreamPlan::PositionOf(uint64_t index) const {
  uint64_t position = 0;
  for (const Piece& p : pieces) {
    if (index >= p.begin && index < p.end) return position + (index - p.begin);
    position += p.end - p.begin;
  }
  return position;
}

std::string StreamPlan::Encode() const {
  nlohmann::json j;
  j["base"] = base;
  j["pieces"] = nlohmann::json::array();
  for (const Piece& p : pieces) j["pieces"].push_back({p.begin, p.end});
  return j.dump();
}

Result<StreamPlan> StreamPlan::Decode(std::string_view text) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  const auto bad = [](std::string_view what) {
    return Status::DataError(fmt::format("stream plan: {}", what));
  };
  if (j.is_discarded() || !j.is_object()) return bad("not a JSON object");
  if (!j.contains("base") || !j["base"].is_number_unsigned()) return bad("no base index");
  if (!j.contains("pieces") || !j["pieces"].is_array() || j["pieces"].size() > 16) {
    return bad("no list of pieces (at most 16)");
  }
  StreamPlan plan;
  plan.base = j["base"].get<uint64_t>();
  for (const nlohmann::json& p : j["pieces"]) {
    if (!p.is_array() || p.size() != 2 || !p[0].is_number_unsigned() ||
        !p[1].is_number_unsigned() || p[0].get<uint64_t>() > p[1].get<uint64_t>()) {
      return bad("a piece is not [begin, end] with begin <= end");
    }
    plan.pieces.push_back({p[0].get<uint64_t>(), p[1].get<uint64_t>()});
  }
  return plan;
}

uint32_t ZStepOf(const hwlink::ProgramFile& program, uint64_t index) {
  const auto& layers = program.layers;
  auto it = std::upper_bound(layers.begin(), layers.end(), index,
                             [](uint64_t i, const hwlink::LayerEntry& l) { return i < l.command; });
  if (it == layers.begin()) return 0;
  return static_cast<uint32_t>(std::distance(layers.begin(), it) - 1);
}

size_t FirstIncompleteStep(const hwlink::ProgramFile& program, uint64_t executed) {
  const auto& layers = program.layers;
  // Step s is complete once every command before step s + 1 is executed.
  for (size_t s = 0; s < layers.size(); ++s) {
    const uint64_t end = s + 1 < layers.size() ? layers[s + 1].command : program.command_count;
    if (executed < end) return s;
  }
  return layers.size();
}

Result<StreamPlan> StreamPlan::Read(const std::string& state_directory, uint64_t job) {
  FDM_ASSIGN_OR_RETURN(const InputFile text,
                       InputFile::Read(StreamPlanPath(state_directory, job), 64 * 1024));
  return Decode(text.bytes());
}

}  // namespace fdm::fdmd
