# The shared SQLite wrapper on real files.
add_executable(sqlite_test sqlite_test.cc)
target_link_libraries(sqlite_test PRIVATE fdm_sqlite fdm_warnings GTest::gtest_main)
gtest_discover_tests(sqlite_test)
