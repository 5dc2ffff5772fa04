# fdmd: the daemon. fdmd_core holds its work (the slicing worker, the machine runners and the
# daemon's control of jobs) so the tests link it.
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_library(fdmd_core STATIC
  stream_plan.cc
  job_events.cc
  slicing_worker.cc
  machine_runner.cc
  calibration_recorder.cc
  daemon.cc)
target_include_directories(fdmd_core PUBLIC .)
target_link_libraries(fdmd_core
  PUBLIC fdm_daemon_config fdm_jobstore fdm_api fdm_routes fdm_pipeline fdm_hwlink
         nlohmann_json::nlohmann_json
  PRIVATE fdm_calibdb Boost::headers Threads::Threads fdm_warnings)

# The command: its flags, --check, and the serving loop (the API server and the signals).
add_executable(fdmd main.cc serve.cc)
target_compile_definitions(fdmd PRIVATE FDM_VERSION="${PROJECT_VERSION}")
target_link_libraries(fdmd PRIVATE fdmd_core fdm_systemd Boost::headers fdm_warnings)
install(TARGETS fdmd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
