# fdm_systemd on real sockets, pipes and the environment systemd sets.
add_executable(systemd_test notify_test.cc watchdog_test.cc logger_test.cc)
target_include_directories(systemd_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common
                           ${CMAKE_CURRENT_SOURCE_DIR}/../support)
target_link_libraries(systemd_test PRIVATE fdm_systemd fmt::fmt Threads::Threads fdm_warnings
                      GTest::gtest_main)
gtest_discover_tests(systemd_test TEST_PREFIX "systemd.")
