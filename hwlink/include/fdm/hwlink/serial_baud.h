// Baud rates on Linux ttys through termios2 (BOTHER), so that any rate works, including the
// non-standard ones (250000) that termios' B-constants and Boost.Asio cannot express. Lives in
// its own translation unit because <asm/termbits.h> clashes with <termios.h>.
// Thread-safe (plain system calls on the caller's descriptor).
#pragma once

#include <cstdint>

#include "fdm/common/result.h"

namespace fdm::hwlink {

// Sets input and output speed of the tty `fd` to `baud`. IoError with the system's reason.
Status SetBaudRate(int fd, uint32_t baud);

// The output speed of the tty `fd`.
Result<uint32_t> GetBaudRate(int fd);

}  // namespace fdm::hwlink
