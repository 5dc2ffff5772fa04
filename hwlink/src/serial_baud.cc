// Only the kernel's termbits here: <termios.h> defines a different struct termios.
#include <asm/termbits.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "fdm/hwlink/serial_baud.h"

namespace fdm::hwlink {

Status SetBaudRate(int fd, uint32_t baud) {
  if (baud == 0) return Status::InvalidArgument("baud rate must be positive");
  struct termios2 t {};
  if (ioctl(fd, TCGETS2, &t) != 0) {
    return Status::IoError(std::string("TCGETS2: ") + std::strerror(errno));
  }
  // BOTHER: the speed is the number in c_ispeed/c_ospeed, not a B-constant.
  t.c_cflag &= ~static_cast<tcflag_t>(CBAUD | (CBAUD << IBSHIFT));
  t.c_cflag |= BOTHER | (BOTHER << IBSHIFT);
  t.c_ispeed = baud;
  t.c_ospeed = baud;
  if (ioctl(fd, TCSETS2, &t) != 0) {
    return Status::IoError("setting " + std::to_string(baud) + " baud: " + std::strerror(errno));
  }
  return Status::Ok();
}

Result<uint32_t> GetBaudRate(int fd) {
  struct termios2 t {};
  if (ioctl(fd, TCGETS2, &t) != 0) {
    return Status::IoError(std::string("TCGETS2: ") + std::strerror(errno));
  }
  return static_cast<uint32_t>(t.c_ospeed);
}

}  // namespace fdm::hwlink
