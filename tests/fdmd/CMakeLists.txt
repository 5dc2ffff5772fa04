# fdmd's daemon core against simulated machines on real ptys, in one process: jobs, drive, and
# what fdmd makes of the machines' reports (plate sensor, road gauge).
add_executable(fdmd_test daemon_test.cc machine_reports_test.cc)
target_include_directories(fdmd_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_link_libraries(fdmd_test PRIVATE fdmd_core fdm_sim_serve fdm_sim fdm_meshgen fdm_calibdb fdm_pipeline fdm_warnings
                      GTest::gtest_main)
gtest_discover_tests(fdmd_test PROPERTIES TIMEOUT 300)

# The fdmd executable killed with SIGKILL at random points of a build and stopped by SIGTERM,
# serving a simulated machine of this process on a real pty.
add_executable(fdmd_crash_test crash_test.cc)
target_include_directories(fdmd_crash_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support
                                                   ${PROJECT_SOURCE_DIR}/daemon/fdmd)
target_compile_definitions(fdmd_crash_test PRIVATE FDMD_BINARY="$<TARGET_FILE:fdmd>")
target_link_libraries(fdmd_crash_test PRIVATE fdm_jobstore fdm_sim_serve fdm_sim fdm_meshgen
                      fdm_calibdb fdm_hwlink_protocol fdm_warnings GTest::gtest_main)
add_dependencies(fdmd_crash_test fdmd)
gtest_discover_tests(fdmd_crash_test PROPERTIES TIMEOUT 300)
