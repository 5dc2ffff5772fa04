# fdmd's API endpoints (fdm_routes) through a real server on a Unix socket in a temporary folder,
# a real job store in a temporary state directory and the real client; what the routes added to
# the job store; the API's times.
find_package(Boost 1.74 REQUIRED)
add_executable(routes_test
  iso_time_test.cc
  job_store_additions_test.cc
  routes_test_util.cc
  routes_parts_test.cc
  routes_jobs_test.cc
  routes_machines_test.cc
  routes_calibration_test.cc
  routes_drive_test.cc
  ../daemon/jobstore_test_util.cc)
target_include_directories(routes_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_link_libraries(routes_test PRIVATE fdm_routes fdm_calibdb fdm_meshgen fdm_mesh fdm_sqlite Boost::headers
                      Threads::Threads fdm_warnings GTest::gtest_main)
# The drive tests write program files.
target_link_libraries(routes_test PRIVATE fdm_hwlink_protocol)
gtest_discover_tests(routes_test TEST_PREFIX "routes." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
