# fdmd's configuration and job store, on real files and real SQLite databases in temp folders.
find_package(SQLite3 REQUIRED)  # the crash test looks at the files directly

add_executable(daemon_config_test config_test.cc)
target_include_directories(daemon_config_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_link_libraries(daemon_config_test PRIVATE fdm_daemon_config fdm_warnings GTest::gtest_main)
gtest_discover_tests(daemon_config_test)

add_executable(jobstore_test job_state_test.cc job_store_test.cc part_store_test.cc
                             jobstore_crash_test.cc jobstore_test_util.cc)
target_include_directories(jobstore_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_link_libraries(jobstore_test PRIVATE fdm_jobstore fdm_sqlite fdm_warnings
                      GTest::gtest_main)
gtest_discover_tests(jobstore_test)

# fdmd --check as a user runs it: summaries, every mistake listed, exit codes.
add_test(NAME fdmd_check
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fdmd_check_test.sh $<TARGET_FILE:fdmd>
                 ${PROJECT_SOURCE_DIR}/systemd/fdmd.conf.example ${PROJECT_SOURCE_DIR}/docs/CONFIG.md)
