# Fuzz targets. With FDM_FUZZ=ON (clang) each is a libFuzzer binary; otherwise each is built with
# a small driver that replays its seed corpus, so the targets always compile and their corpus runs
# as an ordinary test.
function(fdm_fuzz_target name source)
  if(FDM_FUZZ)
    add_executable(${name} ${source})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${name} ${source} replay_main.cc)
    add_test(NAME ${name}_corpus
             COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  endif()
  target_link_libraries(${name} PRIVATE ${ARGN} fdm_warnings)
endfunction()

fdm_fuzz_target(stl_reader_fuzz stl_reader_fuzz.cc fdm_mesh)
fdm_fuzz_target(slicer_fuzz slicer_fuzz.cc fdm_slicer fdm_meshgen)
fdm_fuzz_target(hwlink_fuzz hwlink_fuzz.cc fdm_hwlink_protocol)
# The recording parser and stream decoder; nlohmann-json checks the JSON it writes.
find_package(nlohmann_json REQUIRED)
fdm_fuzz_target(recording_fuzz recording_fuzz.cc fdm_hwlink_protocol nlohmann_json::nlohmann_json)
if(TARGET fdm_calibdb)
  # The calibration import parsers (CSV and JSON); the target lives with the calibdb tests.
  fdm_fuzz_target(calib_import_fuzz ../calibdb/calib_import_fuzz.cc fdm_calibdb)
endif()
fdm_fuzz_target(gcode_fuzz gcode_fuzz.cc fdm_sim)
# The API's request path: Beast's request parser with the server's limits, the router, query and
# percent decoding (daemon/api). The fuzz build returns before daemon/ is added, so the library
# is added from here when it is not there yet.
if(NOT TARGET fdm_api)
  add_subdirectory(${PROJECT_SOURCE_DIR}/daemon/api ${CMAKE_BINARY_DIR}/daemon/api)
endif()
find_package(Boost 1.74 REQUIRED)
fdm_fuzz_target(api_request_fuzz api_request_fuzz.cc fdm_api Boost::headers)
target_include_directories(api_request_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/daemon/api/src)
# fdmd's endpoints behind the router on a real job store: the JSON bodies, ids, names and query
# parameters of every route. The fuzz build adds the libraries it needs here.
if(TARGET fdm_calibdb)
  foreach(dir json_type config jobstore routes)
    if(NOT TARGET fdm_${dir} AND NOT (dir STREQUAL "config" AND TARGET fdm_daemon_config))
      add_subdirectory(${PROJECT_SOURCE_DIR}/daemon/${dir} ${CMAKE_BINARY_DIR}/daemon/${dir})
    endif()
  endforeach()
  fdm_fuzz_target(routes_fuzz routes_fuzz.cc fdm_routes fdm_jobstore)
endif()
