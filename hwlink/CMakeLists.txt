# fdm_hwlink_protocol: the machine link without I/O (framing, CRC, commands, both session state
# machines, recorder and decoder, virtual wire). Depends only on fdm_common: the simulator and
# the fuzz targets link it without Boost or libusb.
add_library(fdm_hwlink_protocol
  src/wire.cc
  src/crc32.cc
  src/frame_codec.cc
  src/commands.cc
  src/messages.cc
  src/diagnostics.cc
  src/loss_estimate.cc
  src/host_session.cc
  src/machine_session.cc
  src/recorder.cc
  src/stream_decoder.cc
  src/virtual_wire.cc)
target_include_directories(fdm_hwlink_protocol PUBLIC include)
target_link_libraries(fdm_hwlink_protocol PUBLIC fdm_common PRIVATE fdm_warnings)
# The machine program file (header, layer index, commands, CRC-32): whole files, read and written
# through fdm_common, no serial I/O.
target_sources(fdm_hwlink_protocol PRIVATE src/program_file.cc)

# fdm_hwlink: the Boost.Asio serial transport (termios2 baud rates in their own translation unit)
# and USB serial adapter discovery with libusb. Fuzz builds compile it too although no fuzz
# target links it: they are the clang build, where its lock annotations are checked.
find_package(Boost 1.74 REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
add_library(fdm_hwlink
  src/serial_transport.cc
  src/serial_baud.cc
  src/usb_discovery.cc)
target_include_directories(fdm_hwlink PUBLIC include)
target_link_libraries(fdm_hwlink
  PUBLIC fdm_hwlink_protocol
  PRIVATE Boost::headers PkgConfig::LIBUSB Threads::Threads fdm_warnings)
