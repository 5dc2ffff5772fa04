# fdm_daemon_config: fdmd's configuration file (JSON, comments allowed), checked key by key.
find_package(nlohmann_json 3 REQUIRED)
add_library(fdm_daemon_config STATIC src/config.cc src/json_positions.cc)
target_include_directories(fdm_daemon_config PUBLIC include PRIVATE src)
target_link_libraries(fdm_daemon_config PUBLIC fdm_common
                      PRIVATE fdm_json_type nlohmann_json::nlohmann_json fdm_warnings)
