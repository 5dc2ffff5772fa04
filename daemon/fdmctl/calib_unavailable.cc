// fdmctl calib in a build without the calibration database (FDM_CALIBDB=OFF).
#include <cstdio>

#include "args.h"
#include "commands.h"

namespace fdm::cli {

int RunCalib(const std::vector<std::string>&) {
  std::fputs(
      "fdmctl calib: this fdmctl was built without the calibration database "
      "(configure with -DFDM_CALIBDB=ON)\n",
      stderr);
  return kExitFailure;
}

}  // namespace fdm::cli
