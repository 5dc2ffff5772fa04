# The machine link: byte-level tests of the codec and both state machines, the recorder, the
# virtual wire, the serial transport over real ptys (on its own thread and on a shared
# io_context, several links on one thread), USB discovery on a fake sysfs tree, and the
# 100,000-command integration run over a pty with injected noise, drops and disconnects.
find_package(Boost 1.74 REQUIRED)
add_executable(hwlink_test
  crc32_test.cc
  frame_codec_test.cc
  commands_test.cc
  protocol_vectors_test.cc
  session_test.cc
  machine_reports_test.cc
  loss_estimate_test.cc
  recorder_test.cc
  virtual_wire_test.cc
  serial_transport_test.cc
  serial_transport_shared_test.cc
  usb_discovery_test.cc
  pty_integration_test.cc)
target_link_libraries(hwlink_test PRIVATE fdm_hwlink fdm_warnings GTest::gtest_main
                      Boost::headers Threads::Threads util)
gtest_discover_tests(hwlink_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)

# fdmctl machines / fdmctl link, once fdmctl is built with them.
if(TARGET fdmctl)
  get_target_property(fdm_fdmctl_sources fdmctl SOURCES)
  if(fdm_fdmctl_sources MATCHES "link_command.cc")
    add_test(NAME fdmctl_link
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fdmctl_link_test.sh $<TARGET_FILE:fdmctl>)
  endif()
endif()
