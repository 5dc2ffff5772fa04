# End-to-end checks of fdmctl as a user runs it: exit codes, messages, and output files.
add_test(NAME fdmctl_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fdmctl_cli_test.sh $<TARGET_FILE:fdmctl>
                 ${FDM_SHARED_MODELS})
# Bad, endless, changing and oddly named input, and exit codes by meaning.
add_test(NAME fdmctl_bad_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fdmctl_bad_input_test.sh $<TARGET_FILE:fdmctl>)

# fdmctl's parser, exit codes and output folders.
add_executable(fdmctl_core_test args_test.cc output_folder_test.cc)
target_include_directories(fdmctl_core_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_link_libraries(fdmctl_core_test PRIVATE fdmctl_core fdm_warnings GTest::gtest_main)
gtest_discover_tests(fdmctl_core_test)

# fdmctl as fdmd's client without a daemon: start times, progress lines, what a job waits for,
# the API's answers as exit codes.
add_executable(fdmctl_client_test fdmctl_client_test.cc)
target_link_libraries(fdmctl_client_test PRIVATE fdmctl_client fdm_warnings GTest::gtest_main)
gtest_discover_tests(fdmctl_client_test)
# fdmctl against a real fdmd serving a real fdm-sim on a pty: submit, follow, list, show, pause,
# resume, cancel, the plate, fdmd restarted under a follower, and the errors and exit codes.
add_test(NAME fdmctl_daemon
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fdmctl_daemon_test.sh $<TARGET_FILE:fdmctl>
                 $<TARGET_FILE:fdmd> $<TARGET_FILE:fdm-sim>)
set_tests_properties(fdmctl_daemon PROPERTIES TIMEOUT 180)
# fdmctl drive and fdmctl calib build against a real fdmd serving a simulated machine.
if(TARGET fdm-sim AND TARGET fdmd AND TARGET fdm_calibdb)
  add_test(NAME fdmctl_drive
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fdmctl_drive_test.sh $<TARGET_FILE:fdmctl>
                   $<TARGET_FILE:fdmd> $<TARGET_FILE:fdm-sim>)
  set_tests_properties(fdmctl_drive PROPERTIES TIMEOUT 120)
  # A machine's plate sensor and road gauge through fdmd: calib build records, the plate holds.
  add_test(NAME fdmctl_machine_reports
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fdmctl_machine_reports_test.sh
                   $<TARGET_FILE:fdmctl> $<TARGET_FILE:fdmd> $<TARGET_FILE:fdm-sim>)
  set_tests_properties(fdmctl_machine_reports PROPERTIES TIMEOUT 180)
endif()
