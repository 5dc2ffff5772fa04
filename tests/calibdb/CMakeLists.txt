# calibdb: unit tests on real SQLite files, the two-process and crash tests, and the CLI test.
find_package(SQLite3 REQUIRED)  # the tests also look at the files directly

add_executable(calibdb_test
  test_util.cc
  calibration_block_test.cc
  flow_curve_test.cc
  fitting_test.cc
  thickness_steps_test.cc
  residuals_test.cc
  measurement_sheet_test.cc
  defaults_test.cc
  database_test.cc
  migration_test.cc
  stored_flow_model_test.cc
  exchange_test.cc
  open_test.cc
  process_test.cc)
target_link_libraries(calibdb_test PRIVATE fdm_calibdb SQLite::SQLite3 fdm_warnings
                      GTest::gtest_main Threads::Threads)
gtest_discover_tests(calibdb_test TEST_PREFIX "calibdb.")

add_test(NAME calib_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/calib_cli_test.sh $<TARGET_FILE:fdmctl>)
