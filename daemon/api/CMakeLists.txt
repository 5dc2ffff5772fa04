# fdm_api: the daemon's API transport. HTTP/1.1 with Boost.Beast on a Unix socket (and TCP
# loopback with a bearer token), versioned routes, JSON bodies with nlohmann-json, server-sent
# events, and the synchronous client fdmctl uses. No job logic: the daemon mounts its handlers.
# Boost and Beast stay inside the .cc files; the public headers need nlohmann-json only.
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_library(fdm_api
  src/url.cc
  src/safe_name.cc
  src/request.cc
  src/response.cc
  src/router.cc
  src/event_topic.cc
  src/http_message.cc
  src/server.cc
  src/sse_reader.cc
  src/api_client.cc)
target_include_directories(fdm_api PUBLIC include PRIVATE src)
target_link_libraries(fdm_api
  PUBLIC fdm_common nlohmann_json::nlohmann_json
  PRIVATE Boost::headers Threads::Threads fdm_warnings)
