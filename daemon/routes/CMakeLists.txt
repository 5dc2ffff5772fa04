# fdm_routes: fdmd's API endpoints (docs/API.md "Endpoints") on fdm_api's Router: the job store
# behind them, the running daemon through DaemonControl, parts checked with the mesh library's STL
# reader before they are stored.
find_package(nlohmann_json 3 REQUIRED)
add_library(fdm_routes STATIC
  src/iso_time.cc
  src/event_data.cc
  src/json_input.cc
  src/job_json.cc
  src/stl_check.cc
  src/routes.cc
  src/part_routes.cc
  src/job_routes.cc
  src/machine_routes.cc
  src/calibration_routes.cc
  src/program_routes.cc
  src/drive_routes.cc)
target_include_directories(fdm_routes PUBLIC include PRIVATE src)
target_link_libraries(fdm_routes
  PUBLIC fdm_api fdm_jobstore fdm_daemon_config fdm_common
  PRIVATE fdm_json_type fdm_mesh fdm_calibdb nlohmann_json::nlohmann_json fdm_warnings)
# The program uploads (program_routes.cc) are validated as machine program files.
target_link_libraries(fdm_routes PRIVATE fdm_hwlink_protocol)
