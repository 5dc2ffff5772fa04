#include "fdm/calibdb/records.h"

namespace fdm::calibdb {

std::string_view FitOriginName(FitOrigin origin) {
  switch (origin) {
    case FitOrigin::kDefault:
      return "default";
    case FitOrigin::kFit:
      return "fit";
    case FitOrigin::kImport:
      return "import";
    case FitOrigin::kMigrated:
      return "migrated";
  }
  return "fit";
}

Result<FitOrigin> ParseFitOrigin(std::string_view text) {
  for (FitOrigin o :
       {FitOrigin::kDefault, FitOrigin::kFit, FitOrigin::kImport, FitOrigin::kMigrated}) {
    if (text == FitOriginName(o)) return o;
  }
  return Status::InvalidArgument("unknown fit origin '" + std::string(text) +
                                 "' (default, fit, import or migrated)");
}

}  // namespace fdm::calibdb
