# fdmd's daemon core against simulated machines on real ptys, in one process.
add_executable(fdmd_test daemon_test.cc)
target_include_directories(fdmd_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_link_libraries(fdmd_test PRIVATE fdmd_core fdm_sim_serve fdm_sim fdm_meshgen fdm_calibdb fdm_warnings
                      GTest::gtest_main)
gtest_discover_tests(fdmd_test PROPERTIES TIMEOUT 300)
