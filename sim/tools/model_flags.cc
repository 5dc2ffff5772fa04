#include "model_flags.h"

namespace fdm::sim::tools {

std::vector<cli::FlagSpec> ModelFlags() {
  return {
      {"config", true, "the simulator's configuration (JSON, docs/SIMULATOR.md)", "FILE"},
      {"set", true,
       "a machine setting, as the config file's machine keys (x_max_speed_mm_s=200); "
       "repeatable, overrides the file",
       "KEY=VALUE"},
  };
}

Result<SimConfig> ConfigFromFlags(const cli::Args& args) {
  SimConfig config;
  if (std::optional<std::string> path = args.Get("config")) {
    FDM_ASSIGN_OR_RETURN(config, ReadSimConfig(*path));
  }
  for (const std::string& s : args.GetAll("set")) {
    FDM_RETURN_IF_ERROR(ApplyModelSetting(s, config.model));
  }
  return config;
}

}  // namespace fdm::sim::tools
