// The simulator's configuration file, JSON (docs/SIMULATOR.md lists every key):
//
//   {
//     "machine": { "envelope_x_mm": 254, "x_max_speed_mm_s": 254, "filament_mm3": 0, ... },
//     "link":    { ... }
//   }
//
// `machine` sets MachineModel fields by the keys of ModelFields() (each names its unit); keys it
// does not set keep the FDM 1600's defaults. `link` belongs to `fdm-sim serve` and is passed on
// as its raw JSON text. Any other key, at the top or in `machine`, is refused by name, as are a
// value that is not a number and one outside its range. The file is read through InputFile with
// the 64 MiB table limit; nesting and duplicate keys are checked.
//
// Thread-safety: pure functions.
#pragma once

#include <string>
#include <string_view>

#include "fdm/common/result.h"
#include "fdm/sim/machine_model.h"

namespace fdm::sim {

struct SimConfig {
  MachineModel model = MachineModel::Fdm1600();
  std::string link_json;  // the `link` object as JSON text; empty when absent
};

// Parses a configuration's text (`name` for messages). DataError "NAME: machine.KEY ..." for
// anything wrong in it.
Result<SimConfig> ParseSimConfig(std::string_view text, std::string_view name);
// Reads and parses a file. NotFound when it cannot be read, plus ParseSimConfig's errors.
Result<SimConfig> ReadSimConfig(const std::string& path);

// Applies "KEY=VALUE" (a `machine` key and a number, as in the file) to `model`. InvalidArgument
// naming the key, the known keys when it is unknown, or the range. Used for flags, which
// override the file.
Status ApplyModelSetting(std::string_view setting, MachineModel& model);

}  // namespace fdm::sim
