# The API transport: percent-decoding, names, JSON bodies, SSE framing and the router as
# functions, and a real server on a Unix socket (and TCP loopback) in a temporary folder driven by
# the real client and by raw sockets: limits, errors, the socket file's life, keep-alive,
# concurrency, event streams and graceful stop.
find_package(Boost 1.74 REQUIRED)
add_executable(api_test
  url_test.cc
  router_test.cc
  event_stream_test.cc
  server_test.cc
  server_socket_test.cc
  server_stream_test.cc)
target_include_directories(api_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_link_libraries(api_test PRIVATE fdm_api Boost::headers Threads::Threads fdm_warnings
                      GTest::gtest_main)
# Registered as api.<Suite>.<Test>, so `ctest -R "^api[._]"` runs them with the fuzz corpus replay.
gtest_discover_tests(api_test TEST_PREFIX "api." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
