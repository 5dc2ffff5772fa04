// Fuzz target: arbitrary bytes through the simulator's G-code reader and the commands it gives
// through the simulated machine. Checks: every error is a DataError naming the file and a line
// that exists; every command encodes within a frame (a ROAD of at most 20 points); the machine's
// simulated time never goes back and its volumes stay finite and non-negative.
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "fdm/hwlink/commands.h"
#include "fdm/sim/gcode_reader.h"
#include "fdm/sim/machine.h"
#include "fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace fdm;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  sim::MachineModel model = sim::MachineModel::Fdm1600();
  model.deposit_cell_mm = 0.5;  // coarse: the deposit is not what is fuzzed
  sim::Machine machine(model);
  sim::GcodeOptions options;
  options.max_commands = 10000;
  uint64_t commands = 0, last_line = 0;
  double last_time = 0.0;
  Result<sim::GcodeSummary> s = sim::ReadGcode(
      text, "fuzz.gcode", options, [&](const hwlink::Command& c, uint64_t line) -> Status {
        ++commands;
        // END comes with the last line, which an empty file does not have.
        FUZZ_CHECK(line >= 1 || std::holds_alternative<hwlink::End>(c));
        last_line = std::max(last_line, line);
        std::vector<uint8_t> bytes;
        FUZZ_CHECK(hwlink::EncodeCommand(c, bytes).ok());
        FUZZ_CHECK(bytes.size() <= hwlink::kMaxCommandSize);
        if (const auto* r = std::get_if<hwlink::Road>(&c)) FUZZ_CHECK(r->points.size() <= 20);
        machine.Execute(c);
        FUZZ_CHECK(machine.now_s() >= last_time && std::isfinite(machine.now_s()));
        last_time = machine.now_s();
        return Status::Ok();
      });
  if (s) {
    FUZZ_CHECK(s->commands == commands);
    FUZZ_CHECK(last_line <= s->lines);
  } else {
    FUZZ_CHECK(s.error().code() == StatusCode::kDataError);
    FUZZ_CHECK(s.error().message().rfind("fuzz.gcode:", 0) == 0);
  }
  const sim::BuildReport r = machine.Report();
  FUZZ_CHECK(std::isfinite(r.deposited_volume_mm3) && r.deposited_volume_mm3 >= 0.0);
  FUZZ_CHECK(std::isfinite(r.extruded_volume_mm3) && r.extruded_volume_mm3 >= 0.0);
  return 0;
}
